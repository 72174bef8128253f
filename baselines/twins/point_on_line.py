"""The Euclidean twin of :class:`~cgactl.control.tasks.PointOnLine`: n × (x − p(t)) [m] for
the line (n, m) through p = n × m moving at v, n × J_x, n × v."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.parts import across, cross, cross_cols, pack_line, rows_times, unpack
from cgactl.baselines.twins.record import W_A, W_B, W_VEL, EuclideanTwin, shipped
from cgactl.control.tasks import PointOnLine

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def point_on_line_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    dof = q.shape[0]
    x, _, J_x, _ = unpack(kin, dof)
    n, vel = row[W_A : W_A + 3].copy(), row[W_VEL : W_VEL + 3].copy()
    p = cross(n, row[W_B : W_B + 3].copy()) + t * vel
    J = np.empty((3, dof))
    cross_cols(n, J_x, J)
    res[:3] = cross(n, x - p)
    ff[:3] = cross(n, vel)
    jac[:3, :dof] = J
    rows_times(across(n), J, ind[:2])


TWIN = shipped(EuclideanTwin(PointOnLine, 7.0, point_on_line_twin, pack_line))
