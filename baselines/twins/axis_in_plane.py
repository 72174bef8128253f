"""The Euclidean twin of :class:`~cgactl.control.tasks.AxisInPlane`: (n·n_π, n_π·x − d(t))
with the Jacobians (n_π·(ω × n), n_πᵀ J_x) and the feed-forward (0, n_π·v)."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.parts import (
    direction_rates,
    dot,
    pack_plane,
    plane_height,
    row_times,
    unpack,
)  # fmt: skip
from cgactl.baselines.twins.record import W_A, EuclideanTwin, shipped
from cgactl.control.tasks import AxisInPlane

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def axis_in_plane_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    dof = q.shape[0]
    x, line, J_x, J_w = unpack(kin, dof)
    J = np.empty(dof)
    height, speed = plane_height(row, t, x, J_x, J)
    n, normal = line[:3].copy(), row[W_A : W_A + 3].copy()
    angle = np.empty(dof)
    row_times(normal, direction_rates(n, J_w), angle)
    res[0], res[1] = dot(normal, n), height
    ff[0], ff[1] = 0.0, speed
    jac[0, :dof], jac[1, :dof] = angle, J
    ind[0, :dof], ind[1, :dof] = angle, J


TWIN = shipped(EuclideanTwin(AxisInPlane, 11.0, axis_in_plane_twin, pack_plane))
