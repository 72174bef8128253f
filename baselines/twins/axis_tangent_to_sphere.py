"""The Euclidean twin of :class:`~cgactl.control.tasks.AxisTangentToSphere`: |w| − ρ [m],
w = n × (c(t) − c') for the tool axis (n, c') and the sphere's centre c moving at v, with the
Jacobian wᵀ(−(c − c') × J_n − n × J_c')/|w| and the feed-forward −w·(n × v)/|w|. Where
|w| ≤ ``THROUGH_CENTRE_TOL`` (the axis through the centre, no gradient) the kernel writes NaN
and the Python path raises DegenerateGeometryError."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.parts import axis_to_point, cross, dot, pack_sphere, row_times
from cgactl.baselines.twins.record import W_A, W_S, W_VEL, EuclideanTwin, shipped
from cgactl.control.tasks import AxisTangentToSphere
from cgactl.control.tasks.axis_tangent_to_sphere import THROUGH_CENTRE, THROUGH_CENTRE_TOL
from cgactl.errors import DegenerateGeometryError

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def axis_tangent_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    dof = q.shape[0]
    vel = row[W_VEL : W_VEL + 3].copy()
    n, arm, J_arm = axis_to_point(row[W_A : W_A + 3] + t * vel, kin, dof)
    w = cross(n, arm)
    d = math.sqrt(dot(w, w))
    J = np.empty(dof)
    row_times(w, J_arm, J)
    if not d > THROUGH_CENTRE_TOL:  # the axis through the centre: NaN fails the step
        d = math.nan
    res[0] = d - row[W_S]
    ff[0] = -dot(w, cross(n, vel)) / d
    for j in range(dof):
        jac[0, j] = J[j] / d
        ind[0, j] = jac[0, j]


def through_centre(task: Any) -> DegenerateGeometryError:
    """The error of the axis through the sphere's centre."""
    return DegenerateGeometryError(task.target.what, THROUGH_CENTRE)


TWIN = shipped(EuclideanTwin(AxisTangentToSphere, 15.0, axis_tangent_twin, pack_sphere,
                             fails=through_centre))  # fmt: skip
