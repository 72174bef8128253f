"""The Euclidean twin of :class:`~cgactl.control.tasks.AxisOnLine`: (n − n_L, c × n − m_L(t))
with m_L(t) = m_L + t (v × n_L), the tool line's Plücker rows, and (0, v × n_L)."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.parts import cross, line_rows, pack_line, tool_line, unpack
from cgactl.baselines.twins.record import W_A, W_B, W_VEL, EuclideanTwin, shipped
from cgactl.control.tasks import AxisOnLine

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def axis_on_line_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    x, line, J_x, J_w = unpack(kin, q.shape[0])
    n, c, J_n, J_c = tool_line(x, line, J_x, J_w)
    n_L, vel = row[W_A : W_A + 3].copy(), row[W_VEL : W_VEL + 3].copy()
    m_L = row[W_B : W_B + 3] + t * cross(vel, n_L)
    res[:3] = n - n_L
    res[3:6] = cross(c, n) - m_L
    ff[:3] = 0.0
    ff[3:6] = cross(vel, n_L)
    line_rows(n, c, J_n, J_c, jac, ind)


TWIN = shipped(EuclideanTwin(AxisOnLine, 10.0, axis_on_line_twin, pack_line))
