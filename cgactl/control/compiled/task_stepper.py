"""One compiled step of the task-list engine callable from Python, with its buffers allocated
once: a task-list controller's, or a tracking controller's over its law's task list
(:mod:`.form`)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.task_layout as tl
from cgactl.control.compiled.form import controller_form
from cgactl.control.compiled.reference import load_sample
from cgactl.control.compiled.stack_step import stack_step
from cgactl.control.references import ReferenceSample
from cgactl.errors import InvalidInputError

FloatArray = NDArray[np.float64]


class CompiledTaskStep:
    """``TaskController.step`` (or ``TrackingController.step`` with a ``TaskLaw``) as one numba
    call writing into preallocated arrays.

    After :meth:`__call__`, ``qdot`` ``(dof,)`` [rad/s] holds the command, ``diag`` the
    diagnostics (``layout.DIAG_NAMES``, then the null-space dimension), ``errors`` (e_p, e_o)
    and :meth:`value` each task's residual, Jacobian, feed-forward and independent rows (tasks
    then monitors, in the stack's order), all views of the one buffer ``work``. The buffers are
    overwritten by the next call.

    Raises:
        InvalidInputError: the controller has no compiled form (the message says why).
    """

    def __init__(self, controller: Any) -> None:
        form = controller_form(controller)
        if isinstance(form, str):
            raise InvalidInputError(f"{type(controller).__name__} has no compiled step: {form}")
        self.form = form
        # every array a C-contiguous view of one buffer, so a caller copies a step out at once
        ws = form.workspace((form.dof, tl.DIAG_SIZE, lay.REF_SIZE))
        self.work, self.mats, self.cubes, self.vecs = ws.work, ws.mats, ws.cubes, ws.vecs
        self.qdot, self.diag, self.ref = ws.extras
        self.errors = self.vecs[tl.V_E]

    def load_reference(self, ref: ReferenceSample) -> FloatArray:
        """Copy a reference sample into the step's reference buffer (layout R_*)."""
        return load_sample(ref, self.ref)

    def __call__(self, t: float, q: FloatArray, ref: FloatArray, diagnostics: bool = True) -> int:
        """Evaluate the task list at time t [s] and q ``(dof,)`` float64 for the reference
        buffer ``ref``; returns ``layout.OK`` or a ``FAIL_*`` code (``layout.FAILURES``)."""
        f = self.form
        code = stack_step(
            f.chain, f.stack, f.rows, f.order, f.starts, f.measured, f.homes, q, float(t), ref,
            self.mats, self.cubes, self.vecs, self.qdot, self.diag, diagnostics,
        )  # fmt: skip
        return int(code)

    def value(self, i: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(residual, jacobian, feedforward, independent)`` of task i after a call."""
        row = self.form.rows[i]
        dim, nind = int(row[tl.T_DIM]), int(row[tl.T_NIND])
        return (
            self.mats[tl.M_RES][i, :dim],
            self.cubes[tl.C_JAC][i, :dim],
            self.mats[tl.M_FF][i, :dim],
            self.cubes[tl.C_IND][i, :nind],
        )
