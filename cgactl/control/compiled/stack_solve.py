"""The solve of a compiled task-list step after its tasks were evaluated (numba), shared by the
step over a :class:`~cgactl.SerialChain` (:mod:`.stack_step`) and the one over a kinematics
feed (:mod:`.task_feed`): each level's rows ``√w J`` and velocities ``√w (f − K e)`` (a task
with a basis on its independent rows), h on J_x or on the measured independent rows, the
damping α of :class:`~cgactl.control.DampedPinv` (eq. 43; 0 for
:class:`~cgactl.control.PlainPinv`), :func:`cgactl.control.hierarchy.solve_levels` (the exact
Moore–Penrose projectors when damped and ``exact_null``; the Jacobi SVDs of the first level and
of the measured rows start from their previous rotations), then e_p, e_o and the diagnostics
of ``control_output``: V_p, V_o (over the whole residual of the task that gives e_o: a line's
six), α, h, the manipulability of J_x, σ_min and the condition of the independent rows and
dof − their rank.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.task_layout as tl
from cgactl.control.compiled.linalg import manipulability, pinv, pinv_warm, sigma_range
from cgactl.control.controller import RANK_RTOL

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True)
def _matvec_add(
    P: FloatArray, n: int, m: int, v: FloatArray, out: FloatArray
) -> None:  # pragma: no cover - compiled
    """``out[:n] += P[:n, :m] v[:m]``."""
    for a in range(n):
        acc = 0.0
        for k in range(m):
            acc += P[a, k] * v[k]
        out[a] = out[a] + acc


@njit(cache=True)
def level_rows(
    rows: FloatArray, order: IntArray, RES: FloatArray, FF: FloatArray, JAC: FloatArray,
    IND: FloatArray, BAS: FloatArray, tmp: FloatArray, VA: FloatArray, JA: FloatArray, dof: int,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """``TaskStack.level_rows`` of the tasks ``order``: the rows ``√w J`` into ``JA`` and the
    velocities ``√w (f − K e)`` into ``VA`` (a task with a basis on its independent rows, √w
    only for a weighted task); ``tmp`` is scratch. Returns the number of rows written."""
    m = 0
    for i in order:
        row = rows[i]
        dim, nind = int(row[tl.T_DIM]), int(row[tl.T_NIND])
        scale = row[tl.T_SCALE] == 1.0
        root = row[tl.T_ROOT] if scale else 1.0
        for k in range(dim):
            tmp[k] = FF[i, k] - row[tl.T_GAIN + k] * RES[i, k]
        if row[tl.T_BASIS] == 1.0:  # solved on its independent rows
            for a in range(nind):
                acc = 0.0
                for k in range(dim):
                    acc += BAS[i, a, k] * tmp[k]
                VA[m + a] = root * acc if scale else acc
                for j in range(dof):
                    JA[m + a, j] = root * IND[i, a, j] if scale else IND[i, a, j]
            m += nind
        else:
            for k in range(dim):
                VA[m + k] = root * tmp[k] if scale else tmp[k]
                for j in range(dof):
                    JA[m + k, j] = root * JAC[i, k, j] if scale else JAC[i, k, j]
            m += dim
    return m


@njit(cache=True)
def solve_stack(
    stack: FloatArray, rows: FloatArray, order: IntArray, starts: IntArray, measured: IntArray,
    ref: FloatArray, mats: tuple[FloatArray, ...], cubes: tuple[FloatArray, ...],
    vecs: tuple[FloatArray, ...], qdot: FloatArray, diag: FloatArray, want_diag: bool,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """q̇ [rad/s] into ``qdot`` from every task's residual ``mats[M_RES]``, feed-forward
    ``mats[M_FF]``, Jacobian, independent rows and basis (``cubes``), the tool point and line
    ``vecs[V_PL]`` and [J_x; J_w] ``mats[M_JXW]``; e_p and e_o into ``vecs[V_E]`` and
    (``want_diag``) the diagnostics into ``diag`` (task_layout D_*). ``order[starts[l]:
    starts[l+1]]`` are level l's tasks, ``measured`` the tasks of h (task measure), σ_min and
    the rank. Returns OK or a layout.FAIL_* code."""
    dof = qdot.shape[0]
    Jxw, RES, FF = mats[tl.M_JXW], mats[tl.M_RES], mats[tl.M_FF]
    JA, JI, P, P2, N, JS = (mats[tl.M_JA], mats[tl.M_JI], mats[tl.M_P], mats[tl.M_P2],
                            mats[tl.M_N], mats[tl.M_JS])  # fmt: skip
    W, V, G = mats[tl.M_W], mats[tl.M_V], mats[tl.M_G]
    JAC, IND, BAS = cubes[tl.C_JAC], cubes[tl.C_IND], cubes[tl.C_BAS]
    pl, VA, tmp, s, sig = vecs[tl.V_PL], vecs[tl.V_VA], vecs[tl.V_TMP], vecs[tl.V_S], vecs[tl.V_SIG]
    E = vecs[tl.V_E]
    # ---- the levels' rows (TaskStack.level_rows)
    level_rows(rows, order, RES, FF, JAC, IND, BAS, tmp, VA, JA, dof)
    # counters start at a plain int: from a literal 0 (or 3) numba's type inference would
    # compile pinv, pinv_warm and manipulability once more for that literal on a cold cache
    zero = dof - dof
    three = zero + 3
    ni = zero
    for i in measured:
        for a in range(int(rows[i, tl.T_NIND])):
            for j in range(dof):
                JI[ni, j] = IND[i, a, j]
            ni += 1
    # ---- h, α and the levels (hierarchy.solve_levels)
    h = (
        manipulability(Jxw, three, dof, G)
        if stack[tl.S_HMEAS] == 0.0
        else manipulability(JI, ni, dof, G)
    )
    alpha = 0.0
    if stack[tl.S_PINV] == 1.0 and h < stack[tl.S_HS]:
        ratio = 1.0 - h / stack[tl.S_HS]
        alpha = stack[tl.S_ALPHA0] * (ratio if stack[tl.S_SCHED] == 0.0 else ratio * ratio)
    rtol = stack[tl.S_RTOL]
    levels = starts.shape[0] - 1
    first = zero
    for p in range(starts[0], starts[1]):
        i = order[p]
        first += int(rows[i, tl.T_NIND] if rows[i, tl.T_BASIS] == 1.0 else rows[i, tl.T_DIM])
    if stack[tl.S_COLD] == 1.0:  # structurally dependent rows: a warm start's rotations
        known = pinv(JA, first, dof, alpha, rtol, P, W, V, s, sig)  # amplify their round-off
    else:
        known = pinv_warm(JA, first, dof, alpha, rtol, P, W, V, s, sig, mats[tl.M_WARM])
    if known < 0:
        return lay.FAIL_LINALG
    reuse = stack[tl.S_REUSE] == 1.0
    if reuse:
        keep = vecs[tl.V_KEEP]
        for a in range(known):
            keep[a] = sig[a]
    for a in range(dof):
        qdot[a] = 0.0
    _matvec_add(P, dof, first, VA, qdot)
    if levels > 1:
        exact = stack[tl.S_EXACT] == 1.0 and alpha > 0.0
        proj = P
        if exact:
            if pinv(JA, first, dof, 0.0, rtol, P2, W, V, s, sig) < 0:
                return lay.FAIL_LINALG
            proj = P2
        for a in range(dof):  # N = I − proj J_1
            for b in range(dof):
                acc = 0.0
                for k in range(first):
                    acc += proj[a, k] * JA[k, b]
                N[a, b] = (1.0 if a == b else 0.0) - acc
        off = first
        for lev in range(1, levels):
            mk = zero
            for p in range(starts[lev], starts[lev + 1]):
                i = order[p]
                mk += int(rows[i, tl.T_NIND] if rows[i, tl.T_BASIS] == 1.0 else rows[i, tl.T_DIM])
            for k in range(mk):  # J_sec = J_k N and the residual v_k − J_k q̇
                acc = 0.0
                for b in range(dof):
                    acc += JA[off + k, b] * qdot[b]
                tmp[k] = VA[off + k] - acc
                for b in range(dof):
                    acc = 0.0
                    for c in range(dof):
                        acc += JA[off + k, c] * N[c, b]
                    JS[k, b] = acc
            if pinv(JS, mk, dof, alpha, rtol, P, W, V, s, sig) < 0:
                return lay.FAIL_LINALG
            _matvec_add(P, dof, mk, tmp, qdot)
            if lev < levels - 1:
                Q = P
                if exact:
                    if pinv(JS, mk, dof, 0.0, rtol, P2, W, V, s, sig) < 0:
                        return lay.FAIL_LINALG
                    Q = P2
                for a in range(dof):
                    for b in range(dof):
                        acc = 0.0
                        for k in range(mk):
                            acc += Q[a, k] * JS[k, b]
                        N[a, b] = N[a, b] - acc
            off += mk
    for a in range(dof):
        if not math.isfinite(qdot[a]):
            return lay.FAIL_QDOT
    # ---- e_p, e_o (tasks.controller.diagnostic_task) and the diagnostics (control_output)
    ip, io = int(stack[tl.S_EP]), int(stack[tl.S_EO])
    for k in range(3):
        E[k] = RES[ip, k] if ip >= 0 else pl[k] - ref[lay.R_POS + k]
        E[3 + k] = RES[io, k] if io >= 0 else pl[3 + k] - ref[lay.R_DIR + k]
    if not want_diag:
        return lay.OK
    V_p = E[0] * E[0] + E[1] * E[1] + E[2] * E[2]
    V_o = 0.0  # over the whole residual of task S_EO (a line's six), else n' − n_ref
    for k in range(int(rows[io, tl.T_DIM]) if io >= 0 else 3):
        V_o += RES[io, k] * RES[io, k] if io >= 0 else E[3 + k] * E[3 + k]
    diag[lay.D_VP] = 0.5 * V_p
    diag[lay.D_VO] = 0.5 * V_o
    diag[lay.D_ALPHA] = alpha
    diag[lay.D_H] = h
    diag[lay.D_MANIP] = h if stack[tl.S_HMEAS] == 0.0 else manipulability(Jxw, three, dof, G)
    r = zero
    if reuse:
        r = known
        for a in range(r):
            sig[a] = vecs[tl.V_KEEP][a]
    elif ni > 0:  # warm-started like the first level (P2 is free here)
        r = pinv_warm(JI, ni, dof, 0.0, rtol, P2, W, V, s, sig, mats[tl.M_WARM_IND])
        if r < 0:
            return lay.FAIL_LINALG
    diag[lay.D_SMIN], diag[lay.D_COND], rank = sigma_range(sig, r, RANK_RTOL)
    diag[tl.D_NULL] = float(dof - rank)
    return lay.OK
