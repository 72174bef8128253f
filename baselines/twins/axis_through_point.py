"""The Euclidean twin of :class:`~cgactl.control.tasks.AxisThroughPoint`: n × (p(t) − c) [m]
for the tool axis (n, c) and the point p moving at v, its Jacobian −(p − c) × J_n − n × J_c,
the feed-forward −n × v, solved on the 2 rows B J across n."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.parts import across, axis_to_point, cross, rows_times
from cgactl.baselines.twins.record import W_A, W_VEL, EuclideanTwin, shipped
from cgactl.control.tasks import AxisThroughPoint

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def axis_through_point_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    dof = q.shape[0]
    vel = row[W_VEL : W_VEL + 3].copy()
    n, arm, J = axis_to_point(row[W_A : W_A + 3] + t * vel, kin, dof)
    B = across(n)
    res[:3] = cross(n, arm)
    ff[:3] = -cross(n, vel)
    jac[:3, :dof] = J
    rows_times(B, J, ind[:2])
    bas[:2, :3] = B


def pack_point(task: Any, row: FloatArray, dof: int) -> None:
    """The point [m] and its velocity [m/s]."""
    row[W_A : W_A + 3], row[W_VEL : W_VEL + 3] = task.point, task.velocity


TWIN = shipped(EuclideanTwin(AxisThroughPoint, 9.0, axis_through_point_twin, pack_point,
                             basis=True))  # fmt: skip
