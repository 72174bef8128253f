"""The compiled step of a task list over a kinematics provider numba cannot call (Pinocchio):
a :class:`~cgactl.control.tasks.TaskController`'s list, or a
:class:`~cgactl.control.TrackingController`'s ``TaskLaw`` as its task list (:mod:`.form`). The
loop stays in Python and each evaluation is the compiled reference sample, the provider's own
calls and one compiled call for the rest (for a law, first its tasks evaluated on the fed
kinematics by :func:`.task_eval.evaluate_rows`; then the level solve and diagnostics of
:func:`.stack_solve.solve_stack` and the record of the sample), in the loop of
:mod:`.integrate`. ``SimulationResult.path`` is then ``"compiled-step"``.

The hooks, on the provider. A law's list: ``kinematics_feed(buffer)`` returns a callable
``fill(q)`` that writes the provider's ``kinematics(q)`` at chain coordinates q ``(dof,)``
[rad or m] into the float64 ``buffer`` of ``cgactl.chain.kernels.packed_size(dof)`` entries,
in the layout of :class:`~cgactl.chain.result.PackedKinematics` (pose 16 | position 3 | line 6
| [J_x; J_w] 6·dof | J_L 6·dof, row-major), or returns None when it cannot. A task list:
``task_feed(tasks, max_dim, kinematics, values, ref)`` returns a callable ``fill(q, t)`` that
writes ``kinematics(q)`` into the packed buffer ``kinematics`` (the same layout) and what its
``evaluate_task(task, state)`` hook gives for every task (tasks then monitors) at time t [s]
and the reference sample in ``ref`` (layout R_*) into ``values`` = [residuals (n, m) |
feed-forwards (n, m) | Jacobians (n, m, dof) | independent rows (n, m, dof) | bases (n, 2, m)],
m = ``max_dim``, row-major; or returns a string saying why it cannot. When a hook declines the
Python loop runs, and says so in ``SimulationResult.path_reason``.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.linalg as linalg
import cgactl.control.compiled.reference as reference
import cgactl.control.compiled.stack_solve as stack_solve
import cgactl.control.compiled.stack_step as stack_step
import cgactl.control.compiled.task_eval as task_eval
import cgactl.control.compiled.task_layout as tl
from cgactl.chain.kernels import packed_size
from cgactl.chain.serial_chain import SerialChain
from cgactl.control.compiled.form import law_list_form
from cgactl.control.compiled.integrate import LoopForm, LoopRun
from cgactl.control.compiled.linalg import finite_rows
from cgactl.control.compiled.reference import PARAMS_SIZE, sample
from cgactl.control.compiled.stack_solve import solve_stack
from cgactl.control.compiled.stack_step import source_stamp
from cgactl.control.compiled.task_form import StackForm, list_form
from cgactl.control.compiled.task_loop import task_arrays
from cgactl.control.compiled.work_views import (
    index_view,
    matrix_view,
    offset_in,
    table_row,
    vector_view,
    workspace_views,
)  # fmt: skip
from cgactl.control.controller import TrackingController
from cgactl.control.law import TaskLaw
from cgactl.control.tasks import TaskController
from cgactl.errors import CgaError, SimulationError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
PATH = "compiled-step"
#: view-table rows of the fixed parts, after the workspace's
F_STACK, F_ROWS, F_PARAMS, F_REF, F_DIAG = range(38, 43)
#: rows of the integer table ``ints``: order, starts, measured, offsets (offset, length)
I_ORDER, I_STARTS, I_MEASURED, I_OFFSETS = range(4)


@dataclass(frozen=True)
class TaskFeedForm:
    """A task list whose solve compiles (``form``: no chain of its own), its tasks then
    monitors and its provider; ``evaluate``: the compiled step evaluates the tasks on the
    kinematics the provider's ``kinematics_feed`` writes (a ``TaskLaw``'s list), else the
    provider's ``task_feed`` writes their values."""

    form: StackForm
    tasks: tuple[Any, ...]
    provider: Any
    evaluate: bool = False


def task_feed_form(controller: Any) -> TaskFeedForm | str | None:
    """The feed form of a task-list ``controller`` (or of a ``TrackingController`` with a
    ``TaskLaw``: its task list on a ``kinematics_feed``), why it has none, or None when this
    path does not apply (another controller or law, a SerialChain, or no hook)."""
    kin = controller.kinematics
    if type(controller) is TrackingController and type(controller.law) is TaskLaw:
        if type(kin) is SerialChain or not callable(getattr(kin, "kinematics_feed", None)):
            return None
        law = law_list_form(controller.law, dof=int(kin.dof))
        if isinstance(law, str):
            return law
        numbers = law.stack.copy()
        numbers[tl.S_EVALUATE] = 1.0
        return TaskFeedForm(replace(law, stack=numbers), (), kin, evaluate=True)
    if type(controller) is not TaskController:
        return None
    if type(kin) is SerialChain or not callable(getattr(kin, "task_feed", None)):
        return None
    if controller.evaluation_hook is None:
        return f"{type(kin).__name__} has a task_feed hook but no evaluate_task hook"
    form = list_form(controller.law, controller.offsets, int(kin.dof))
    if isinstance(form, str):
        return form
    stack = controller.law
    return TaskFeedForm(form, (*stack.tasks, *stack.monitors), kin)


