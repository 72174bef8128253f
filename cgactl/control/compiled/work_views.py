"""The work arrays of a compiled step as views of one flat buffer, rebuilt inside numba from a
table of (offset, d0, d1, d2) rows.

Passing the workspace's 38 arrays from Python costs numba one unboxing per array (about 3 µs
a call); a buffer and its table cost two (the kinematics-feed step, :mod:`.task_feed`).
:func:`view_table` lays arrays out in a buffer; :func:`workspace_views` gives back the
(matrices, cubes, vectors) tuples of :func:`.task_layout.workspace` from the first rows of a
table. The step of a SerialChain (:mod:`.stack_step`) takes the tuples: rebuilding the views
inside it made its cold compile 30 s longer for 2 µs a call.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.task_layout as tl

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def offset_in(work: FloatArray, view: FloatArray) -> int:
    """Where the view ``view`` of the buffer ``work`` starts in it [entries]."""
    return int((view.ctypes.data - work.ctypes.data) // work.itemsize)


def table_row(offset: int, array: FloatArray) -> tuple[int, int, int, int]:
    """(offset, d0, d1, d2) of ``array`` placed at ``offset`` (missing dimensions 1)."""
    d0, d1, d2 = (*array.shape, 1, 1, 1)[:3]
    return offset, d0, d1, d2


def view_table(arrays: Sequence[FloatArray]) -> tuple[FloatArray, IntArray, list[FloatArray]]:
    """One buffer holding ``arrays`` one after the other (their values copied in), its table,
    and each array's view of the buffer."""
    buffer = np.zeros(sum(a.size for a in arrays))
    table = np.zeros((len(arrays), 4), dtype=np.int64)
    views: list[FloatArray] = []
    at = 0
    for i, a in enumerate(arrays):
        table[i] = table_row(at, a)
        view = buffer[at : at + a.size].reshape(a.shape)
        view[...] = a
        views.append(view)
        at += a.size
    return buffer, table, views


class Workspace(NamedTuple):
    """The work arrays of :func:`.task_layout.workspace` as views of one buffer ``work``:
    ``extras`` the zeroed vectors asked for after them; ``kinematics`` (pose 16 | point and
    line 9 | [J_x; J_w] 6·dof | J_L 6·dof) and ``values`` ([residuals | feed-forwards |
    Jacobians | independent rows | bases]) the flat runs behind those arrays, the buffers a
    provider's ``task_feed`` hook writes (:mod:`.task_feed`); ``table`` the view table of the
    matrices, cubes and vectors (:func:`workspace_views`). One buffer lets a caller copy a
    whole step out with one ``take``, and a compiled call take the workspace as two arrays."""

    work: FloatArray
    mats: tuple[FloatArray, ...]
    cubes: tuple[FloatArray, ...]
    vecs: tuple[FloatArray, ...]
    extras: tuple[FloatArray, ...]
    kinematics: FloatArray
    values: FloatArray
    table: IntArray


#: (part, index) of the arrays laid out first, in this order: the kinematics, then the values
_FED_FIRST = (("m", tl.M_POSE), ("v", tl.V_PL), ("m", tl.M_JXW), ("m", tl.M_JL),
              ("m", tl.M_RES), ("m", tl.M_FF), ("c", tl.C_JAC), ("c", tl.C_IND),
              ("c", tl.C_BAS))  # fmt: skip


