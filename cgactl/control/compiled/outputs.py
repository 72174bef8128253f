"""The public ``step`` of :class:`~cgactl.control.TrackingController` and
:class:`~cgactl.control.tasks.TaskController` on the compiled path: one compiled step of the
task-list engine (:class:`.task_stepper.CompiledTaskStep`, over a law's task list for the
tracking controller) and the
:class:`~cgactl.control.ControlOutput` the Python path builds, made from copies of its buffers.

:func:`fast_step` builds it for a controller (None: no compiled form, the step stays in
Python). :meth:`LawOutputStep.step` and :meth:`TaskOutputStep.step` return None when the path
in force is ``"python"`` and for a step the compiled call does not take as it is (a reference
that is not a plain ``ReferenceSample``, or a failure code: NaN q, NaN kinematics, a degenerate
task, a non-converged SVD); the controller then takes the step on the Python path, which raises
its specific error. A q that is not a contiguous float64 ``(dof,)`` array goes through the
controller's ``check_q`` first (its ShapeError or InvalidInputError). Every array of an output
is a view of one fresh copy of the step's buffers: the outputs of two calls never share memory,
and none shares the compiled step's buffers (which the next call overwrites). The output's
``info`` holds that copy and builds its ``Task`` (and a task list's values) when first read:
most callers never read them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.task_layout as tl
from cgactl.control.compiled.form import controller_form
from cgactl.control.compiled.path import active_path
from cgactl.control.compiled.task_stepper import CompiledTaskStep
from cgactl.control.compiled.work_views import offset_in
from cgactl.control.controller import COMPILED_STEP, ControlOutput
from cgactl.control.law import SolveInfo, Task
from cgactl.control.references import ReferenceSample
from cgactl.control.tasks.base import TaskValue
from cgactl.control.tasks.controller import TaskController, TaskSolveInfo

FloatArray = NDArray[np.float64]
_ND, _F64 = np.ndarray, np.dtype(np.float64)
_new = object.__new__
_clock = time.perf_counter


def _python() -> bool:
    """Whether the path in force is ``"python"`` (then the controller's Python step runs)."""
    return active_path() == "python"


def _record(cls: type, **fields: Any) -> Any:
    """An instance of the frozen dataclass ``cls`` with every field set, without its __init__
    (which costs more than the rest of the output, as in ``tasks.controller.diagnostic_task``;
    the law's step fills ``__dict__`` from a dict display, the same)."""
    obj: Any = _new(cls)
    obj.__dict__.update(fields)
    return obj


def _plain_q(q: Any, dof: int, check_q: Callable[[Any], FloatArray]) -> FloatArray:
    """q as the contiguous float64 ``(dof,)`` array the kernels take (``check_q`` raises the
    Python path's errors for anything else; NaN is left to the kernel's FAIL_Q)."""
    if type(q) is _ND and q.dtype is _F64 and q.shape == (dof,) and q.flags.c_contiguous:
        return q
    return np.ascontiguousarray(check_q(q))


def _offsets(work: FloatArray, parts: tuple[tuple[str, FloatArray, int], ...]) -> tuple[
    NDArray[np.intp], dict[str, int]
]:  # fmt: skip
    """The indices into ``work`` of each part's first ``size`` entries (each part a row-major
    view of ``work``), concatenated, and where each part starts in the gathered copy."""
    index, at, offset = [], {}, 0
    for name, view, size in parts:
        first = offset_in(work, view)
        index.append(np.arange(first, first + size))
        at[name] = offset
        offset += size
    return np.concatenate(index).astype(np.intp), at


class CompiledSolveInfo(SolveInfo):
    """A :class:`SolveInfo` of a compiled step: ``task`` is made from the step's copy when
    first read (then kept). Pickles as a plain :class:`SolveInfo`."""

    def __getattr__(self, name: str) -> Any:
        d = self.__dict__
        if name != "task" or "_copy" not in d:
            raise AttributeError(name)
        value = d["task"] = d["_maker"].task(d["_copy"])
        return value

    def __reduce__(self) -> tuple[Any, ...]:
        return SolveInfo, (self.task, self.alpha, self.h)


class CompiledTaskSolveInfo(TaskSolveInfo):
    """A :class:`TaskSolveInfo` of a compiled task-list step: ``task`` and ``values`` are made
    from the step's copy when first read (then kept). Pickles as a plain TaskSolveInfo."""

    def __getattr__(self, name: str) -> Any:
        d = self.__dict__
        if name not in ("task", "values") or "_copy" not in d:
            raise AttributeError(name)
        value = d[name] = getattr(d["_maker"], name)(d["_copy"], d["_ref"])
        return value

    def __reduce__(self) -> tuple[Any, ...]:
        return TaskSolveInfo, (self.task, self.alpha, self.h, self.values)


class CopiedStep:
    """A compiled step whose buffers are gathered into one fresh copy after each call (the
    part both public steps share; each subclass sets ``compiled``, ``check_q``, ``dof``,
    ``_work`` and ``_index``)."""

    compiled: CompiledTaskStep
    check_q: Callable[[Any], FloatArray]
    dof: int
    _work: FloatArray
    _index: NDArray[np.intp]

    def copied_step(self, q: Any, ref: Any) -> tuple[FloatArray, float] | None:
        """One compiled step at q for the sample ``ref``: the copy of its buffers and the
        step's wall time [s], or None (the Python path takes the step: module docstring)."""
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
        return self._work.take(self._index), elapsed


class LawOutputStep(CopiedStep):
    """``TrackingController.step`` (a TaskLaw over a SerialChain) on :class:`CompiledTaskStep`
    over the law's task list (:mod:`.form`).

    Each output's arrays are views of one gathered copy of the step's buffers (q̇, pose, tool
    point and direction, e_p, e_o, the diagnostics, then the solve's rows and velocities,
    [J_x; J_o], the independent rows and both tasks' feed-forwards)."""

    def __init__(self, controller: Any) -> None:
        self.compiled = s = CompiledTaskStep(controller)
        self.check_q = controller.check_q
        f = s.form
        self.dof = dof = f.dof
        law = controller.law
        self.n_o = n_o = 6 if law.orientation_mode == "line" else 3
        self.gains = (np.asarray(law.k1), np.asarray(law.k2))
        self.total, self.ni = total, ni = int(f.solve_rows), int(f.independent)
        ip, io = int(f.stack[tl.S_EP]), int(f.stack[tl.S_EO])
        mats, vecs = s.mats, s.vecs
        self._work = s.work
        self._index, self._at = _offsets(s.work, (
            ("qdot", s.qdot, dof), ("pose", mats[tl.M_POSE], 16), ("pl", vecs[tl.V_PL], 6),
            ("ep", mats[tl.M_RES][ip], 3), ("eo", mats[tl.M_RES][io], n_o),
            ("diag", s.diag, lay.DIAG_SIZE), ("J", mats[tl.M_JA], total * dof),
            ("v", vecs[tl.V_VA], total), ("Jx", mats[tl.M_JXW], 3 * dof),
            ("Jo", mats[tl.M_JL], n_o * dof), ("Jind", mats[tl.M_JI], ni * dof),
            ("fp", mats[tl.M_FF][ip], 3), ("fo", mats[tl.M_FF][io], n_o),
        ))  # fmt: skip
        at = self._at
        self._slices = (slice(0, dof), slice(at["pose"], at["pose"] + 16),
                        slice(at["pl"], at["pl"] + 3), slice(at["pl"] + 3, at["pl"] + 6),
                        slice(at["ep"], at["ep"] + 3), slice(at["eo"], at["eo"] + n_o),
                        slice(at["diag"], at["diag"] + lay.DIAG_SIZE))  # fmt: skip

    def step(self, t: float, q: Any, ref: Any) -> ControlOutput | None:
        """The step's :class:`ControlOutput`, or None (the Python path takes the step)."""
        taken = self.copied_step(q, ref)
        if taken is None:
            return None
        c, elapsed = taken
        i_q, i_pose, i_x, i_n, i_ep, i_eo, i_diag = self._slices
        V_p, V_o, alpha, h, manip, smin, cond = c[i_diag].tolist()
        info = _record(CompiledSolveInfo, alpha=alpha, h=h, _copy=c, _maker=self)
        return _record(  # type: ignore[no-any-return]
            ControlOutput, qdot=c[i_q], pose=c[i_pose].reshape(4, 4), position=c[i_x],
            direction=c[i_n], e_p=c[i_ep], e_o=c[i_eo], V_p=V_p, V_o=V_o, alpha=alpha, h=h,
            manipulability=manip, sigma_min=smin, condition=cond, compute_time=elapsed,
            info=info, residuals={}, nullspace_dim=-1,
        )  # fmt: skip

    def task(self, c: FloatArray) -> Task:
        """The :class:`Task` of the step copied into ``c`` (views of it; v_p and v_o are the
        law's ``feed-forward − K e`` of both tasks, whichever the combination solves)."""
        at, dof, n_o, total, ni = self._at, self.dof, self.n_o, self.total, self.ni
        e_p, e_o = c[at["ep"] : at["ep"] + 3], c[at["eo"] : at["eo"] + n_o]
        k1, k2 = self.gains
        v_p = c[at["fp"] : at["fp"] + 3] - k1 * e_p
        v_o = c[at["fo"] : at["fo"] + n_o] - k2 * e_o
        J = c[at["J"] : at["J"] + total * dof].reshape(total, dof)
        J_x = c[at["Jx"] : at["Jx"] + 3 * dof].reshape(3, dof)
        J_o = c[at["Jo"] : at["Jo"] + n_o * dof].reshape(n_o, dof)
        J_ind = c[at["Jind"] : at["Jind"] + ni * dof].reshape(ni, dof)
        d = at["diag"]
        return Task(J, c[at["v"] : at["v"] + total], J_x, v_p, J_o, v_o, e_p, e_o,
                    float(c[d + lay.D_VP]), float(c[d + lay.D_VO]), J_ind)  # fmt: skip


class TaskOutputs:
    """The :class:`ControlOutput` of a compiled task-list step (the form ``form``; its
    workspace, answer and diagnostics views of the one buffer ``work``) from one gathered copy
    of its buffers (q̇, pose, tool point and direction, e, the diagnostics, the residuals,
    then the rows and task values). The public task step and the task QP's fast path
    (``baselines.qp_task_fast``) both build their outputs here."""

    def __init__(self, form: Any, work: FloatArray, mats: tuple[FloatArray, ...],
                 cubes: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...], qdot: FloatArray,
                 diag: FloatArray) -> None:  # fmt: skip
        self.dof = dof = form.dof
        self.names = form.names
        total, ni = int(form.solve_rows), int(form.independent)
        tasks = [(int(r[tl.T_DIM]), int(r[tl.T_NIND]), r[tl.T_BASIS] == 1.0)
                 for r in form.rows]  # fmt: skip
        parts: list[tuple[str, FloatArray, int]] = [
            ("qdot", qdot, dof), ("pose", mats[tl.M_POSE], 16), ("pl", vecs[tl.V_PL], 6),
            ("e", vecs[tl.V_E], 6), ("diag", diag, tl.DIAG_SIZE),
        ]  # fmt: skip
        parts += [(f"res{i}", mats[tl.M_RES][i], dim) for i, (dim, _, _) in enumerate(tasks)]
        parts += [
            ("J", mats[tl.M_JA], total * dof), ("v", vecs[tl.V_VA], total),
            ("Jx", mats[tl.M_JXW], 3 * dof), ("Jo", mats[tl.M_JL], 3 * dof),
            ("Jind", mats[tl.M_JI], ni * dof),
        ]  # fmt: skip
        for i, (dim, nind, based) in enumerate(tasks):
            parts += [(f"jac{i}", cubes[tl.C_JAC][i], dim * dof), (f"ff{i}", mats[tl.M_FF][i], dim),
                      (f"ind{i}", cubes[tl.C_IND][i], nind * dof)]  # fmt: skip
            if based:
                parts += [(f"bas{i}a", cubes[tl.C_BAS][i, 0], dim),
                          (f"bas{i}b", cubes[tl.C_BAS][i, 1], dim)]  # fmt: skip
        self._work = work
        self._index, at = _offsets(work, tuple(parts))
        self._at, self._tasks, self._total, self._ni = at, tasks, total, ni
        self._slices = (slice(0, dof), slice(at["pose"], at["pose"] + 16),
                        slice(at["pl"], at["pl"] + 3), slice(at["pl"] + 3, at["pl"] + 6),
                        slice(at["e"], at["e"] + 3), slice(at["e"] + 3, at["e"] + 6),
                        slice(at["diag"], at["diag"] + tl.DIAG_SIZE))  # fmt: skip
        self._residuals = tuple(
            (name, slice(at[f"res{i}"], at[f"res{i}"] + dim))
            for i, (name, (dim, _, _)) in enumerate(zip(form.names, tasks, strict=True))
        )

    def copy(self) -> FloatArray:
        """One fresh copy of the step's buffers (the parts the outputs read)."""
        return self._work.take(self._index)

    def output(self, c: FloatArray, elapsed: float, ref: ReferenceSample) -> ControlOutput:
        """The :class:`ControlOutput` of the step copied into ``c`` (:meth:`copy`) for the
        sample ``ref``, which took ``elapsed`` [s]."""
        i_q, i_pose, i_x, i_n, i_ep, i_eo, i_diag = self._slices
        V_p, V_o, alpha, h, manip, smin, cond, null = c[i_diag].tolist()
        info = self.info(c, ref)
        return _record(  # type: ignore[no-any-return]
            ControlOutput, qdot=c[i_q], pose=c[i_pose].reshape(4, 4), position=c[i_x],
            direction=c[i_n], e_p=c[i_ep], e_o=c[i_eo], V_p=V_p, V_o=V_o, alpha=alpha, h=h,
            manipulability=manip, sigma_min=smin, condition=cond, compute_time=elapsed,
            info=info, residuals={name: c[i] for name, i in self._residuals},
            nullspace_dim=int(null),
        )  # fmt: skip

    def info(self, c: FloatArray, ref: ReferenceSample) -> TaskSolveInfo:
        """The step's :class:`TaskSolveInfo` (its task and values made when first read)."""
        d = self._at["diag"]
        return _record(  # type: ignore[no-any-return]
            CompiledTaskSolveInfo, alpha=float(c[d + lay.D_ALPHA]), h=float(c[d + lay.D_H]),
            _copy=c, _ref=ref, _maker=self,
        )  # fmt: skip

    def task(self, c: FloatArray, ref: ReferenceSample) -> Task:
        """The :class:`Task` record of the step copied into ``c`` (as ``diagnostic_task``)."""
        at, dof, total, ni = self._at, self.dof, self._total, self._ni
        e, d = at["e"], at["diag"]
        return Task(
            c[at["J"] : at["J"] + total * dof].reshape(total, dof), c[at["v"] : at["v"] + total],
            c[at["Jx"] : at["Jx"] + 3 * dof].reshape(3, dof), ref.velocity,
            c[at["Jo"] : at["Jo"] + 3 * dof].reshape(3, dof), ref.direction_rate,
            c[e : e + 3], c[e + 3 : e + 6], float(c[d + lay.D_VP]), float(c[d + lay.D_VO]),
            c[at["Jind"] : at["Jind"] + ni * dof].reshape(ni, dof),
        )  # fmt: skip

    def values(self, c: FloatArray, ref: ReferenceSample) -> list[TaskValue]:
        """Every task's and monitor's :class:`TaskValue` of the step copied into ``c``."""
        at, dof, out = self._at, self.dof, []
        for i, (dim, nind, based) in enumerate(self._tasks):
            r, f, j, k = at[f"res{i}"], at[f"ff{i}"], at[f"jac{i}"], at[f"ind{i}"]
            basis = None
            if based:
                a, b = at[f"bas{i}a"], at[f"bas{i}b"]
                basis = np.stack([c[a : a + dim], c[b : b + dim]])
            out.append(TaskValue(c[r : r + dim], c[j : j + dim * dof].reshape(dim, dof),
                                 c[f : f + dim], c[k : k + nind * dof].reshape(nind, dof),
                                 basis))  # fmt: skip
        return out


