"""The Euclidean twin of :class:`~cgactl.control.tasks.DirectionTask`: n − n_ref, ω × n,
ṅ_ref (the reference sample's, or the task's fixed direction with rate 0)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
from cgactl.baselines.twins.parts import across, direction_rates, rows_times, unpack
from cgactl.baselines.twins.record import W_A, W_FOLLOW, EuclideanTwin, shipped
from cgactl.control.tasks import DirectionTask

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def direction_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    dof = q.shape[0]
    _, line, _, J_w = unpack(kin, dof)
    n = line[:3].copy()
    if row[W_FOLLOW] == 1.0:
        n_ref, rate = ref[lay.R_DIR : lay.R_DIR + 3].copy(), ref[lay.R_RATE : lay.R_RATE + 3]
    else:
        n_ref, rate = row[W_A : W_A + 3].copy(), np.zeros(3)
    J_n = direction_rates(n, J_w)
    res[:3] = n - n_ref
    ff[:3] = rate
    jac[:3, :dof] = J_n
    rows_times(across(n), J_n, ind[:2])


def pack_direction(task: Any, row: FloatArray, dof: int) -> None:
    """Follow the reference (no direction), or the fixed unit direction."""
    row[W_FOLLOW] = 1.0 if task.direction is None else 0.0
    if task.direction is not None:
        row[W_A : W_A + 3] = task.direction


TWIN = shipped(EuclideanTwin(DirectionTask, 1.0, direction_twin, pack_direction))
