"""The Euclidean twin of :class:`~cgactl.control.tasks.PointOnPlane`: the tool point's height
n·x − d(t) [m] over the plane moving at v, nᵀ J_x, n·v [m/s]."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.parts import pack_plane, plane_height, unpack
from cgactl.baselines.twins.record import EuclideanTwin, shipped
from cgactl.control.tasks import PointOnPlane

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def plane_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    dof = q.shape[0]
    x, _, J_x, _ = unpack(kin, dof)
    J = np.empty(dof)
    res[0], ff[0] = plane_height(row, t, x, J_x, J)
    jac[0, :dof] = J
    ind[0, :dof] = J


TWIN = shipped(EuclideanTwin(PointOnPlane, 5.0, plane_twin, pack_plane))
