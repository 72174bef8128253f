"""The Euclidean twin of :class:`~cgactl.control.tasks.PointOnSphere`: the tool point's
distance to the sphere |x − c(t)| − ρ [m], (x − c)ᵀ J_x / |x − c|, (x − c)·v / |x − c|."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.parts import pack_sphere, sphere_distance, unpack
from cgactl.baselines.twins.record import EuclideanTwin, shipped
from cgactl.control.tasks import PointOnSphere

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def signed_sphere(
    sign: float, row: FloatArray, t: float, kin: FloatArray, dof: int, res: FloatArray,
    jac: FloatArray, ff: FloatArray, ind: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """``sign`` times the distance to the sphere, its Jacobian and its feed-forward."""
    x, _, J_x, _ = unpack(kin, dof)
    J = np.empty(dof)
    distance, rate = sphere_distance(row, t, x, J_x, J)
    res[0], ff[0] = sign * distance, sign * rate
    for j in range(dof):
        jac[0, j] = sign * J[j]
        ind[0, j] = jac[0, j]


@njit(cache=True, error_model="numpy")
def sphere_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    signed_sphere(1.0, row, t, kin, q.shape[0], res, jac, ff, ind)


TWIN = shipped(EuclideanTwin(PointOnSphere, 6.0, sphere_twin, pack_sphere))
