"""The Euclidean twin of :class:`~cgactl.control.tasks.InsideSphere`: ρ − |x − c(t)| [m], the
negated distance of :mod:`.point_on_sphere` (inside means ≥ 0)."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.parts import pack_sphere
from cgactl.baselines.twins.point_on_sphere import signed_sphere
from cgactl.baselines.twins.record import EuclideanTwin, shipped
from cgactl.control.tasks import InsideSphere

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def inside_sphere_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    signed_sphere(-1.0, row, t, kin, q.shape[0], res, jac, ff, ind)


TWIN = shipped(EuclideanTwin(InsideSphere, 13.0, inside_sphere_twin, pack_sphere))
