"""The Euclidean twin of :class:`~cgactl.control.tasks.LineTask`: the tool line's Plücker
coordinates (n, c × n) minus the reference sample's line (n_r, x_r × n_r), the Plücker rows,
and the reference line's rate (ṅ_r, v_r × n_r + x_r × ṅ_r)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
from cgactl.baselines.twins.parts import cross, line_rows, tool_line, unpack
from cgactl.baselines.twins.record import W_FOLLOW, EuclideanTwin, shipped
from cgactl.control.tasks import LineTask

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def line_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    x, line, J_x, J_w = unpack(kin, q.shape[0])
    n, c, J_n, J_c = tool_line(x, line, J_x, J_w)
    x_r, v_r = ref[lay.R_POS : lay.R_POS + 3], ref[lay.R_VEL : lay.R_VEL + 3]
    n_r, w_r = ref[lay.R_DIR : lay.R_DIR + 3], ref[lay.R_RATE : lay.R_RATE + 3]
    res[:3] = n - n_r
    res[3:6] = cross(c, n) - cross(x_r, n_r)
    ff[:3] = w_r
    ff[3:6] = cross(v_r, n_r) + cross(x_r, w_r)
    line_rows(n, c, J_n, J_c, jac, ind)


def pack_line_task(task: Any, row: FloatArray, dof: int) -> None:
    """The line task follows the reference sample."""
    row[W_FOLLOW] = 1.0


TWIN = shipped(EuclideanTwin(LineTask, 2.0, line_twin, pack_line_task))
