"""The task QP's rows, level constraints, exact-step check and diagnostics in numba calls.

What :class:`baselines.qp_tasks.TaskQPController` does in Python per step once its tasks are
evaluated into the work arrays of :func:`cgactl.control.compiled.task_layout.workspace`
(whoever evaluated them: the compiled CGA tasks over a :class:`~cgactl.SerialChain`,
:mod:`baselines.qp_task_chain`, or a provider's ``task_feed`` hook such as Pinocchio's with
the compiled Euclidean twins, :mod:`baselines.qp_task_feed`):

- :func:`evaluated_rows`: the levels' rows ``√w J`` and velocities ``√w (f − K e)``
  (``TaskStack.level_rows``), the velocity box (:func:`baselines.qp_solver.box_into`) and the
  inequality rows ``J q̇ ≥ f − γ h``;
- :func:`assemble`: level k's QP (``TaskQPController._cascade``): the held rows (an
  orthonormal basis of the higher levels' rows by LAPACK's SVD, as ``numpy.linalg.svd``),
  ``P``, ``p`` and P's upper triangle (:func:`least_squares`), the two-sided
  bounds and the values of ``A = [I; G]`` in OSQP's CSC order; the level's solve and
  refinement are :meth:`baselines.qp_constrained.ConstrainedQP.solve_rows`;
- :func:`ahead_rows`: the exact step's check from the inequalities evaluated at the predicted
  ``(q + dt q̇, t + dt)`` and its re-linearised rows;
- :func:`finish`: e_p, e_o and the diagnostics of ``control_output`` (V_p, V_o, α = 0, h, the
  manipulability of J_x, σ_min, the condition and dof − rank of the independent rows).

:class:`LevelBuffers` holds the arrays these calls share with whoever evaluates the tasks.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.qp_common import SOLVER_INFINITY
from cgactl.baselines.qp_solver import box_into
from cgactl.chain.kernels import first_non_finite
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled import task_layout as tl
from cgactl.control.compiled.linalg import manipulability, sigma_range, singular_values
from cgactl.control.compiled.stack_solve import level_rows
from cgactl.control.controller import RANK_RTOL

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
#: return codes beyond layout's: a level's J, v or G has NaN/inf; a lower bound above its upper
FAIL_DATA, FAIL_BOUNDS = 17, 18
#: :func:`predict`: the discrete damper does not hold yet (re-linearised rows written)
AGAIN = -1
#: [length] margin the exact step aims above the discrete damper bound (it accepts c ≥ 0).
EXACT_TOLERANCE = 1e-13
#: Singular values of the held rows below this share of the largest count as zero.
HELD_RTOL = 1e-10
#: Newton corrections of the exact step before it gives up (QPSolveError).
MAX_CORRECTIONS = 8
#: ``qp_solver.velocity_bounds``' default tolerance [rad or m], the one the controller uses
LIMIT_TOLERANCE = 1e-9


class LevelBuffers:
    """The arrays of one task QP's step for ``n`` joints and the inequality tasks ``ineq``
    (indices into the stack's tasks) with damper rates ``rates`` [1/s]: the packed box
    ``[lower, upper, velocity_limit, dt, tolerance]``, the velocity box ``lb``, ``ub``, the
    inequality rows ``Gi``, ``gi``, the exact step's ``floor`` and check ``c``, the answer
    ``qdot`` and the reference sample ``ref`` (layout R_*)."""

    def __init__(
        self, ineq: IntArray, rates: FloatArray,
        limits: tuple[FloatArray, FloatArray, FloatArray, float],
    ) -> None:  # fmt: skip
        lower, upper, velocity_limit, dt = limits
        n, ni = lower.shape[0], ineq.shape[0]
        self.ineq, self.rates = ineq, rates
        self.box = np.concatenate([lower, upper, velocity_limit, [dt, LIMIT_TOLERANCE]])
        self.lb, self.ub, self.qdot = np.zeros(n), np.zeros(n), np.zeros(n)
        self.Gi, self.gi = np.zeros((ni, n)), np.zeros(ni)
        self.floor, self.c = np.zeros(ni), np.zeros(ni)
        self.ref = np.zeros(lay.REF_SIZE)
        self.levels(np.zeros(1, dtype=np.int64), 0.0)

    def levels(self, sizes: IntArray, eps: float) -> None:
        """The level QPs' arrays for levels of ``sizes`` solve rows and the Tikhonov weight
        ``eps``: ``lev`` (the levels' first rows, then the total), ``held`` (each level's rows
        of the higher levels' basis), P, p, Px, lo, hi, Ax and Gk (:func:`assemble`)."""
        n = self.lb.shape[0]
        self.eps = float(eps)  # a float whatever the study file wrote: one compiled signature
        self.lev = np.cumsum(np.concatenate([[0], sizes])).astype(np.int64)
        self.held = np.minimum(self.lev[:-1], n).astype(np.int64)
        m = self.Gi.shape[0] + int(self.held.max())
        self.lo, self.hi = np.zeros(n + m), np.zeros(n + m)
        self.Ax, self.Gk = np.zeros((m + 1) * n), np.zeros((max(m, 1), n))
        self.P, self.p, self.Px = np.zeros((n, n)), np.zeros(n), np.zeros(n * (n + 1) // 2)


#: return code: q is outside the joint limits by more than the tolerance (JointLimitError)
FAIL_LIMIT = 16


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


@njit(cache=True)
def kinematics_ok(
    mats: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...]
) -> bool:  # pragma: no cover - compiled
    """Whether the evaluated kinematics (point and line, [J_x; J_w], J_L) are finite."""
    return (
        first_non_finite(vecs[tl.V_PL][:9]) < 0
        and first_non_finite(mats[tl.M_JXW]) < 0
        and first_non_finite(mats[tl.M_JL]) < 0
    )


@njit(cache=True)
def evaluated_rows(
    rows: FloatArray, order: IntArray, ineq: IntArray, rates: FloatArray, box: FloatArray,
    q: FloatArray, mats: tuple[FloatArray, ...], cubes: tuple[FloatArray, ...],
    vecs: tuple[FloatArray, ...], lb: FloatArray, ub: FloatArray, Gi: FloatArray,
    gi: FloatArray, floor: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """From the tasks evaluated at q into the work arrays (whoever evaluated them): the levels'
    rows (tasks in ``order``) into ``mats[M_JA]``, ``vecs[V_VA]``; the box into lb, ub; the
    inequality rows (tasks
    ``ineq``) into Gi, gi and the exact step's floor ``(1 − γ dt) h``. ``box`` = ``[lower, upper,
    velocity_limit, dt, tolerance]``. Returns OK, FAIL_Q or
    FAIL_KIN (q or the kinematics not finite) or FAIL_LIMIT."""
    n = q.shape[0]
    for j in range(n):
        if not math.isfinite(q[j]):
            return lay.FAIL_Q
    if not kinematics_ok(mats, vecs):
        return lay.FAIL_KIN
    RES, FF, JAC, IND, BAS = (mats[tl.M_RES], mats[tl.M_FF], cubes[tl.C_JAC], cubes[tl.C_IND],
                              cubes[tl.C_BAS])  # fmt: skip
    JA, VA, tmp = mats[tl.M_JA], vecs[tl.V_VA], vecs[tl.V_TMP]
    level_rows(rows, order, RES, FF, JAC, IND, BAS, tmp, VA, JA, n)
    dt, tol = box[3 * n], box[3 * n + 1]
    if box_into(q, box[:n], box[n : 2 * n], box[2 * n : 3 * n], dt, tol, lb, ub) >= 0:
        return FAIL_LIMIT
    for a in range(ineq.shape[0]):
        i = ineq[a]
        h = RES[i, 0]
        gi[a] = FF[i, 0] - rates[a] * h
        floor[a] = (1.0 - rates[a] * dt) * h
        for j in range(n):
            Gi[a, j] = JAC[i, 0, j]
    return lay.OK


@njit(cache=True)
def assemble(
    k: int, lev: IntArray, held: IntArray, JA: FloatArray, VA: FloatArray, Gi: FloatArray,
    gi: FloatArray, lb: FloatArray, ub: FloatArray, qdot: FloatArray, eps: float, P: FloatArray,
    p: FloatArray, Px: FloatArray, lo: FloatArray, hi: FloatArray, Ax: FloatArray,
    Gk: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """Level k's QP (rows ``lev[k]:lev[k+1]`` of JA, VA checked finite; ``held[k]`` rows of the
    higher levels' basis; qdot the previous level's answer) into P, p, Px
    (:func:`least_squares`), lo, hi, Ax and Gk (the rows of G). Returns OK,
    FAIL_DATA or FAIL_BOUNDS."""
    n = qdot.shape[0]
    a, b = lev[k], lev[k + 1]
    ni, mh = Gi.shape[0], held[k]
    m = ni + mh
    for r in range(a, b):
        if not math.isfinite(VA[r]):
            return FAIL_DATA
        for j in range(n):
            if not math.isfinite(JA[r, j]):
                return FAIL_DATA
    for r in range(ni):
        for j in range(n):
            Gk[r, j] = Gi[r, j]
    for r in range(mh):
        for j in range(n):
            Gk[ni + r, j] = 0.0
    if a > 0:  # an orthonormal basis of the higher levels' rows (qp_tasks._cascade)
        _, s, Vt = np.linalg.svd(np.ascontiguousarray(JA[:a, :n]), full_matrices=False)
        rank = 0
        for i in range(s.shape[0]):
            if s[i] > HELD_RTOL * s[0]:
                rank += 1
        for r in range(rank):
            for j in range(n):
                Gk[ni + r, j] = Vt[r, j]
    for r in range(m):
        for j in range(n):
            if not math.isfinite(Gk[r, j]):
                return FAIL_DATA
    least_squares(JA, VA, a, b, eps, P, p, Px)
    for i in range(n):
        lo[i] = max(lb[i], -SOLVER_INFINITY)
        hi[i] = min(ub[i], SOLVER_INFINITY)
    for r in range(ni):
        lo[n + r] = max(gi[r], -SOLVER_INFINITY)
        hi[n + r] = SOLVER_INFINITY
    for r in range(mh):
        acc = 0.0
        for j in range(n):
            acc += Gk[ni + r, j] * qdot[j]
        lo[n + ni + r] = max(acc, -SOLVER_INFINITY)
        hi[n + ni + r] = min(acc, SOLVER_INFINITY)
    for i in range(n + m):
        if lo[i] > hi[i]:
            return FAIL_BOUNDS
    for j in range(n):  # CSC values of A = [I; G]: column j holds 1 then G[:, j]
        Ax[j * (m + 1)] = 1.0
        for r in range(m):
            Ax[j * (m + 1) + 1 + r] = Gk[r, j]
    return lay.OK


@njit(cache=True)
def ahead_rows(
    ineq: IntArray, qdot: FloatArray, dt: float, floor: FloatArray,
    mats: tuple[FloatArray, ...], cubes: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...],
    Gi: FloatArray, gi: FloatArray, c: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The exact step's check from the inequalities (tasks ``ineq``) evaluated at the predicted
    ``q + dt q̇`` into the work arrays: c = h − floor; OK when every c ≥ 0, else AGAIN with the
    re-linearised rows in Gi, gi (``G q̇ − (c − tolerance)/dt``), or FAIL_KIN."""
    if not kinematics_ok(mats, vecs):
        return lay.FAIL_KIN
    n = qdot.shape[0]
    RES, JAC = mats[tl.M_RES], cubes[tl.C_JAC]
    holds = True
    for a in range(ineq.shape[0]):
        c[a] = RES[ineq[a], 0] - floor[a]
        if not c[a] >= 0.0:
            holds = False
    if holds:
        return lay.OK
    for a in range(ineq.shape[0]):
        acc = 0.0
        for j in range(n):
            Gi[a, j] = JAC[ineq[a], 0, j]
            acc += Gi[a, j] * qdot[j]
        gi[a] = acc - (c[a] - EXACT_TOLERANCE) / dt
    return AGAIN


@njit(cache=True)
def finish(
    stack: FloatArray, rows: FloatArray, measured: IntArray, ref: FloatArray,
    mats: tuple[FloatArray, ...], cubes: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...],
    dof: int, diag: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """e_p, e_o into ``vecs[V_E]``, the measured independent rows into ``mats[M_JI]`` and the
    diagnostics (task_layout D_*) into ``diag``; returns their row count (or -1: the SVD
    failed)."""
    RES, IND, JI, Jxw = mats[tl.M_RES], cubes[tl.C_IND], mats[tl.M_JI], mats[tl.M_JXW]
    pl, E = vecs[tl.V_PL], vecs[tl.V_E]
    ip, io = int(stack[tl.S_EP]), int(stack[tl.S_EO])
    for k in range(3):
        E[k] = RES[ip, k] if ip >= 0 else pl[k] - ref[lay.R_POS + k]
        E[3 + k] = RES[io, k] if io >= 0 else pl[3 + k] - ref[lay.R_DIR + k]
    zero = dof - dof  # plain ints, not literals: one compilation of each callee (stack_solve)
    ni = zero
    for i in measured:
        for a in range(int(rows[i, tl.T_NIND])):
            for j in range(dof):
                JI[ni, j] = IND[i, a, j]
            ni += 1
    G, W, V, sig = mats[tl.M_G], mats[tl.M_W], mats[tl.M_V], vecs[tl.V_SIG]
    manip = manipulability(Jxw, zero + 3, dof, G)
    h = manip if stack[tl.S_HMEAS] == 0.0 else manipulability(JI, ni, dof, G)
    r = singular_values(JI, ni, dof, W, V, sig) if ni > 0 else zero
    if r < 0:
        return -1
    diag[lay.D_VP] = 0.5 * (E[0] * E[0] + E[1] * E[1] + E[2] * E[2])
    diag[lay.D_VO] = 0.5 * (E[3] * E[3] + E[4] * E[4] + E[5] * E[5])
    diag[lay.D_ALPHA] = 0.0
    diag[lay.D_H] = h
    diag[lay.D_MANIP] = manip
    diag[lay.D_SMIN], diag[lay.D_COND], rank = sigma_range(sig, r, RANK_RTOL)
    diag[tl.D_NULL] = float(dof - rank)
    return ni


@njit(cache=True)
def rows_and_diagnostics(
    rows: FloatArray, order: IntArray, ineq: IntArray, rates: FloatArray, box: FloatArray,
    q: FloatArray, mats: tuple[FloatArray, ...], cubes: tuple[FloatArray, ...],
    vecs: tuple[FloatArray, ...], lb: FloatArray, ub: FloatArray, Gi: FloatArray,
    gi: FloatArray, floor: FloatArray, stack: FloatArray, measured: IntArray, ref: FloatArray,
    diag: FloatArray, lev: IntArray, held: IntArray, eps: float, qdot: FloatArray,
    P: FloatArray, p: FloatArray, Px: FloatArray, lo: FloatArray, hi: FloatArray,
    Ax: FloatArray, Gk: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """:func:`evaluated_rows`, the step's diagnostics (:func:`finish`: they depend on the tasks
    at q only, not on the answer) and the first level's QP (:func:`assemble`). Returns OK or
    a FAIL_* code (FAIL_LINALG: the SVD)."""
    code = evaluated_rows(rows, order, ineq, rates, box, q, mats, cubes, vecs, lb, ub, Gi, gi,
                          floor)  # fmt: skip
    if code != lay.OK:
        return code
    if finish(stack, rows, measured, ref, mats, cubes, vecs, q.shape[0], diag) < 0:
        return lay.FAIL_LINALG
    return assemble(0, lev, held, mats[tl.M_JA], vecs[tl.V_VA], Gi, gi, lb, ub, qdot, eps, P,
                    p, Px, lo, hi, Ax, Gk)  # fmt: skip