def _layout(form: StackForm) -> tuple[FloatArray, IntArray, IntArray, int, int, int]:
    """The flat buffer of one run and its view table (offset, d0, d1, d2): the form's one-buffer
    workspace (:meth:`.task_form.StackForm.workspace`: the packed kinematics M_POSE, V_PL,
    M_JXW, M_JL and the task values M_RES, M_FF, C_JAC, C_IND, C_BAS each one contiguous run),
    then the fixed parts (rows ``F_*``). Returns (buffer, table, ints, kinematics offset,
    values offset, values size)."""
    fixed = [form.stack, form.rows, np.zeros(PARAMS_SIZE), np.zeros(lay.REF_SIZE),
             np.zeros(tl.DIAG_SIZE)]  # fmt: skip
    ws = form.workspace(tuple(a.size for a in fixed))
    work = ws.work
    extra_rows = []
    for view, part in zip(ws.extras, fixed, strict=True):
        view[:] = part.ravel()
        extra_rows.append(table_row(offset_in(work, view), part))
    table = np.vstack([ws.table, np.array(extra_rows, dtype=np.int64)])
    head: list[int] = []
    body: list[int] = []
    for indices in (form.order, form.starts, form.measured, form.offsets):
        head += [8 + len(body), int(indices.size)]
        body += [int(v) for v in indices]
    ints = np.array(head + body, dtype=np.int64)
    kin_at, values_at = offset_in(work, ws.kinematics), offset_in(work, ws.values)
    return work, table, ints, kin_at, values_at, int(ws.values.size)


def _entry_point(stamp: str) -> Any:
    """:func:`prepare` and :func:`task_feed_step` as closures over ``stamp`` (see
    :func:`.stack_step._entry_point`: a change in a module they call compiles them afresh)."""

    @njit(cache=True)
    def prepare(work: FloatArray, table: IntArray, t: float) -> int:  # pragma: no cover
        """The reference sample at t [s] into the step's reference slot; OK or FAIL_REF."""
        _ = stamp  # part of numba's cache key (see stack_step._entry_point)
        return int(sample(vector_view(work, table, F_PARAMS), t, vector_view(work, table, F_REF)))

    @njit(cache=True)
    def task_feed_step(
        work: FloatArray, table: IntArray, ints: IntArray, rec: FloatArray, k: int,
        q: FloatArray, qdot: FloatArray, record: bool, t: float,
    ) -> int:  # fmt: skip  # pragma: no cover - compiled
        """q̇ at q into ``qdot``: the task list on the kinematics and task values the provider
        wrote into ``work`` for q (or, ``S_EVALUATE``, the tasks evaluated here on its
        kinematics at t [s]; the reference sampled by :func:`prepare`); with ``record``
        also sample k into ``rec[k]`` after its q (q̇, pose, point and line, reference, e_p and
        e_o, the diagnostics and null-space dimension, every task's residual). Returns
        layout.OK or a FAIL_* code."""
        _ = stamp
        mats, cubes, vecs = workspace_views(work, table)
        stack, rows = vector_view(work, table, F_STACK), matrix_view(work, table, F_ROWS)
        ref = vector_view(work, table, F_REF)
        order, starts = index_view(ints, I_ORDER), index_view(ints, I_STARTS)
        measured, offsets = index_view(ints, I_MEASURED), index_view(ints, I_OFFSETS)
        dof = q.shape[0]
        for j in range(dof):
            if not math.isfinite(q[j]):
                return lay.FAIL_Q
        pl = vecs[tl.V_PL]
        for i in range(9):
            if not math.isfinite(pl[i]):
                return lay.FAIL_KIN
        if not (finite_rows(mats[tl.M_JXW], 6) and finite_rows(mats[tl.M_JL], 6)):
            return lay.FAIL_KIN
        if stack[tl.S_EVALUATE] == 1.0:  # the tasks on the fed kinematics, at t [s]
            code = task_eval.evaluate_rows(rows, q, t, ref, mats, cubes, vecs)
            if code != lay.OK:
                return int(code)
        if not record:
            return int(solve_stack(stack, rows, order, starts, measured, ref, mats, cubes, vecs,
                                   qdot, vector_view(work, table, F_DIAG), record))  # fmt: skip
        row = rec[k]
        o_pose = 2 * dof
        o_ref = o_pose + 25
        o_e = o_ref + lay.REF_SIZE
        o_diag = o_e + 6
        o_res = o_diag + tl.DIAG_SIZE
        diag = row[o_diag : o_diag + tl.DIAG_SIZE]
        code = solve_stack(stack, rows, order, starts, measured, ref, mats, cubes, vecs,
                           row[dof : 2 * dof], diag, record)  # fmt: skip
        if code != lay.OK:
            return int(code)
        pose, E, RES = mats[tl.M_POSE], vecs[tl.V_E], mats[tl.M_RES]
        for a in range(4):
            for b in range(4):
                row[o_pose + 4 * a + b] = pose[a, b]
        for i in range(9):
            row[o_pose + 16 + i] = pl[i]
        for i in range(lay.REF_SIZE):
            row[o_ref + i] = ref[i]
        for i in range(6):
            row[o_e + i] = E[i]
        for i in range(rows.shape[0]):
            for c in range(offsets[i + 1] - offsets[i]):
                row[o_res + offsets[i] + c] = RES[i, c]
        qdot[:] = row[dof : 2 * dof]
        return lay.OK

    return prepare, task_feed_step


