"""Small dense linear algebra for the compiled control step (numba, no allocation).

The step needs the singular values of task matrices of at most 9 rows and a few tens of
columns, pseudo-inverses ``V diag(σ/(σ²+α)) Uᵀ`` from them (eq. 43 and Moore–Penrose, as in
:func:`cgactl.control.dls.svd_pinv`) and ``det(M Mᵀ)`` for the manipulability. One-sided
(Hestenes) Jacobi orthogonalises the columns of the narrower orientation of the matrix; it is
accurate to a few units of rounding relative to σ_max, so the results agree with LAPACK's to
~1e-15 (tests). Every routine writes into caller-owned arrays.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
#: Columns count as orthogonal when |a·b| <= JACOBI_TOL·|a||b|.
JACOBI_TOL = 1e-15
#: A sweep whose largest |cos| between two columns (before rotating them) is below this leaves
#: them orthogonal to ~its square (quadratic convergence): no confirming sweep is needed.
QUADRATIC = 1e-8
#: A column whose squared norm is below this share of ‖W‖²_F is rounding noise (a dependent
#: row): it is left alone, since no rotation can make noise orthogonal to the rest.
NOISE = 1e-30
MAX_SWEEPS = 60


@njit(cache=True)
def jacobi(
    W: FloatArray, p: int, r: int, V: FloatArray, want_v: bool, d: FloatArray
) -> int:  # pragma: no cover - compiled
    """Rotate the columns of ``W[:p, :r]`` until they are orthogonal, applying the same
    rotations to the columns of ``V[:r, :r]`` when ``want_v``; ``d`` (≥ r) is scratch for the
    squared column norms (refreshed every sweep, updated by each rotation). Returns the sweeps
    used, or -1 if MAX_SWEEPS did not suffice (or W holds NaN/inf)."""
    for sweep in range(MAX_SWEEPS):
        total = 0.0
        for i in range(r):
            acc = 0.0
            for k in range(p):
                acc += W[k, i] * W[k, i]
            d[i] = acc
            total += acc
        if not math.isfinite(total):
            return -1
        floor = NOISE * total
        rotated = False
        worst = 0.0
        for i in range(r - 1):
            for j in range(i + 1, r):
                a = d[i]
                b = d[j]
                if min(a, b) <= floor:
                    continue
                g = 0.0
                for k in range(p):
                    g += W[k, i] * W[k, j]
                cosine = abs(g) / math.sqrt(a * b)
                if not (cosine > JACOBI_TOL):
                    continue
                rotated = True
                worst = max(worst, cosine)
                zeta = (b - a) / (2.0 * g)
                t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                d[i] = a - t * g
                d[j] = b + t * g
                for k in range(p):
                    wi = W[k, i]
                    wj = W[k, j]
                    W[k, i] = c * wi - s * wj
                    W[k, j] = s * wi + c * wj
                if want_v:
                    for k in range(r):
                        vi = V[k, i]
                        vj = V[k, j]
                        V[k, i] = c * vi - s * vj
                        V[k, j] = s * vi + c * vj
        if not rotated or worst < QUADRATIC:
            return sweep + 1
    return -1


@njit(cache=True)
def _load(M: FloatArray, m: int, n: int, W: FloatArray) -> tuple[int, int]:  # pragma: no cover
    """Copy ``M[:m, :n]`` (m > n) or its transpose into W so that W has the fewer columns;
    returns (rows, columns) of W."""
    if m <= n:
        for i in range(m):
            for j in range(n):
                W[j, i] = M[i, j]
        return n, m
    for i in range(m):
        for j in range(n):
            W[i, j] = M[i, j]
    return m, n


@njit(cache=True)
def _norms(W: FloatArray, p: int, r: int, s: FloatArray) -> None:  # pragma: no cover
    for i in range(r):
        acc = 0.0
        for k in range(p):
            acc += W[k, i] * W[k, i]
        s[i] = math.sqrt(acc)


@njit(cache=True)
def singular_values(
    M: FloatArray, m: int, n: int, W: FloatArray, V: FloatArray, s: FloatArray
) -> int:  # pragma: no cover
    """The min(m, n) singular values of ``M[:m, :n]`` into ``s`` (unsorted); returns their
    count, or -1 if Jacobi failed."""
    p, r = _load(M, m, n, W)
    if jacobi(W, p, r, V, False, s) < 0:
        return -1
    _norms(W, p, r, s)
    return r


@njit(cache=True)
def _inverse(
    W: FloatArray, V: FloatArray, p: int, r: int, m: int, n: int, alpha: float, rtol: float,
    P: FloatArray, s: FloatArray, sigma: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover
    """From orthogonal columns W (= Mᵀ V or M V) and the rotations V: σ into ``sigma`` and
    ``P[:n, :m] = V diag(σ/(σ²+α)) Uᵀ``."""
    _norms(W, p, r, sigma)
    top = 0.0
    for i in range(r):
        top = max(top, sigma[i])
    for i in range(r):  # σ/(σ²+α) = σ_i · c_i, the σ_i carried by W's column
        if alpha > 0.0:
            s[i] = 1.0 / (sigma[i] * sigma[i] + alpha)
        elif sigma[i] > rtol * top:
            s[i] = 1.0 / (sigma[i] * sigma[i])
        else:
            s[i] = 0.0
    if m <= n:  # W = Mᵀ V: M⁺ = W diag(c) Vᵀ
        for a in range(n):
            for b in range(m):
                acc = 0.0
                for i in range(r):
                    acc += W[a, i] * s[i] * V[b, i]
                P[a, b] = acc
    else:  # W = M V: M⁺ = V diag(c) Wᵀ
        for a in range(n):
            for b in range(m):
                acc = 0.0
                for i in range(r):
                    acc += V[a, i] * s[i] * W[b, i]
                P[a, b] = acc


@njit(cache=True)
def pinv(
    M: FloatArray, m: int, n: int, alpha: float, rtol: float, P: FloatArray, W: FloatArray,
    V: FloatArray, s: FloatArray, sigma: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover
    """``P[:n, :m] = V diag(σ/(σ²+α)) Uᵀ`` of ``M[:m, :n]``: eq. 43 for α > 0, Moore–Penrose
    (σ <= rtol·σ_max dropped) for α = 0. The min(m, n) singular values go to ``sigma``
    (unsorted), ``s`` is scratch. Returns their count, or -1 if Jacobi failed."""
    p, r = _load(M, m, n, W)
    for i in range(r):
        for j in range(r):
            V[i, j] = 1.0 if i == j else 0.0
    if jacobi(W, p, r, V, True, s) < 0:
        return -1
    _inverse(W, V, p, r, m, n, alpha, rtol, P, s, sigma)
    return r


@njit(cache=True)
def _orthonormalise(Q: FloatArray, r: int) -> None:  # pragma: no cover
    """Modified Gram–Schmidt on the columns of ``Q[:r, :r]`` (back to I if they collapse)."""
    for i in range(r):
        for j in range(i):
            dot = 0.0
            for k in range(r):
                dot += Q[k, j] * Q[k, i]
            for k in range(r):
                Q[k, i] -= dot * Q[k, j]
        norm = 0.0
        for k in range(r):
            norm += Q[k, i] * Q[k, i]
        if not norm > 0.25:
            for a in range(r):
                for b in range(r):
                    Q[a, b] = 1.0 if a == b else 0.0
            return
        norm = math.sqrt(norm)
        for k in range(r):
            Q[k, i] /= norm


@njit(cache=True)
def pinv_warm(
    M: FloatArray, m: int, n: int, alpha: float, rtol: float, P: FloatArray, W: FloatArray,
    V: FloatArray, s: FloatArray, sigma: FloatArray, start: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover
    """:func:`pinv` started from the rotations ``start[:r, :r]`` of the previous call (I at
    first) and leaving this call's there: in a closed loop the singular vectors move little
    between steps, so Jacobi converges in fewer sweeps. The result is the same inverse."""
    r = min(m, n)
    _orthonormalise(start, r)
    for i in range(r):
        for j in range(r):
            V[i, j] = start[i, j]
    if m <= n:  # W = Mᵀ V
        p = n
        for a in range(n):
            for i in range(r):
                acc = 0.0
                for b in range(m):
                    acc += M[b, a] * V[b, i]
                W[a, i] = acc
    else:  # W = M V
        p = m
        for a in range(m):
            for i in range(r):
                acc = 0.0
                for b in range(n):
                    acc += M[a, b] * V[b, i]
                W[a, i] = acc
    if jacobi(W, p, r, V, True, s) < 0:
        for i in range(r):
            for j in range(r):
                start[i, j] = 1.0 if i == j else 0.0
        return -1
    _inverse(W, V, p, r, m, n, alpha, rtol, P, s, sigma)
    for i in range(r):
        for j in range(r):
            start[i, j] = V[i, j]
    return r


@njit(cache=True)
def manipulability(M: FloatArray, m: int, n: int, G: FloatArray) -> float:  # pragma: no cover
    """``sqrt(det(M Mᵀ))`` of ``M[:m, :n]`` (0 when the determinant is not positive), the
    determinant by LU with partial pivoting like LAPACK's; G is (≥m, ≥m) scratch."""
    for i in range(m):
        for j in range(m):
            acc = 0.0
            for k in range(n):
                acc += M[i, k] * M[j, k]
            G[i, j] = acc
    det = 1.0
    for c in range(m):
        piv = c
        for i in range(c + 1, m):
            if abs(G[i, c]) > abs(G[piv, c]):
                piv = i
        if piv != c:
            det = -det
            for j in range(m):
                tmp = G[c, j]
                G[c, j] = G[piv, j]
                G[piv, j] = tmp
        d = G[c, c]
        det *= d
        if d == 0.0:
            return 0.0
        for i in range(c + 1, m):
            f = G[i, c] / d
            for j in range(c + 1, m):
                G[i, j] -= f * G[c, j]
    return math.sqrt(det) if det > 0.0 else 0.0


