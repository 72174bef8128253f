"""The closed loop of a compiled task list in one numba call: :func:`task_step` in the loop of
:mod:`.integrate`, recording every step's state, command, pose, point and line, reference,
e_p and e_o, the diagnostics, the null-space dimension and every task's and monitor's residual.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.task_layout as tl
from cgactl.control.compiled.integrate import LoopForm, LoopRun, stamped
from cgactl.control.compiled.records import result_arrays
from cgactl.control.compiled.reference import sample
from cgactl.control.compiled.stack_step import stack_step
from cgactl.control.compiled.task_form import StackForm

FloatArray = NDArray[np.float64]


@stamped
def task_step(stamp: str) -> Any:
    """The step as a closure over the sources' stamp (:func:`.integrate.stamped`)."""

    def task_step(
        args: tuple[Any, ...], t: float, q: FloatArray, qdot: FloatArray, k: int, record: bool
    ) -> int:  # pragma: no cover - compiled
        """The step of :mod:`.integrate` for a compiled task list: ``args`` (chain, stack, rows,
        order, starts, measured, homes, offsets, params, mats, cubes, vecs, ref, scratch, Q, QD,
        POSE, PL, REF, E, DIAG, RES; ``offsets[i]`` task i's first column of RES); ``record``
        writes sample k's state, command, pose, point and line, reference, errors, diagnostics
        and every task's residual."""
        _ = stamp  # numba's cache key (integrate.stamped)
        chain, stack, rows, order, starts, measured, homes, offsets, params = args[:9]
        mats, cubes, vecs, ref, scratch, Q, QD, POSE, PL, REF, E, DIAG, RES = args[9:]
        # ``record`` (a plain bool) is the step's diagnostics flag too: a literal would compile
        # the step once more
        if not record:
            code = sample(params, t, ref)
            if code != lay.OK:
                return code
            return int(stack_step(chain, stack, rows, order, starts, measured, homes, q, t, ref,
                                  mats, cubes, vecs, qdot, scratch, record))  # fmt: skip
        Q[k] = q
        code = sample(params, t, REF[k])
        if code != lay.OK:
            return code
        code = stack_step(chain, stack, rows, order, starts, measured, homes, q, t, REF[k], mats,
                          cubes, vecs, QD[k], DIAG[k], record)  # fmt: skip
        if code != lay.OK:
            return int(code)
        POSE[k] = mats[tl.M_POSE]
        PL[k] = vecs[tl.V_PL]
        E[k] = vecs[tl.V_E]
        residuals = mats[tl.M_RES]
        for i in range(rows.shape[0]):
            for c in range(offsets[i + 1] - offsets[i]):
                RES[k, offsets[i] + c] = residuals[i, c]
        qdot[:] = QD[k]
        return lay.OK

    return task_step


def loop_form(form: StackForm, params: FloatArray, n: int) -> LoopForm:
    """The loop form of n samples: :func:`task_step`, its workspace and records."""
    dof = form.dof
    _, mats, cubes, vecs, *_ = form.workspace()
    Q, QD = np.empty((n, dof)), np.empty((n, dof))
    POSE, PL, REF = np.empty((n, 4, 4)), np.empty((n, 9)), np.empty((n, lay.REF_SIZE))
    E, DIAG = np.empty((n, 6)), np.empty((n, tl.DIAG_SIZE))
    RES = np.empty((n, int(form.offsets[-1])))
    args = (form.chain, form.stack, form.rows, form.order, form.starts, form.measured,
            form.homes, form.offsets, params, mats, cubes, vecs, np.empty(lay.REF_SIZE),
            np.empty(tl.DIAG_SIZE), Q, QD, POSE, PL, REF, E, DIAG, RES)  # fmt: skip

    def finish(code: int, step: int, wall: float) -> LoopRun:
        arrays, residuals = task_arrays(form, (Q, QD, POSE, PL, REF, E, DIAG, RES),
                                        np.full(n, wall / max(n, 1)))  # fmt: skip
        return LoopRun(arrays, code, step, wall, residuals)

    return LoopForm(task_step, args, finish)


def task_arrays(
    form: StackForm, recs: tuple[FloatArray, ...], compute_time: FloatArray
) -> tuple[dict[str, FloatArray], dict[str, FloatArray]]:
    """The records (Q, QD, POSE, PL, REF, E, DIAG, RES) of a task list as ``SimulationResult``
    fields, with the per-step ``compute_time``, and the residuals by task name (a ``TaskLaw``'s
    list: the law's fields, no residuals)."""
    Q, QD, POSE, PL, REF, E, DIAG, RES = recs
    residuals = {
        name: np.ascontiguousarray(RES[:, form.offsets[i] : form.offsets[i + 1]])
        for i, name in enumerate(form.names)
    }
    if not form.reports_tasks:  # a TaskLaw's list: e_o is task S_EO's residual (a line's six)
        E = np.hstack([E[:, :3], residuals[form.names[int(form.stack[tl.S_EO])]]])
        return result_arrays((Q, QD, POSE, PL, REF, E, DIAG[:, : lay.DIAG_SIZE]),
                             compute_time), {}  # fmt: skip
    arrays = result_arrays((Q, QD, POSE, PL, REF, E, DIAG), compute_time)
    arrays["nullspace_dim"] = np.ascontiguousarray(DIAG[:, tl.D_NULL])
    return arrays, residuals
