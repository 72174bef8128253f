"""Bilinear products of G(4,1) applied column by column (compiled): a task's residual and its
Jacobian in one call.

A task residual is a product ``f(X', T)`` of the carried tool entity X' (32 coefficients) with
the target entity T; since f is linear in X', its Jacobian column j is ``f(dX'/dq_j, T)``
with ``dX'/dq`` from :meth:`cgactl.SerialChain.entity_jacobian`. :func:`columns` evaluates
``f(A[:, k], b)`` (or ``f(b, A[:, k])``) for every column k of a ``(32, n)`` array — pass
``[X' | dX'/dq]`` to get the residual and the Jacobian together. The product tables are those of
:mod:`cgactl.kernels` (``gp``, ``outer``, ``inner`` = Hestenes).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.errors import UnknownNameError
from cgactl.kernels import SPARSE

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_KINDS = ("gp", "outer", "inner")
_PTR = tuple(SPARSE[k].ptr for k in _KINDS)
_COLS = tuple(SPARSE[k].cols for k in _KINDS)
_RES = tuple(SPARSE[k].result for k in _KINDS)
_SIGN = tuple(SPARSE[k].sign for k in _KINDS)


@njit(cache=True, nogil=True)
def product_columns(
    A: FloatArray, b: FloatArray, columns_left: bool, ptr: IntArray, cols: IntArray,
    res: IntArray, sign: FloatArray,
) -> FloatArray:  # fmt: skip  # pragma: no cover - compiled
    n = A.shape[1]
    out = np.zeros((32, n))
    if columns_left:  # f(A[:, k], b)
        for i in range(32):
            for k in range(n):
                a = A[i, k]
                if a == 0.0:
                    continue
                for p in range(ptr[i], ptr[i + 1]):
                    bj = b[cols[p]]
                    if bj != 0.0:
                        out[res[p], k] += sign[p] * a * bj
    else:  # f(b, A[:, k])
        for i in range(32):
            bi = b[i]
            if bi == 0.0:
                continue
            for p in range(ptr[i], ptr[i + 1]):
                s = sign[p] * bi
                j, r = cols[p], res[p]
                for k in range(n):
                    out[r, k] += s * A[j, k]
    return out


def columns(kind: str, A: FloatArray, b: FloatArray, *, tool_left: bool = True) -> FloatArray:
    """``(32, n)``: the product ``kind`` ('gp', 'outer', 'inner') of each column of ``A``
    ``(32, n)`` with ``b`` (32,): ``A[:, k] ∘ b`` when ``tool_left``, else ``b ∘ A[:, k]``."""
    if kind not in _KINDS:
        raise UnknownNameError("product", kind, list(_KINDS))
    i = _KINDS.index(kind)
    out: FloatArray = product_columns(A, b, tool_left, _PTR[i], _COLS[i], _RES[i], _SIGN[i])
    return out


def stacked(entity: FloatArray, jacobian: FloatArray) -> FloatArray:
    """``[X' | dX'/dq]`` as one C-contiguous ``(32, dof + 1)`` array (column 0 is X')."""
    out = np.empty((32, jacobian.shape[1] + 1))
    out[:, 0] = entity
    out[:, 1:] = jacobian
    return out
