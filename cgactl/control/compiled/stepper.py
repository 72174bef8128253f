"""One compiled control step callable from Python, with its buffers allocated once."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.control.compiled import layout as lay
from cgactl.control.compiled.form import controller_form
from cgactl.control.compiled.step import law_step
from cgactl.control.references import ReferenceSample
from cgactl.errors import InvalidInputError
from cgactl.validation import real_array

FloatArray = NDArray[np.float64]


class CompiledStep:
    """``controller.step`` as one numba call writing into preallocated arrays.

    After :meth:`__call__`, ``qdot`` ``(dof,)`` [rad/s] holds the command, ``diag`` the
    diagnostics (``layout.DIAG_NAMES``), ``pose`` the ``(4, 4)`` tool pose, ``point_line`` the
    tool point and line (x', n, m) and ``errors`` (e_p, e_o). The buffers are overwritten by
    the next call.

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
        self.mats, self.vecs = lay.workspace(form.dof)
        self.qdot = np.zeros(form.dof)
        self.diag = np.zeros(lay.DIAG_SIZE)
        self.ref = np.zeros(lay.REF_SIZE)
        self.pose = self.mats[lay.M_POSE]
        self.point_line = self.vecs[lay.V_PL]
        self.errors = self.vecs[lay.V_E][: 3 + form.n_o]
        self._kernel = _entry_point(
            form.chain, form.law, self.qdot, self.ref, self.mats, self.vecs, self.qdot, self.diag
        )

    def load_reference(self, ref: ReferenceSample) -> FloatArray:
        """Copy a reference sample into the step's reference buffer (layout R_*)."""
        buf = self.ref
        buf[lay.R_POS : lay.R_POS + 3] = ref.position
        buf[lay.R_VEL : lay.R_VEL + 3] = ref.velocity
        buf[lay.R_DIR : lay.R_DIR + 3] = ref.direction
        buf[lay.R_RATE : lay.R_RATE + 3] = ref.direction_rate
        return buf

    def __call__(self, q: FloatArray, ref: FloatArray, diagnostics: bool = True) -> int:
        """Evaluate the law at q ``(dof,)`` for the reference buffer ``ref``; returns
        ``layout.OK`` or a ``FAIL_*`` code (see ``layout.FAILURES``).

        Raises:
            ShapeError: q is not ``(dof,)`` or ``ref`` not ``(REF_SIZE,)``.
        """
        f = self.form
        if type(q) is not np.ndarray or q.dtype != np.float64 or q.shape != (f.dof,):
            q = np.ascontiguousarray(real_array(q, "q", (f.dof,), finite=False))
        elif not q.flags.c_contiguous:
            q = np.ascontiguousarray(q)
        if ref is not self.ref:
            ref = np.ascontiguousarray(real_array(ref, "ref", (lay.REF_SIZE,), finite=False))
        code = self._kernel(
            f.chain, f.law, q, ref, self.mats, self.vecs, self.qdot, self.diag, diagnostics
        )
        return int(code)


def _entry_point(
    chain: FloatArray, law: FloatArray, q: FloatArray, ref: FloatArray,
    mats: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...], qdot: FloatArray,
    diag: FloatArray,
) -> Any:  # fmt: skip
    """:func:`law_step` compiled (or loaded from the cache) for exactly these argument types,
    called without numba's type dispatch, which for 21 arrays costs more than the step."""
    import numba

    types = (chain, law, q, ref, mats, vecs, qdot, diag, True)
    return law_step.compile(tuple(numba.typeof(a) for a in types))  # type: ignore[no-untyped-call]
