"""A :class:`~cgactl.control.TaskLaw` as numbers and its task rows in compiled code (numba), for
the QP controller's fast path (:mod:`baselines.qp_rows`, :mod:`baselines.qp_fast`):
:func:`law_params` packs the law (``cgactl.control.compiled.layout`` ``L_*``), :func:`task_rows`
evaluates ``TaskLaw.task`` on the tool point and line: the errors x' − x_ref and e_o (eq. 38,
direction or line mode), the task velocities ``feed-forward − K e``, the rows [J_x; J_o] and the
independent rows of the combination. (The tracking controller's own compiled path is the
task-list engine over ``law.tasks()``.)
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.control.compiled import layout as lay
from cgactl.control.compiled.linalg import tangent_rows
from cgactl.control.compiled.task_parts import line_rows
from cgactl.control.dls import DampedPinv, PlainPinv
from cgactl.control.law import TaskLaw

FloatArray = NDArray[np.float64]


def law_params(law: TaskLaw) -> FloatArray | None:
    """The law as a ``(LAW_SIZE,)`` array, or None for a law the compiled step does not do."""
    if type(law) is not TaskLaw:
        return None
    pinv = law.pinv_solver
    out = np.zeros(lay.LAW_SIZE)
    out[lay.L_MODE] = 1.0 if law.orientation_mode == "line" else 0.0
    out[lay.L_COMB] = lay.COMBINATION_CODES[law.combination]
    if type(pinv) is DampedPinv:
        out[lay.L_PINV] = 1.0
        out[lay.L_ALPHA0] = float(pinv.alpha0)
        out[lay.L_HS] = float(pinv.h_s)
        out[lay.L_SCHED] = 0.0 if pinv.schedule == "linear" else 1.0
    elif type(pinv) is not PlainPinv:
        return None
    out[lay.L_RTOL] = float(pinv.rtol)
    out[lay.L_HMEAS] = 0.0 if law.h_measure == "position" else 1.0
    k1 = np.asarray(law.k1, dtype=np.float64)
    k2 = np.asarray(law.k2, dtype=np.float64)
    out[lay.L_K1 : lay.L_K1 + 3] = k1
    out[lay.L_K2 : lay.L_K2 + k2.size] = k2
    return out


@njit(cache=True)
def task_rows(
    law: FloatArray, ref: FloatArray, pl: FloatArray, JL: FloatArray, Jxw: FloatArray,
    e: FloatArray, rate: FloatArray, v: FloatArray, B: FloatArray, J: FloatArray,
    Jind: FloatArray, full_J: bool,
) -> tuple[float, float, int, int, int]:  # fmt: skip  # pragma: no cover - compiled
    """The task of ``law.TaskLaw.task`` on the tool point and line ``pl``: errors ``e``,
    task velocities ``v`` (the feed-forward ``rate`` minus the gains times the errors), the
    rows J = [J_x; J_o] (written in line mode or with ``full_J``) and the independent rows
    ``Jind`` of the combination. Returns (V_p, V_o) before the ½, and (m, ni, row0): the
    combination's rows in J, its independent rows and its first row in J."""
    dof = JL.shape[1]
    line_mode = law[lay.L_MODE] == 1.0
    combination = law[lay.L_COMB]
    # ---- errors and task velocities (law.TaskLaw.task)
    x1, x2, x3 = ref[lay.R_POS], ref[lay.R_POS + 1], ref[lay.R_POS + 2]
    u1, u2, u3 = ref[lay.R_VEL], ref[lay.R_VEL + 1], ref[lay.R_VEL + 2]
    r1, r2, r3 = ref[lay.R_DIR], ref[lay.R_DIR + 1], ref[lay.R_DIR + 2]
    w1, w2, w3 = ref[lay.R_RATE], ref[lay.R_RATE + 1], ref[lay.R_RATE + 2]
    n_o = 6 if line_mode else 3
    for k in range(3):
        e[k] = pl[k] - ref[lay.R_POS + k]
        e[3 + k] = pl[3 + k] - ref[lay.R_DIR + k]
        rate[k] = ref[lay.R_RATE + k]
    if line_mode:  # L_ref = (n_ref, x_ref × n_ref), its rate (ṅ, ẋ × n + x × ṅ)
        e[6] = pl[6] - (x2 * r3 - x3 * r2)
        e[7] = pl[7] - (x3 * r1 - x1 * r3)
        e[8] = pl[8] - (x1 * r2 - x2 * r1)
        rate[3] = (u2 * r3 - u3 * r2) + (x2 * w3 - x3 * w2)
        rate[4] = (u3 * r1 - u1 * r3) + (x3 * w1 - x1 * w3)
        rate[5] = (u1 * r2 - u2 * r1) + (x1 * w2 - x2 * w1)
    V_p = 0.0
    V_o = 0.0
    for k in range(3):
        v[k] = ref[lay.R_VEL + k] - law[lay.L_K1 + k] * e[k]
        V_p += e[k] * e[k]
    for k in range(n_o):
        v[3 + k] = rate[k] - law[lay.L_K2 + k] * e[3 + k]
        V_o += e[3 + k] * e[3 + k]
    # ---- task rows: J = [J_x; J_o] (by combination), Jind = independent rows
    tangent_rows(pl[3], pl[4], pl[5], B)
    if combination == lay.POSITION:
        m, ni, row0 = 3, 3, 0
    elif combination == lay.ORIENTATION:
        m, ni, row0 = n_o, (4 if line_mode else 2), 3
    else:
        m, ni, row0 = 3 + n_o, 5, 0
    for j in range(dof):
        if full_J or line_mode:
            for k in range(3):
                J[k, j] = Jxw[k, j]
            for k in range(n_o):
                J[3 + k, j] = JL[k, j]
        d1 = B[0] * JL[0, j] + B[1] * JL[1, j] + B[2] * JL[2, j]
        d2 = B[3] * JL[0, j] + B[4] * JL[1, j] + B[5] * JL[2, j]
        if combination == lay.POSITION:
            for k in range(3):
                Jind[k, j] = Jxw[k, j]
        elif combination == lay.ORIENTATION:
            if not line_mode:  # line mode: the line task's four rows, below
                Jind[0, j], Jind[1, j] = d1, d2
        else:
            for k in range(3):
                Jind[k, j] = Jxw[k, j]
            Jind[3, j], Jind[4, j] = d1, d2
    if combination == lay.ORIENTATION and line_mode:  # the line task's rows (task_eval)
        line_rows(pl[3:9].copy(), JL, B, Jind)
    return V_p, V_o, m, ni, row0
