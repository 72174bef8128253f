"""The public ``step`` of :class:`~cgactl.control.TrackingController` and
:class:`~cgactl.control.tasks.TaskController` on the compiled path: one compiled step
(:class:`.stepper.CompiledStep`, :class:`.task_stepper.CompiledTaskStep`) and the
:class:`~cgactl.control.ControlOutput` the Python path builds, made from copies of its buffers.

:func:`fast_step` builds it for a controller (None: no compiled form, the step stays in
Python). :meth:`LawOutputStep.step` and :meth:`TaskOutputStep.step` return None when the path
in force is ``"python"`` and for a step the compiled call does not take as it is (a reference
that is not a plain ``ReferenceSample``, or a failure code: NaN q, NaN kinematics, a degenerate
task, a non-converged SVD); the controller then takes the step on the Python path, which raises
its specific error. A q that is not a contiguous float64 ``(dof,)`` array goes through the
controller's ``check_q`` first (its ShapeError or InvalidInputError). Every array of an output
is a fresh copy: the outputs of two calls never share memory, and none shares the compiled
step's buffers (which the next call overwrites).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.control.compiled import layout as lay
from cgactl.control.compiled import task_layout as tl
from cgactl.control.compiled.form import controller_form
from cgactl.control.compiled.path import active_path
from cgactl.control.compiled.stepper import CompiledStep
from cgactl.control.compiled.task_form import stack_form
from cgactl.control.compiled.task_stepper import CompiledTaskStep
from cgactl.control.controller import ControlOutput
from cgactl.control.law import SolveInfo, Task
from cgactl.control.references import ReferenceSample
from cgactl.control.tasks.base import TaskValue
from cgactl.control.tasks.controller import TaskSolveInfo

FloatArray = NDArray[np.float64]
_ND, _F64 = np.ndarray, np.dtype(np.float64)
_new = object.__new__
_tuple_new = tuple.__new__
_clock = time.perf_counter


def _python() -> bool:
    """Whether the path in force is ``"python"`` (then the controller's Python step runs)."""
    return active_path() == "python"


def _record(cls: type, **fields: Any) -> Any:
    """An instance of the frozen dataclass ``cls`` with every field set, without its __init__
    (which costs more than the rest of the output, as in ``tasks.controller.diagnostic_task``)."""
    obj: Any = _new(cls)
    obj.__dict__.update(fields)
    return obj


def _plain_q(q: Any, dof: int, check_q: Callable[[Any], FloatArray]) -> FloatArray:
    """q as the contiguous float64 ``(dof,)`` array the kernels take (``check_q`` raises the
    Python path's errors for anything else; NaN is left to the kernel's FAIL_Q)."""
    if type(q) is _ND and q.dtype is _F64 and q.shape == (dof,) and q.flags.c_contiguous:
        return q
    return np.ascontiguousarray(check_q(q))


class LawOutputStep:
    """``TrackingController.step`` (a TaskLaw over a SerialChain) on :class:`CompiledStep`.

    The outputs' arrays are views of one gathered copy of the step's buffers (q̇, pose, tool
    point and direction, e, v, [J_x; J_o], the independent rows, the diagnostics)."""

    def __init__(self, controller: Any) -> None:
        self.compiled = s = CompiledStep(controller)
        self.check_q = controller.check_q
        form = s.form
        self.dof = dof = form.dof
        self.n_o = n_o = form.n_o
        self.comb = comb = form.law[lay.L_COMB]
        if comb == lay.POSITION:
            self.ni = 3
        elif comb == lay.ORIENTATION:
            self.ni = 4 if n_o == 6 else 2
        else:
            self.ni = 5
        parts = (
            ("qdot", s.qdot, dof), ("pose", s.pose, 16), ("pl", s.point_line, 6),
            ("e", s.errors, 3 + n_o), ("v", s.vecs[lay.V_V], 3 + n_o),
            ("Jx", s.mats[lay.M_JXW], 3 * dof), ("Jo", s.mats[lay.M_JL], n_o * dof),
            ("Jind", s.mats[lay.M_JIND], self.ni * dof), ("diag", s.diag, lay.DIAG_SIZE),
        )  # fmt: skip
        work = s.work
        index, at, offset = [], {}, 0
        for name, view, size in parts:  # each a row-major view of ``work``: its first entries
            first = (view.ctypes.data - work.ctypes.data) // work.itemsize
            index.append(np.arange(first, first + size))
            at[name] = offset
            offset += size
        self._work = work
        self._index = np.concatenate(index).astype(np.intp)
        self._at = at

    def step(self, t: float, q: Any, ref: Any) -> ControlOutput | None:
        """The step's :class:`ControlOutput`, or None (the Python path takes the step)."""
        if _python():
            return None
        q = _plain_q(q, self.dof, self.check_q)
        if type(ref) is not ReferenceSample:
            return None
        s = self.compiled
        start = _clock()
        s.load_reference(ref)
        code = s(q, s.ref)
        elapsed = _clock() - start
        if code != lay.OK:
            return None
        c = self._work.take(self._index)
        at, dof, n_o = self._at, self.dof, self.n_o
        a = at["pl"]
        e, v = at["e"], at["v"]
        e_p, e_o = c[e : e + 3], c[e + 3 : e + 3 + n_o]
        v_p, v_o = c[v : v + 3], c[v + 3 : v + 3 + n_o]
        rows = c[at["Jx"] : at["Jind"]].reshape(3 + n_o, dof)
        J_x, J_o = rows[:3], rows[3:]
        ind = at["Jind"]
        J_ind = c[ind : ind + self.ni * dof].reshape(self.ni, dof)
        diag = c[at["diag"] : at["diag"] + lay.DIAG_SIZE].tolist()
        comb = self.comb
        if comb == lay.POSITION:
            J, vel, J_ind = J_x, v_p, J_x
        elif comb == lay.ORIENTATION:
            J, vel = J_o, v_o
        else:
            J, vel = rows, c[v : v + 3 + n_o]
        V_p, V_o, alpha, h = diag[lay.D_VP], diag[lay.D_VO], diag[lay.D_ALPHA], diag[lay.D_H]
        task = _record(Task, J=J, v=vel, J_x=J_x, v_p=v_p, J_o=J_o, v_o=v_o, e_p=e_p, e_o=e_o,
                       V_p=V_p, V_o=V_o, J_independent=J_ind)  # fmt: skip
        info = _record(SolveInfo, task=task, alpha=alpha, h=h)
        p = at["pose"]
        return _record(  # type: ignore[no-any-return]
            ControlOutput, qdot=c[:dof], pose=c[p : p + 16].reshape(4, 4),
            position=c[a : a + 3], direction=c[a + 3 : a + 6], e_p=e_p, e_o=e_o, V_p=V_p,
            V_o=V_o, alpha=alpha, h=h, manipulability=diag[lay.D_MANIP],
            sigma_min=diag[lay.D_SMIN], condition=diag[lay.D_COND], compute_time=elapsed,
            info=info, residuals={}, nullspace_dim=-1,
        )  # fmt: skip


class TaskOutputStep:
    """``TaskController.step`` (shipped tasks over a SerialChain) on :class:`CompiledTaskStep`."""

    def __init__(self, controller: Any) -> None:
        self.compiled = s = CompiledTaskStep(controller)
        self.check_q = controller.check_q
        f = s.form
        self.dof = f.dof
        self.names = f.names
        self.total = int(f.solve_rows)
        self.ni = int(f.independent)
        self._tasks = [
            (i, int(row[tl.T_DIM]), int(row[tl.T_NIND]), row[tl.T_CODE] == tl.AXIS_THROUGH_POINT)
            for i, row in enumerate(f.rows)
        ]

    def step(self, t: float, q: Any, ref: Any) -> ControlOutput | None:
        """The step's :class:`ControlOutput`, or None (the Python path takes the step)."""
        if _python():
            return None
        q = _plain_q(q, self.dof, self.check_q)
        if type(ref) is not ReferenceSample:
            return None
        s = self.compiled
        start = _clock()
        s.load_reference(ref)
        code = s(ref.t, q, s.ref)
        elapsed = _clock() - start
        if code != lay.OK:
            return None
        mats, cubes, vecs = s.mats, s.cubes, s.vecs
        res, ff = mats[tl.M_RES].copy(), mats[tl.M_FF].copy()
        jac, ind, bas = cubes[tl.C_JAC].copy(), cubes[tl.C_IND].copy(), cubes[tl.C_BAS].copy()
        values = []
        residuals = {}
        for (i, dim, nind, based), name in zip(self._tasks, self.names, strict=True):
            r = res[i, :dim]
            basis = bas[i, :, :dim] if based else None
            values.append(_tuple_new(TaskValue, (r, jac[i, :dim], ff[i, :dim], ind[i, :nind],
                                                 basis)))  # fmt: skip
            residuals[name] = r
        E = vecs[tl.V_E][:6].copy()
        e_p, e_o = E[:3], E[3:]
        diag = s.diag.tolist()
        V_p, V_o, alpha, h = diag[lay.D_VP], diag[lay.D_VO], diag[lay.D_ALPHA], diag[lay.D_H]
        task = _record(
            Task, J=mats[tl.M_JA][: self.total].copy(), v=vecs[tl.V_VA][: self.total].copy(),
            J_x=mats[tl.M_JXW][:3].copy(), v_p=ref.velocity, J_o=mats[tl.M_JL][:3].copy(),
            v_o=ref.direction_rate, e_p=e_p, e_o=e_o, V_p=V_p, V_o=V_o,
            J_independent=mats[tl.M_JI][: self.ni].copy(),
        )  # fmt: skip
        info = _record(TaskSolveInfo, task=task, alpha=alpha, h=h, values=values)
        pl = vecs[tl.V_PL][:6].copy()
        return _record(  # type: ignore[no-any-return]
            ControlOutput, qdot=s.qdot.copy(), pose=mats[tl.M_POSE].copy(), position=pl[:3],
            direction=pl[3:], e_p=e_p, e_o=e_o, V_p=V_p, V_o=V_o, alpha=alpha, h=h,
            manipulability=diag[lay.D_MANIP], sigma_min=diag[lay.D_SMIN],
            condition=diag[lay.D_COND], compute_time=elapsed, info=info, residuals=residuals,
            nullspace_dim=int(diag[tl.D_NULL]),
        )  # fmt: skip


def fast_step(controller: Any) -> LawOutputStep | TaskOutputStep | None:
    """The compiled public step of ``controller``, or None when it has no compiled form (a
    plugin task, a subclass, another law or kinematics provider: its step stays in Python)."""
    if controller_form(controller) is not None:
        return LawOutputStep(controller)
    if not isinstance(stack_form(controller), str):
        return TaskOutputStep(controller)
    return None
