"""The Euclidean twin of :class:`~cgactl.control.tasks.PointOnCircle`: (n·(x − c(t)),
|x − c(t)| − ρ) [m] for the circle of normal n, centre c moving at v and radius ρ, with the
Jacobians (nᵀ J_x, (x − c)ᵀ J_x / |x − c|) and the feed-forward (n·v, (x − c)·v / |x − c|)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.parts import dot, row_times, unpack
from cgactl.baselines.twins.record import W_A, W_B, W_S, W_VEL, EuclideanTwin, shipped
from cgactl.control.tasks import PointOnCircle

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def point_on_circle_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    dof = q.shape[0]
    x, _, J_x, _ = unpack(kin, dof)
    normal, vel = row[W_A : W_A + 3].copy(), row[W_VEL : W_VEL + 3].copy()
    offset = x - (row[W_B : W_B + 3] + t * vel)
    r = math.sqrt(dot(offset, offset))
    J0 = np.empty(dof)
    J1 = np.empty(dof)
    row_times(normal, J_x, J0)
    row_times(offset, J_x, J1)
    J1 = J1 / r
    res[0], res[1] = dot(normal, offset), r - row[W_S]
    ff[0], ff[1] = dot(normal, vel), dot(offset, vel) / r
    jac[0, :dof], jac[1, :dof] = J0, J1
    ind[0, :dof], ind[1, :dof] = J0, J1


def pack_circle(task: Any, row: FloatArray, dof: int) -> None:
    """The circle's normal, centre [m], radius [m] and velocity [m/s]."""
    row[W_A : W_A + 3], row[W_B : W_B + 3] = task.normal, task.centre
    row[W_S], row[W_VEL : W_VEL + 3] = task.radius, task.velocity


TWIN = shipped(EuclideanTwin(PointOnCircle, 8.0, point_on_circle_twin, pack_circle))
