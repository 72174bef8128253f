"""One flat float64 buffer for a compiled call's arrays, and their views made inside compiled
code.

A numba call costs about 0.1 µs plus ~0.2 µs per array argument it unboxes, which for the 21
work arrays of one step is more than a third of the step. So a step's arrays live in one
buffer ``work`` with a view table ``table`` ``(k, 3)`` of int64 rows ``(offset, rows, cols)``
(``cols`` 0 for a vector), and the kernel makes its views with :func:`matrix` and
:func:`vector`. :func:`pack` builds both from the arrays' initial values; the views NumPy
hands out from :func:`unpack` share the buffer, so Python reads the results without copies.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit
from numpy.lib.stride_tricks import as_strided
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def pack(arrays: Sequence[FloatArray]) -> tuple[FloatArray, IntArray]:
    """The buffer holding ``arrays`` (1-D or 2-D, float64) one after the other, and its view
    table: row i is ``(offset, rows, cols)`` of ``arrays[i]`` (``cols`` 0 for a vector)."""
    rows: list[tuple[int, int, int]] = []
    offset = 0
    for arr in arrays:
        if arr.ndim == 1:
            rows.append((offset, arr.shape[0], 0))
        else:
            rows.append((offset, arr.shape[0], arr.shape[1]))
        offset += arr.size
    work = np.zeros(offset)
    for (start, _, _), arr in zip(rows, arrays, strict=True):
        work[start : start + arr.size] = arr.ravel()
    return work, np.array(rows, dtype=np.int64).reshape(-1, 3)


def unpack(work: FloatArray, table: IntArray) -> list[FloatArray]:
    """Every row of ``table`` as a NumPy view of ``work`` (what :func:`matrix` and
    :func:`vector` make in compiled code)."""
    views: list[FloatArray] = []
    for start, rows, cols in table:
        if cols == 0:
            views.append(work[start : start + rows])
        else:
            views.append(work[start : start + rows * cols].reshape(rows, cols))
    return views


@njit(cache=True)
def matrix(work: FloatArray, table: IntArray, i: int) -> FloatArray:  # pragma: no cover
    """Row i of ``table`` as a ``(rows, cols)`` view of ``work`` (row-major: the memory of
    :func:`unpack`'s view). Made with ``as_strided``, a few ns, where numba's ``reshape``
    calls a C helper (~60 ns a view, ~1.3 µs of a step's 21)."""
    cols = table[i, 2]
    return as_strided(work[table[i, 0] :], shape=(table[i, 1], cols), strides=(cols * 8, 8))


@njit(cache=True)
def vector(work: FloatArray, table: IntArray, i: int) -> FloatArray:  # pragma: no cover
    """Row i of ``table`` as a ``(rows,)`` view of ``work``."""
    return work[table[i, 0] : table[i, 0] + table[i, 1]]


#: The first view-table row after the workspace's matrices and vectors (:func:`workspace`).
AFTER_WORKSPACE = len(lay.workspace(1)[0]) + len(lay.workspace(1)[1])


@njit(cache=True)
def workspace(
    work: FloatArray, table: IntArray
) -> tuple[tuple[FloatArray, ...], tuple[FloatArray, ...]]:  # pragma: no cover - compiled
    """The work arrays of :func:`.layout.workspace` as views of ``work``: table rows 0-12 are
    its 13 matrices (layout.M_*), rows 13-20 its 8 vectors (layout.V_*)."""
    t = work, table
    mats = (
        matrix(*t, 0), matrix(*t, 1), matrix(*t, 2), matrix(*t, 3), matrix(*t, 4),
        matrix(*t, 5), matrix(*t, 6), matrix(*t, 7), matrix(*t, 8), matrix(*t, 9),
        matrix(*t, 10), matrix(*t, 11), matrix(*t, 12),
    )  # fmt: skip
    vecs = (
        vector(*t, 13), vector(*t, 14), vector(*t, 15), vector(*t, 16), vector(*t, 17),
        vector(*t, 18), vector(*t, 19), vector(*t, 20),
    )  # fmt: skip
    return mats, vecs