class TaskOutputStep(CopiedStep):
    """``TaskController.step`` (shipped tasks over a SerialChain) on :class:`CompiledTaskStep`,
    its outputs built by :class:`TaskOutputs`."""

    def __init__(self, controller: Any) -> None:
        self.compiled = s = CompiledTaskStep(controller)
        self.check_q = controller.check_q
        self.dof = s.form.dof
        self.outputs = TaskOutputs(s.form, s.work, s.mats, s.cubes, s.vecs, s.qdot, s.diag)
        self._work, self._index = s.work, self.outputs._index

    def step(self, t: float, q: Any, ref: Any) -> ControlOutput | None:
        """The step's :class:`ControlOutput`, or None (the Python path takes the step)."""
        taken = self.copied_step(q, ref)
        if taken is None:
            return None
        return self.outputs.output(taken[0], taken[1], ref)


def fast_step(controller: Any) -> LawOutputStep | TaskOutputStep | None:
    """The compiled public step of ``controller``, or None when it has no compiled form (a
    plugin task, a subclass, another law or kinematics provider: its step stays in Python)."""
    if isinstance(controller_form(controller), str):
        return None
    if type(controller) is TaskController:
        return TaskOutputStep(controller)
    return LawOutputStep(controller)


COMPILED_STEP.append(fast_step)  # the hook of cgactl.control.controller
