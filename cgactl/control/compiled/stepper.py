"""One compiled control step callable from Python, with its buffers allocated once."""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.views as views
from cgactl.control.compiled.form import controller_form
from cgactl.control.compiled.reference import load_sample
from cgactl.control.compiled.step import flat_law_step
from cgactl.control.references import ReferenceSample
from cgactl.errors import InvalidInputError
from cgactl.validation import real_array

FloatArray = NDArray[np.float64]
_FLOAT64 = np.dtype(np.float64)


class CompiledStep:
    """``controller.step`` as one numba call writing into preallocated arrays.

    After :meth:`__call__`, ``qdot`` ``(dof,)`` [rad/s] holds the command, ``diag`` the
    diagnostics (``layout.DIAG_NAMES``), ``pose`` the ``(4, 4)`` tool pose, ``point_line`` the
    tool point and line (x', n, m) and ``errors`` (e_p, e_o), all views of the one buffer
    ``work``. The buffers are overwritten by the next call.

    Raises:
        InvalidInputError: the controller has no compiled form.
    """

    def __init__(self, controller: Any) -> None:
        form = controller_form(controller)
        if form is None:
            raise InvalidInputError(
                f"{type(controller).__name__} has no compiled step (it needs a "
                "TrackingController with a TaskLaw over a SerialChain)"
            )
        self.form = form
        mats, vecs = lay.workspace(form.dof)
        extra = (form.chain, form.law, np.zeros(lay.REF_SIZE), np.zeros(form.dof),
                 np.zeros(lay.DIAG_SIZE))  # fmt: skip
        self._work, self._table = views.pack((*mats, *vecs, *extra))
        self.work = self._work
        shared = views.unpack(self._work, self._table)
        n_m = len(mats)
        self.mats = tuple(shared[:n_m])
        self.vecs = tuple(shared[n_m : n_m + len(vecs)])
        self.ref, self.qdot, self.diag = shared[-3:]
        self.pose = self.mats[lay.M_POSE]
        self.point_line = self.vecs[lay.V_PL]
        self.errors = self.vecs[lay.V_E][: 3 + form.n_o]
        self._shape = (form.dof,)
        self._kernel = _entry_point(self.qdot, self._work, self._table)

    def load_reference(self, ref: ReferenceSample) -> FloatArray:
        """Copy a reference sample into the step's reference buffer (layout R_*)."""
        return load_sample(ref, self.ref)

    def __call__(self, q: FloatArray, ref: FloatArray, diagnostics: bool = True) -> int:
        """Evaluate the law at q ``(dof,)`` for the reference buffer ``ref``; returns
        ``layout.OK`` or a ``FAIL_*`` code (see ``layout.FAILURES``).

        Raises:
            ShapeError: q is not ``(dof,)`` or ``ref`` not ``(REF_SIZE,)``.
        """
        if not (
            type(q) is np.ndarray
            and q.dtype is _FLOAT64
            and q.shape == self._shape
            and q.flags.c_contiguous
        ):
            q = np.ascontiguousarray(real_array(q, "q", self._shape, finite=False))
        if ref is not self.ref:
            self.ref[:] = real_array(ref, "ref", (lay.REF_SIZE,), finite=False)
        return int(self._kernel(q, self._work, self._table, diagnostics))


def _entry_point(q: FloatArray, work: FloatArray, table: NDArray[np.int64]) -> Any:
    """:func:`flat_law_step` compiled (or loaded from the cache) for exactly these argument
    types, called without numba's type dispatch (a few µs of a ~10 µs step)."""

    types = (q, work, table, True)
    return flat_law_step.compile(tuple(numba.typeof(a) for a in types))  # type: ignore[no-untyped-call]
