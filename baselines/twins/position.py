"""The Euclidean twin of :class:`~cgactl.control.tasks.PositionTask`: x − x_ref [m], J_x,
ẋ_ref [m/s] (the reference sample's, or the task's point moving at its velocity)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
from cgactl.baselines.twins.parts import unpack
from cgactl.baselines.twins.record import W_A, W_FOLLOW, W_VEL, EuclideanTwin, shipped
from cgactl.control.tasks import PositionTask

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def position_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    dof = q.shape[0]
    x, _, J_x, _ = unpack(kin, dof)
    if row[W_FOLLOW] == 1.0:
        x_ref, rate = ref[lay.R_POS : lay.R_POS + 3].copy(), ref[lay.R_VEL : lay.R_VEL + 3]
    else:
        vel = row[W_VEL : W_VEL + 3].copy()
        x_ref, rate = row[W_A : W_A + 3] + t * vel, vel
    res[:3] = x - x_ref
    ff[:3] = rate
    jac[:3, :dof] = J_x
    ind[:3, :dof] = J_x


def pack_position(task: Any, row: FloatArray, dof: int) -> None:
    """Follow the reference (no point), or the point [m] and its velocity [m/s]."""
    row[W_FOLLOW] = 1.0 if task.point is None else 0.0
    if task.point is not None:
        row[W_A : W_A + 3] = task.point
    row[W_VEL : W_VEL + 3] = task.velocity


TWIN = shipped(EuclideanTwin(PositionTask, 0.0, position_twin, pack_position))