def buffer_workspace(
    dof: int, n_tasks: int, max_dim: int, rows: int, independent: int, extras: Sequence[int] = ()
) -> Workspace:
    """:func:`.task_layout.workspace` (same arguments) in one buffer, with ``extras`` zeroed
    vectors of those sizes after it (:class:`Workspace`)."""
    parts = dict(zip("mcv", tl.workspace(dof, n_tasks, max_dim, rows, independent), strict=True))
    keys = [*_FED_FIRST]
    keys += [(k, i) for k in "mcv" for i in range(len(parts[k])) if (k, i) not in _FED_FIRST]
    arrays = [parts[k][i] for k, i in keys] + [np.zeros(size) for size in extras]
    work, _, views = view_table(arrays)
    held = {key: view for key, view in zip(keys, views, strict=False)}
    mats, cubes, vecs = (tuple(held[k, i] for i in range(len(parts[k]))) for k in "mcv")
    n_kin = sum(a.size for a in arrays[:4])  # the first four keys: the kinematics
    n_values = sum(a.size for a in arrays[4 : len(_FED_FIRST)])
    table = np.array([table_row(offset_in(work, a), a) for a in (*mats, *cubes, *vecs)],
                     dtype=np.int64)  # fmt: skip
    return Workspace(work, mats, cubes, vecs, tuple(views[len(keys) :]), work[:n_kin],
                     work[n_kin : n_kin + n_values], table)  # fmt: skip


@njit(cache=True)
def matrix_view(work: FloatArray, t: IntArray, i: int) -> FloatArray:  # pragma: no cover
    """Row i of the table as a (d0, d1) view."""
    return work[t[i, 0] : t[i, 0] + t[i, 1] * t[i, 2]].reshape((t[i, 1], t[i, 2]))


@njit(cache=True)
def cube_view(work: FloatArray, t: IntArray, i: int) -> FloatArray:  # pragma: no cover
    """Row i of the table as a (d0, d1, d2) view."""
    size = t[i, 1] * t[i, 2] * t[i, 3]
    return work[t[i, 0] : t[i, 0] + size].reshape((t[i, 1], t[i, 2], t[i, 3]))


@njit(cache=True)
def vector_view(work: FloatArray, t: IntArray, i: int) -> FloatArray:  # pragma: no cover
    """Row i of the table as a (d0,) view."""
    return work[t[i, 0] : t[i, 0] + t[i, 1]]


@njit(cache=True)
def index_view(ints: IntArray, i: int) -> IntArray:  # pragma: no cover - compiled
    """Part i of an index array headed by (start, size) pairs."""
    return ints[ints[2 * i] : ints[2 * i] + ints[2 * i + 1]]


@njit(cache=True)
def workspace_views(w: FloatArray, t: IntArray) -> tuple[Any, Any, Any]:  # pragma: no cover
    """The workspace of :func:`.task_layout.workspace` (table rows 0–37) as views of ``w``."""
    z = t.shape[0] - t.shape[0]  # 0 as a plain int: numba compiles a callee once per literal
    mats = (
        matrix_view(w, t, z), matrix_view(w, t, z + 1), matrix_view(w, t, z + 2),
        matrix_view(w, t, z + 3), matrix_view(w, t, z + 4), matrix_view(w, t, z + 5),
        matrix_view(w, t, z + 6), matrix_view(w, t, z + 7), matrix_view(w, t, z + 8),
        matrix_view(w, t, z + 9), matrix_view(w, t, z + 10), matrix_view(w, t, z + 11),
        matrix_view(w, t, z + 12), matrix_view(w, t, z + 13), matrix_view(w, t, z + 14),
        matrix_view(w, t, z + 15), matrix_view(w, t, z + 16), matrix_view(w, t, z + 17),
        matrix_view(w, t, z + 18), matrix_view(w, t, z + 19),
    )  # fmt: skip
    cubes = (cube_view(w, t, z + 20), cube_view(w, t, z + 21), cube_view(w, t, z + 22))
    vecs = (
        vector_view(w, t, z + 23), vector_view(w, t, z + 24), vector_view(w, t, z + 25),
        vector_view(w, t, z + 26), vector_view(w, t, z + 27), vector_view(w, t, z + 28),
        vector_view(w, t, z + 29), vector_view(w, t, z + 30), vector_view(w, t, z + 31),
        vector_view(w, t, z + 32), vector_view(w, t, z + 33), vector_view(w, t, z + 34),
        vector_view(w, t, z + 35), vector_view(w, t, z + 36), vector_view(w, t, z + 37),
    )  # fmt: skip
    return mats, cubes, vecs