@njit(cache=True)
def sigma_range(
    sig: FloatArray, r: int, rtol: float
) -> tuple[float, float, int]:  # pragma: no cover - compiled
    """``(σ_min, condition σ_max/σ_min, rank)`` of the r singular values in ``sig`` (unsorted):
    σ_min is 0 for r = 0, the condition inf when σ_min = 0, the rank counts σ > rtol·σ_max."""
    lo, hi = math.inf, 0.0
    for i in range(r):
        lo = min(lo, sig[i])
        hi = max(hi, sig[i])
    lo = lo if r > 0 else 0.0
    rank = 0
    for i in range(r):
        if sig[i] > rtol * hi:
            rank += 1
    return lo, (hi / lo if lo > 0.0 else math.inf), rank


@njit(cache=True)
def tangent_rows(n1: float, n2: float, n3: float, B: FloatArray) -> None:  # pragma: no cover
    """``B[:3]``, ``B[3:]``: the orthonormal basis b1, b2 of the plane ⟂ the unit vector n
    (``law.tangent_basis``)."""
    a1, a2, a3 = (1.0, 0.0, 0.0) if abs(n1) < 0.9 else (0.0, 1.0, 0.0)
    d = a1 * n1 + a2 * n2 + a3 * n3
    b1, b2, b3 = a1 - d * n1, a2 - d * n2, a3 - d * n3
    norm = math.sqrt(b1 * b1 + b2 * b2 + b3 * b3)
    b1, b2, b3 = b1 / norm, b2 / norm, b3 / norm
    B[0], B[1], B[2] = b1, b2, b3
    B[3], B[4], B[5] = n2 * b3 - n3 * b2, n3 * b1 - n1 * b3, n1 * b2 - n2 * b1


@njit(cache=True)
def finite_rows(A: FloatArray, rows: int) -> bool:  # pragma: no cover - compiled
    """Whether the first ``rows`` rows of A are finite."""
    for i in range(rows):
        for j in range(A.shape[1]):
            if not math.isfinite(A[i, j]):
                return False
    return True
