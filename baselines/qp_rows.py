"""The QP controller's task rows, velocity box, QP matrices and diagnostics in one numba call.

:func:`qp_rows` does for :class:`baselines.qp.QPController` (a :class:`~cgactl.control.TaskLaw`
over a :class:`~cgactl.SerialChain`) what ``kinematics(q)``, ``law.task``, the velocity box,
the QP assembly and the diagnostics of ``ControlOutput`` do in Python: the chain's kinematics
kernel, the errors and task velocities ``feed-forward − K e`` (the formulas of
:func:`baselines.law_rows.task_rows`), the rows ``[J_x; J_o]``, the independent rows,
the box of :func:`baselines.qp_solver.box_into`, ``P``, ``p`` and P's upper triangle
(:func:`least_squares`, the compiled paths' one assembly) and h, manipulability, σ_min,
condition and V_p, V_o. Everything lands in one flat array ``out`` (offsets :func:`offsets`);
the solve and the refinement are the Python path's
(:meth:`baselines.qp_solver.QPDifferentialIK.solve_assembled`). The closed loop around them
is :mod:`cgactl.control.compiled.integrate`'s.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.law_rows import task_rows
from cgactl.baselines.qp_solver import box_into
from cgactl.chain.kernels import kinematics_one
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled.linalg import manipulability, sigma_range, singular_values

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
    (9, n), the independent rows (6, n), lb, ub (n each), P (n, n), p (n), P's upper triangle
    (n(n+1)/2), and the total size."""
    o_JL = O_JXW + 6 * n
    o_E = o_JL + 6 * n
    o_diag = o_E + 9
    o_v = o_diag + lay.DIAG_SIZE
    o_J = o_v + 9
    o_ind = o_J + 9 * n
    o_lb = o_ind + 6 * n
    o_ub = o_lb + n
    o_P = o_ub + n
    o_p = o_P + n * n
    o_Px = o_p + n
    total = o_Px + n * (n + 1) // 2
    return o_JL, o_E, o_diag, o_v, o_J, o_ind, o_lb, o_ub, o_P, o_p, o_Px, total


@njit(cache=True)
def least_squares(
    J: FloatArray, v: FloatArray, a: int, b: int, eps: float, P: FloatArray, p: FloatArray,
    Px: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """The compiled paths' least-squares QP (``QPBackend.assemble`` is the Python paths'):
    ``P = JᵀJ + εI`` (n, n), ``p = −Jᵀv`` over rows a:b of J and v, and P's upper triangle in
    OSQP's CSC order (column j holds rows 0..j) into Px."""
    n = P.shape[0]
    idx = 0
    for c in range(n):
        acc = 0.0
        for k in range(a, b):
            acc += J[k, c] * v[k]
        p[c] = -acc
        for r in range(c + 1):
            acc = 0.0
            for k in range(a, b):
                acc += J[k, r] * J[k, c]
            if r == c:
                acc += eps
            P[r, c] = acc
            P[c, r] = acc
            Px[idx] = acc
            idx += 1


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
    o_JL, o_E, o_diag, o_v, o_J, o_ind, o_lb, o_ub, o_P, o_p, o_Px, total = offsets(n)
    pose = out[O_POSE : O_POSE + 16].reshape((4, 4))
    pl = out[O_PL:O_JXW]
    Jxw, JL = out[O_JXW:o_JL].reshape((6, n)), out[o_JL:o_E].reshape((6, n))
    e, diag, v = out[o_E : o_E + 9], out[o_diag:o_v], out[o_v:o_J]
    J = out[o_J:o_ind].reshape((9, n))
    Jind = out[o_ind:o_lb].reshape((6, n))
    lb, ub = out[o_lb:o_ub], out[o_ub:o_P]
    kinematics_one(chain, q, pose, pl, JL, Jxw)
    for k in range(9):
        if not math.isfinite(pl[k]):
            return lay.FAIL_KIN
    for k in range(6):
        for j in range(n):
            if not (math.isfinite(JL[k, j]) and (k >= 3 or math.isfinite(Jxw[k, j]))):
                return lay.FAIL_KIN
    # ---- the velocity box
    dt, tol, eps = box[3 * n + B_DT], box[3 * n + B_TOL], box[3 * n + B_EPS]
    if box_into(q, box[:n], box[n : 2 * n], box[2 * n : 3 * n], dt, tol, lb, ub) >= 0:
        return FAIL_LIMIT
    # ---- errors, task velocities and rows (law.TaskLaw.task, law_rows.task_rows)
    V_p, V_o, m, ni, row0 = task_rows(law, ref, pl, JL, Jxw, e, rate, v, B, J, Jind, True)
    P = out[o_P:o_p].reshape((n, n))
    least_squares(J, v, row0, row0 + m, eps, P, out[o_p:o_Px], out[o_Px:total])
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
    diag[lay.D_VP] = 0.5 * V_p
    diag[lay.D_VO] = 0.5 * V_o
    diag[lay.D_ALPHA] = 0.0
    diag[lay.D_H] = h
    diag[lay.D_MANIP] = manip
    diag[lay.D_SMIN], diag[lay.D_COND], _ = sigma_range(sig, r, 0.0)
    return lay.OK
