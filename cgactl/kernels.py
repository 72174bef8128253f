"""Compiled product kernels on 32-coefficient arrays (numba), and their symbolic twin.

Each bilinear product of G(4,1) is stored as a sparse table in CSR form: for blade i of the
left factor, the entries ``ptr[i]:ptr[i+1]`` list the right blade j, the result blade k and the
sign s, so that ``out[k] += s * a[i] * b[j]``. The numeric kernel skips zero coefficients, which
makes products of sparse values (motors, points, lines) cheap. The symbolic path runs the same
table in plain Python on object arrays (casadi SX/MX coefficients).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.basis import N_BLADES, TABLES

FloatArray = NDArray[np.float64]


class SparseTable:
    """CSR form of one product table."""

    __slots__ = ("cols", "ptr", "result", "sign")

    def __init__(self, index: NDArray[np.int64], sign: FloatArray) -> None:
        ptr = [0]
        cols: list[int] = []
        result: list[int] = []
        signs: list[float] = []
        for i in range(N_BLADES):
            for j in range(N_BLADES):
                if sign[i, j] != 0.0:
                    cols.append(j)
                    result.append(int(index[i, j]))
                    signs.append(float(sign[i, j]))
            ptr.append(len(cols))
        self.ptr = np.array(ptr, dtype=np.int64)
        self.cols = np.array(cols, dtype=np.int64)
        self.result = np.array(result, dtype=np.int64)
        self.sign = np.array(signs, dtype=np.float64)


SPARSE: dict[str, SparseTable] = {name: SparseTable(*tab) for name, tab in TABLES.items()}


@njit(cache=True, nogil=True)
def _product_kernel(
    a: FloatArray,
    b: FloatArray,
    ptr: NDArray[np.int64],
    cols: NDArray[np.int64],
    result: NDArray[np.int64],
    sign: FloatArray,
) -> FloatArray:  # pragma: no cover - compiled
    out = np.zeros(32)
    for i in range(32):
        ai = a[i]
        if ai == 0.0:
            continue
        for p in range(ptr[i], ptr[i + 1]):
            bj = b[cols[p]]
            if bj != 0.0:
                out[result[p]] += sign[p] * ai * bj
    return out


_GP = SPARSE["gp"]
_GP_PTR, _GP_COLS, _GP_RES, _GP_SIGN = _GP.ptr, _GP.cols, _GP.result, _GP.sign
_OP = SPARSE["outer"]
_OP_PTR, _OP_COLS, _OP_RES, _OP_SIGN = _OP.ptr, _OP.cols, _OP.result, _OP.sign
_IP = SPARSE["inner"]
_IP_PTR, _IP_COLS, _IP_RES, _IP_SIGN = _IP.ptr, _IP.cols, _IP.result, _IP.sign
_LC = SPARSE["left"]
_LC_PTR, _LC_COLS, _LC_RES, _LC_SIGN = _LC.ptr, _LC.cols, _LC.result, _LC.sign
_RC = SPARSE["right"]
_RC_PTR, _RC_COLS, _RC_RES, _RC_SIGN = _RC.ptr, _RC.cols, _RC.result, _RC.sign
_SP = SPARSE["scalar"]
_SP_PTR, _SP_COLS, _SP_RES, _SP_SIGN = _SP.ptr, _SP.cols, _SP.result, _SP.sign


# The tables are module globals so numba freezes them into the compiled code as constants:
# that halves the call overhead compared with passing them as arguments.
@njit(cache=True, nogil=True)
def gp(a: FloatArray, b: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """Geometric product of two float64 coefficient arrays."""
    return _product_kernel(a, b, _GP_PTR, _GP_COLS, _GP_RES, _GP_SIGN)


@njit(cache=True, nogil=True)
def outer(a: FloatArray, b: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """Outer product."""
    return _product_kernel(a, b, _OP_PTR, _OP_COLS, _OP_RES, _OP_SIGN)


@njit(cache=True, nogil=True)
def inner(a: FloatArray, b: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """Hestenes inner product."""
    return _product_kernel(a, b, _IP_PTR, _IP_COLS, _IP_RES, _IP_SIGN)


@njit(cache=True, nogil=True)
def left(a: FloatArray, b: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """Left contraction a ⌋ b."""
    return _product_kernel(a, b, _LC_PTR, _LC_COLS, _LC_RES, _LC_SIGN)


@njit(cache=True, nogil=True)
def right(a: FloatArray, b: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """Right contraction a ⌊ b."""
    return _product_kernel(a, b, _RC_PTR, _RC_COLS, _RC_RES, _RC_SIGN)


@njit(cache=True, nogil=True)
def scalar(a: FloatArray, b: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """Scalar product <a b>_0 (as a 32-array)."""
    return _product_kernel(a, b, _SP_PTR, _SP_COLS, _SP_RES, _SP_SIGN)


@njit(cache=True, nogil=True)
def sandwich(m: FloatArray, x: FloatArray, m_rev: FloatArray) -> FloatArray:  # pragma: no cover
    """``m x m_rev`` in one compiled call."""
    t = _product_kernel(m, x, _GP_PTR, _GP_COLS, _GP_RES, _GP_SIGN)
    return _product_kernel(t, m_rev, _GP_PTR, _GP_COLS, _GP_RES, _GP_SIGN)


NUMERIC = {"gp": gp, "outer": outer, "inner": inner, "left": left, "right": right, "scalar": scalar}


def product(kind: str, a: Any, b: Any) -> Any:
    """Bilinear product ``kind`` ('gp', 'outer', 'inner', 'left', 'right', 'scalar') of two
    coefficient arrays. Float64 arrays use the compiled kernel; object arrays (symbols) the
    Python loop over the same table."""
    if a.dtype == np.float64 and b.dtype == np.float64:
        return NUMERIC[kind](a, b)
    return symbolic_product(SPARSE[kind], a, b)


def is_zero(value: Any) -> bool:
    if isinstance(value, (int, float)):
        return value == 0
    is_zero = getattr(value, "is_zero", None)
    if callable(is_zero):
        try:
            return bool(is_zero())
        except Exception:  # casadi MX raises for non-constant expressions
            return False
    return False


def symbolic_product(tab: SparseTable, a: Any, b: Any) -> Any:
    """The product table run in Python on object arrays; exact zeros are skipped."""
    out: list[Any] = [0.0] * N_BLADES
    nz_b = [not is_zero(v) for v in b]
    for i in range(N_BLADES):
        ai = a[i]
        if is_zero(ai):
            continue
        for p in range(int(tab.ptr[i]), int(tab.ptr[i + 1])):
            j = int(tab.cols[p])
            if nz_b[j]:
                k = int(tab.result[p])
                out[k] = out[k] + tab.sign[p] * ai * b[j]
    arr = np.empty(N_BLADES, dtype=object)
    arr[:] = out
    return arr