#: SHA-256 of the modules the step calls into.
SOURCE_STAMP = stack_step.SOURCE_STAMP + source_stamp(stack_solve, reference, linalg, lay, tl)
prepare, task_feed_step = _entry_point(SOURCE_STAMP)


def _fill(
    fed: TaskFeedForm, kinematics: FloatArray, values: FloatArray, ref: FloatArray
) -> Callable[[FloatArray, float], None] | str:
    """The provider's ``fill(q, t)``: its ``task_feed``, or (``fed.evaluate``) its
    ``kinematics_feed`` (the compiled step evaluates the tasks); or why it declined."""
    if not fed.evaluate:
        made: Callable[[FloatArray, float], None] | str = fed.provider.task_feed(
            fed.tasks, fed.form.max_dim, kinematics, values, ref
        )
        return made
    inner = fed.provider.kinematics_feed(kinematics)
    if inner is None:
        return f"{type(fed.provider).__name__} declined to feed the compiled step"

    def fill(q: FloatArray, t: float) -> None:
        inner(q)

    return fill


def loop_form(fed: TaskFeedForm, params: FloatArray, n: int, dt: float) -> LoopForm | str:
    """The loop form of n samples at the period dt [s]: the reference sample, the provider's
    fill and :func:`task_feed_step` per evaluation, or why not (the provider's ``task_feed``
    declined). ``compute_time`` is each step's wall time (RK4 stages included).

    Its step raises SimulationError when the provider's fill raises a CgaError (names the
    step).
    """
    form = fed.form
    dof = form.dof
    work, table, ints, kin_at, values_at, size = _layout(form)
    fill = _fill(fed, work[kin_at : kin_at + packed_size(dof)], work[values_at : values_at + size],
                 work[table[F_REF, 0] : table[F_REF, 0] + lay.REF_SIZE])  # fmt: skip
    if isinstance(fill, str):
        return fill
    work[table[F_PARAMS, 0] : table[F_PARAMS, 0] + PARAMS_SIZE] = params
    width = 2 * dof + 25 + lay.REF_SIZE + 6 + tl.DIAG_SIZE + int(form.offsets[-1])
    rec = np.zeros((n, width))
    times = np.zeros(n)
    clock = time.perf_counter

    def step(_: Any, t: float, q: FloatArray, qdot: FloatArray, k: int, record: bool) -> int:
        tic = clock()
        if record:
            rec[k, :dof] = q  # first, so that a failing step leaves its state for the replay
        try:
            code = int(prepare(work, table, t))
            if code == lay.OK:
                fill(q, t)
                code = int(task_feed_step(work, table, ints, rec, k, q, qdot, record, t))
        except CgaError as exc:
            raise SimulationError(k, k * dt, str(exc)) from exc
        times[k] += clock() - tic
        return code

    def finish(code: int, k: int, wall: float) -> LoopRun:
        cuts = np.cumsum([0, dof, dof, 16, 9, lay.REF_SIZE, 6, tl.DIAG_SIZE, int(form.offsets[-1])])
        Q, QD, POSE, PL, REF, E, DIAG, RES = (np.ascontiguousarray(rec[:, a:b])
                                              for a, b in itertools.pairwise(cuts))  # fmt: skip
        recs = (Q, QD, POSE.reshape(n, 4, 4), PL, REF, E, DIAG, RES)
        arrays, residuals = task_arrays(form, recs, times)
        return LoopRun(arrays, code, k, wall, residuals, path=PATH)

    return LoopForm(step, None, finish)
