"""The exact re-solve on OSQP's active set, written once for every QP of the baselines.

After OSQP converges on ``min ½ xᵀPx + pᵀx  s.t.  lo ≤ [I; G] x ≤ hi``, :func:`refine` guesses
the active set from its primal/dual pair ``(x, y)`` with OSQP's own polishing rule (row i active
at its lower bound when ``A_i x − lo_i < −y_i``, at its upper bound when ``hi_i − A_i x < y_i``;
two-sided rows with ``lo = hi`` always; all-zero rows of G never), solves the
equality-constrained QP on it exactly and keeps the candidate only when it is a KKT point
(feasible to 1e-12 relative, multipliers of the right sign to 1e-9 relative). This is OSQP's
"polish" without its δ-regularisation and without the line it prints on every call.

The linear system is the KKT system ``[P Aᵀ; A 0] [x; λ] = [−p; b]`` on the active rows (the
box-only QP of :class:`baselines.qp_solver.QPDifferentialIK` and the task QP's levels,
:class:`baselines.qp_constrained.ConstrainedQP`, alike), with the least-squares KKT point when
the active rows depend on each other. It goes through LAPACK's ``gesv``
(``numpy.linalg.solve``), so the Python and the compiled paths that call this function get the
same bits.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
#: machine epsilon of float64 (numpy.linalg.lstsq's default cut is EPS × the larger size)
EPS = float(np.finfo(np.float64).eps)
#: relative feasibility of a kept candidate, and relative multiplier sign tolerance
FEASIBILITY_RTOL, SIGN_RTOL = 1e-12, 1e-9


@njit(cache=True)
def _row(G: FloatArray, n: int, i: int, x: FloatArray) -> float:  # pragma: no cover - compiled
    """Row i of ``A = [I; G]`` times x."""
    if i < n:
        return float(x[i])
    acc = 0.0
    for j in range(n):
        acc += G[i - n, j] * x[j]
    return acc


@njit(cache=True)
def refine(
    P: FloatArray, p: FloatArray, G: FloatArray, lo: FloatArray, hi: FloatArray,
    x: FloatArray, y: FloatArray, out: FloatArray,
) -> bool:  # fmt: skip  # pragma: no cover - compiled
    """The exact minimiser on the active set guessed from OSQP's ``(x, y)`` (module docstring)
    into ``out`` (n,); False (out unspecified) when it is not a KKT point. ``G`` (m, n) holds
    the general rows, ``lo``/``hi`` (n + m,) the bounds of ``[I; G]`` within ±1e30."""
    n, m = x.shape[0], G.shape[0]
    rows = n + m
    zero = np.zeros(rows, dtype=np.bool_)
    for i in range(n, rows):  # padding rows (0 ≤ 0·x ≤ 0) constrain nothing
        zero[i] = True
        for j in range(n):
            if G[i - n, j] != 0.0:
                zero[i] = False
                break
    low = np.zeros(rows, dtype=np.bool_)
    up = np.zeros(rows, dtype=np.bool_)
    equal = np.zeros(rows, dtype=np.bool_)
    count = 0
    for i in range(rows):
        ax = _row(G, n, i, x)
        equal[i] = lo[i] == hi[i] and not zero[i]
        low[i] = ((ax - lo[i]) < -y[i] and not zero[i]) or equal[i]
        up[i] = (hi[i] - ax) < y[i] and not low[i] and not zero[i]
        count += low[i] or up[i]
    size = n + count
    K = np.zeros((size, size))
    rhs = np.zeros(size)
    for i in range(n):
        for j in range(n):
            K[i, j] = P[i, j]
        rhs[i] = -p[i]
    a = n
    for i in range(rows):
        if low[i] or up[i]:
            for j in range(n):
                value = (1.0 if i == j else 0.0) if i < n else G[i - n, j]
                K[a, j] = value
                K[j, a] = value
            rhs[a] = lo[i] if low[i] else hi[i]
            a += 1
    solution = np.zeros(size)
    solved = True
    try:
        solution = np.linalg.solve(K, rhs)
    except Exception:  # numba catches LinAlgError only as Exception
        solved = False
    if not solved:
        solution = np.linalg.lstsq(K, rhs, rcond=EPS * size)[0]  # dependent active rows
        worst, top = 0.0, 0.0
        for i in range(size):
            acc = 0.0
            for j in range(size):
                acc += K[i, j] * solution[j]
            worst = max(worst, abs(acc - rhs[i]))
            top = max(top, abs(rhs[i]))
        if worst > 1e-11 * (1.0 + top):
            return False
    scale = 0.0
    for i in range(size):
        if not math.isfinite(solution[i]):
            return False
    for i in range(n):
        out[i] = solution[i]
        scale = max(scale, abs(solution[i]))
    feasibility = FEASIBILITY_RTOL * (1.0 + scale)
    for i in range(rows):
        r = _row(G, n, i, out)
        if r < lo[i] - feasibility or r > hi[i] + feasibility:
            return False
    top = 0.0
    for i in range(n):
        top = max(top, abs(p[i]))
    sign_tol = SIGN_RTOL * (1.0 + top)
    a = n
    for i in range(rows):
        if not (low[i] or up[i]):
            continue
        mult = solution[a]  # the KKT multiplier of the row
        a += 1
        if (low[i] and not equal[i] and mult > sign_tol) or (up[i] and mult < -sign_tol):
            return False
    return True
