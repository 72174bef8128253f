"""The QP controller's task rows, velocity box, QP matrices and diagnostics in one numba call.

:func:`qp_rows` does for :class:`baselines.qp.QPController` (a :class:`~cgactl.control.TaskLaw`
over a :class:`~cgactl.SerialChain`) what ``kinematics(q)``, ``law.task``, the velocity box,
the QP assembly and the diagnostics of ``ControlOutput`` do in Python: the chain's kinematics
kernel, the errors and task velocities ``feed-forward − K e`` (the formulas of
:func:`cgactl.control.compiled.step.law_step`), the rows ``[J_x; J_o]``, the independent rows,
``P = JᵀJ + εI``, ``p = −Jᵀv`` (and P's upper triangle in OSQP's CSC order), the box of
:func:`baselines.qp_solver.box_into`, and h, manipulability, σ_min, condition and V_p, V_o.
Everything lands in one flat array ``out`` (offsets :func:`offsets`); the QP solve stays in
daqp/OSQP.

:func:`refine_box` is :func:`baselines.qp_solver._refine_on_active_set` without allocation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.qp_common import SOLVER_INFINITY
from cgactl.chain.kernels import kinematics_one
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled.linalg import manipulability, singular_values
from cgactl.control.compiled.step import task_rows

FloatArray = NDArray[np.float64]
#: return code: q is outside the joint limits by more than the tolerance (JointLimitError)
FAIL_LIMIT = 16
#: ``box`` layout after the three ``(dof,)`` blocks lower, upper, velocity limit
B_DT, B_TOL, B_EPS = 0, 1, 2
#: offsets of ``out``: pose (16), point/line (9), then [J_x; J_w] (6, n) and J_L (6, n) (so far
#: the layout of :class:`cgactl.chain.result.PackedKinematics`), errors (9), diagnostics,
#: v = [v_p; v_o] (9), then the blocks of :func:`offsets`
O_POSE, O_PL, O_JXW = 0, 16, 25


@njit(cache=True)
def offsets(n: int) -> tuple[int, int, int, int, int, int, int, int, int, int, int, int]:
    """Offsets in ``out`` of J_L (6, n), the errors (9), the diagnostics, v (9), ``[J_x; J_o]``
    (9, n), the independent rows (6, n), P (n, n), p, lb, ub (n each), P's upper triangle
    (n(n+1)/2), and the total size."""
    o_JL = O_JXW + 6 * n
    o_E = o_JL + 6 * n
    o_diag = o_E + 9
    o_v = o_diag + lay.DIAG_SIZE
    o_J = o_v + 9
    o_ind = o_J + 9 * n
    o_P = o_ind + 6 * n
    o_p = o_P + n * n
    o_lb = o_p + n
    o_ub = o_lb + n
    o_Px = o_ub + n
    total = o_Px + n * (n + 1) // 2
    return o_JL, o_E, o_diag, o_v, o_J, o_ind, o_P, o_p, o_lb, o_ub, o_Px, total


def work_size(n: int) -> int:
    """Length of the scratch array of :func:`qp_rows` for n joints."""
    big = max(n, 9)
    return 2 * big * big + 48 + big


@njit(cache=True)
def qp_rows(
    chain: FloatArray, law: FloatArray, q: FloatArray, ref: FloatArray, box: FloatArray,
    work: FloatArray, out: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """Fill ``out`` (module docstring) for configuration q and the reference sample ``ref``
    (layout R_*); ``box`` is ``[lower, upper, velocity_limit, dt, tolerance, ε]``. Returns
    layout.OK, a FAIL_* code or FAIL_LIMIT."""
    n = q.shape[0]
    for j in range(n):
        if not math.isfinite(q[j]):
            return lay.FAIL_Q
    big = max(n, 9)
    W = work[: big * big].reshape((big, big))
    V = work[big * big : 2 * big * big].reshape((big, big))
    w1 = 2 * big * big
    G = work[w1 : w1 + 36].reshape((6, 6))
    sig = work[w1 + 36 : w1 + 36 + big]
    B = work[w1 + 36 + big : w1 + 42 + big]
    rate = work[w1 + 42 + big : w1 + 48 + big]
    o_JL, o_E, o_diag, o_v, o_J, o_ind, o_P, o_p, o_lb, o_ub, o_Px, _ = offsets(n)
    pose = out[O_POSE : O_POSE + 16].reshape((4, 4))
    pl = out[O_PL:O_JXW]
    Jxw, JL = out[O_JXW:o_JL].reshape((6, n)), out[o_JL:o_E].reshape((6, n))
    e, diag, v = out[o_E : o_E + 9], out[o_diag:o_v], out[o_v:o_J]
    J = out[o_J:o_ind].reshape((9, n))
    Jind = out[o_ind:o_P].reshape((6, n))
    P = out[o_P:o_p].reshape((n, n))
    p, lb, ub = out[o_p:o_lb], out[o_lb:o_ub], out[o_ub:o_Px]
    Px = out[o_Px : o_Px + n * (n + 1) // 2]
    kinematics_one(chain, q, pose, pl, JL, Jxw)
    for k in range(9):
        if not math.isfinite(pl[k]):
            return lay.FAIL_KIN
    for k in range(6):
        for j in range(n):
            if not (math.isfinite(JL[k, j]) and (k >= 3 or math.isfinite(Jxw[k, j]))):
                return lay.FAIL_KIN
    # ---- the velocity box (qp_solver.box_into)
    dt, tol, eps = box[3 * n + B_DT], box[3 * n + B_TOL], box[3 * n + B_EPS]
    for i in range(n):
        if q[i] < box[i] - tol or q[i] > box[n + i] + tol:
            return FAIL_LIMIT
    for i in range(n):
        inside = min(max(q[i], box[i]), box[n + i])
        lo = max(-box[2 * n + i], (box[i] - inside) / dt)
        hi = min(box[2 * n + i], (box[n + i] - inside) / dt)
        lb[i] = max(lo, -SOLVER_INFINITY)
        ub[i] = min(hi, SOLVER_INFINITY)
    # ---- errors, task velocities and rows (law.TaskLaw.task, compiled.step.task_rows)
    V_p, V_o, m, ni, row0 = task_rows(law, ref, pl, JL, Jxw, e, rate, v, B, J, Jind, True)
    # ---- the QP: P = JᵀJ + εI, p = −Jᵀv over the combination's rows
    idx = 0
    for c in range(n):
        acc = 0.0
        for k in range(row0, row0 + m):
            acc += J[k, c] * v[k]
        p[c] = -acc
        for r in range(c + 1):
            acc = 0.0
            for k in range(row0, row0 + m):
                acc += J[k, r] * J[k, c]
            if r == c:
                acc += eps
            P[r, c] = acc
            P[c, r] = acc
            Px[idx] = acc
            idx += 1
    # ---- diagnostics (control_output): α = 0, the QP has no adaptive damping
    if law[lay.L_HMEAS] == 0.0:
        h = manipulability(Jxw, 3, n, G)
        manip = h
    else:
        h = manipulability(Jind, ni, n, G)
        manip = manipulability(Jxw, 3, n, G)
    r = singular_values(Jind, ni, n, W, V, sig)
    if r < 0:
        return lay.FAIL_LINALG
    smin = math.inf
    smax = 0.0
    for i in range(r):
        smin = min(smin, sig[i])
        smax = max(smax, sig[i])
    smin = smin if r > 0 else 0.0
    diag[lay.D_VP] = 0.5 * V_p
    diag[lay.D_VO] = 0.5 * V_o
    diag[lay.D_ALPHA] = 0.0
    diag[lay.D_H] = h
    diag[lay.D_MANIP] = manip
    diag[lay.D_SMIN] = smin
    diag[lay.D_COND] = smax / smin if smin > 0.0 else math.inf
    return lay.OK


@njit(cache=True)
def clip_into(x: FloatArray, lb: FloatArray, ub: FloatArray, out: FloatArray) -> None:
    """``out = min(max(x, lb), ub)`` (what the Python path returns after the solve)."""
    for i in range(x.shape[0]):
        out[i] = min(max(x[i], lb[i]), ub[i])


@njit(cache=True)
def refine_box(
    P: FloatArray, p: FloatArray, lb: FloatArray, ub: FloatArray, x: FloatArray, y: FloatArray,
    K: FloatArray, rhs: FloatArray, out: FloatArray,
) -> bool:  # fmt: skip  # pragma: no cover - compiled
    """The exact minimiser on the active set guessed from OSQP's ``(x, y)`` into ``out``, or
    False when it is not a KKT point (the rule of ``qp_solver._refine_on_active_set``: lower
    bound i active when ``x_i − lb_i < −y_i``, upper when ``ub_i − x_i < y_i``; one n×n solve by
    LU with partial pivoting, K and rhs scratch)."""
    n = x.shape[0]
    fixed = False
    for i in range(n):
        low = (x[i] - lb[i]) < -y[i]
        up = ((ub[i] - x[i]) < y[i]) and not low
        if low or up:
            fixed = True
        for j in range(n):
            K[i, j] = (1.0 if i == j else 0.0) if (low or up) else P[i, j]
        rhs[i] = lb[i] if low else (ub[i] if up else -p[i])
    for c in range(n):  # LU with partial pivoting, applied to rhs as it goes
        piv = c
        for i in range(c + 1, n):
            if abs(K[i, c]) > abs(K[piv, c]):
                piv = i
        if K[piv, c] == 0.0:
            return False  # singular (numpy's LinAlgError)
        if piv != c:
            for j in range(n):
                K[c, j], K[piv, j] = K[piv, j], K[c, j]
            rhs[c], rhs[piv] = rhs[piv], rhs[c]
        for i in range(c + 1, n):
            f = K[i, c] / K[c, c]
            for j in range(c + 1, n):
                K[i, j] -= f * K[c, j]
            rhs[i] -= f * rhs[c]
    top = 0.0
    for i in range(n - 1, -1, -1):
        acc = rhs[i]
        for j in range(i + 1, n):
            acc -= K[i, j] * out[j]
        out[i] = acc / K[i, i]
        top = max(top, abs(out[i]))
    if not math.isfinite(top):
        return False
    feasibility = 1e-12 * (1.0 + top)
    for i in range(n):
        if out[i] < lb[i] - feasibility or out[i] > ub[i] + feasibility:
            return False
    if fixed:
        scale = 0.0
        for i in range(n):
            scale = max(scale, abs(p[i]))
        tol = 1e-9 * (1.0 + scale)
        for i in range(n):
            low = (x[i] - lb[i]) < -y[i]
            up = ((ub[i] - x[i]) < y[i]) and not low
            if low or up:
                g = p[i]
                for j in range(n):
                    g += P[i, j] * out[j]
                if (low and g < -tol) or (up and g > tol):
                    return False
    return True
