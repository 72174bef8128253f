"""Compiled forms of task-list controllers: a :class:`~cgactl.control.tasks.TaskController` over
a :class:`~cgactl.SerialChain` whose :class:`~cgactl.control.tasks.TaskStack` holds only the
task types with a registered kernel packs into rows of numbers (:mod:`.task_layout`), each by
its record's packer (:mod:`cgactl.control.tasks.kernel`); anything else (a task without a
kernel, a subclass, another kinematics provider) has none, and :func:`stack_form` says why. Over
a provider that evaluates the tasks itself (a kinematics feed, :mod:`.task_feed`) the rows give
the solve its numbers (:func:`list_form`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.task_layout as tl
from cgactl.chain.serial_chain import SerialChain
from cgactl.conformal import up_coefficients
from cgactl.control.compiled.task_eval import dispatched
from cgactl.control.compiled.work_views import Workspace, buffer_workspace
from cgactl.control.dls import DampedPinv, PlainPinv
from cgactl.control.tasks import EQUALITY, TaskController, TaskStack
from cgactl.control.tasks.kernel import kernel_of
from cgactl.entities.line import plucker_to_blades

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class StackForm:
    """What the compiled task-list step needs (arguments of :func:`.stack_step.stack_step`):
    the packed chain, the stack's numbers, one row per task then monitor, the levels (``order``
    split at ``starts``), the measured tasks, the tool point and line in the tip frame
    (``homes`` (2, 32)), each task's residual columns ``offsets`` and its ``names``;
    ``reports_tasks`` False for a ``TaskLaw``'s list (:mod:`.form`: its outputs are the law's,
    e_o the residual of task ``S_EO``, no residuals or null-space dimension)."""

    chain: FloatArray
    stack: FloatArray
    rows: FloatArray
    order: IntArray
    starts: IntArray
    measured: IntArray
    homes: FloatArray
    offsets: IntArray
    names: tuple[str, ...]
    dof: int
    max_dim: int
    solve_rows: int
    independent: int
    reports_tasks: bool = True

    def workspace(self, extras: tuple[int, ...] = (), n_tasks: int | None = None) -> Workspace:
        """Fresh work arrays for this form in one buffer (:func:`.work_views.buffer_workspace`;
        ``extras`` zeroed vectors of those sizes after them; ``n_tasks`` task rows, default
        every task and monitor). Its ``kinematics`` and ``values`` runs are the flat buffers a
        provider's ``task_feed`` hook writes (:mod:`.task_feed`)."""
        n = self.rows.shape[0] if n_tasks is None else n_tasks
        return buffer_workspace(self.dof, n, self.max_dim, self.solve_rows, self.independent,
                                extras)  # fmt: skip


def task_row(task: Any, size: int, dof: int, scaled: bool) -> FloatArray | str:
    """The row of one task (the header, then its record's packer), or why it has none."""
    record = kernel_of(task)
    if isinstance(record, str):
        return record
    why = dispatched(record)
    if why is not None:
        return f"task {task.name!r} ({type(task).__name__}) has no compiled form: {why}"
    row = np.zeros(size)
    dim = int(task.dim)
    # an inequality (a monitor here) carries its one row as its TaskValue's independent rows
    nind = int(task.independent_rows) if task.kind == EQUALITY else dim
    row[tl.T_CODE], row[tl.T_DIM], row[tl.T_NIND] = record.code, dim, nind
    row[tl.T_READS_POINT] = 1.0 if record.reads_point else 0.0
    row[tl.T_READS_LINE] = 1.0 if record.reads_line else 0.0
    row[tl.T_BASIS] = 1.0 if record.basis else 0.0
    row[tl.T_GAIN : tl.T_GAIN + dim] = task.gain
    if scaled and task.weight != 1.0:
        row[tl.T_SCALE], row[tl.T_ROOT] = 1.0, np.sqrt(task.weight)
    problem = record.pack(task, row, dof)
    return row if problem is None else problem


def solve_rows(row: FloatArray) -> int:
    """Rows a task contributes to its level's solve: its independent rows when it is solved in
    its basis, else its residual rows."""
    return int(row[tl.T_NIND] if row[tl.T_BASIS] == 1.0 else row[tl.T_DIM])


def _same_rows(task: Any) -> bool:
    record = kernel_of(task)
    return not isinstance(record, str) and record.same_rows


def stack_form(controller: Any) -> StackForm | str:
    """The compiled form of a task-list ``controller`` over a SerialChain, or why it has none."""
    if type(controller) is not TaskController:
        return f"{type(controller).__name__} is not a TaskController"
    return task_list_form(controller.kinematics, controller.law, controller.offsets)


def task_list_form(
    chain: Any, stack: Any, offsets: tuple[int, int], *, pinv_solved: bool = True
) -> StackForm | str:
    """The compiled form of a :class:`TaskStack` over ``chain`` (``offsets``: the tasks whose
    residuals are e_p and e_o, or -1), or why it has none. A stack solved otherwise than by
    its pseudo-inverse (``pinv_solved`` False: a QP) does not need a compiled pseudo-inverse."""
    if type(chain) is not SerialChain:
        return f"its kinematics {type(chain).__name__} is not a SerialChain"
    homes = np.stack([
        up_coefficients(np.asarray(chain.ee_point, dtype=np.float64)),
        np.asarray(plucker_to_blades(chain.ee_line), dtype=np.float64),
    ])  # fmt: skip
    return list_form(
        stack, offsets, int(chain.dof), np.ascontiguousarray(chain.packed), homes,
        pinv_solved=pinv_solved,
    )  # fmt: skip


def list_form(
    stack: Any, offsets: tuple[int, int], dof: int, chain: FloatArray | None = None,
    homes: FloatArray | None = None, *, pinv_solved: bool = True,
) -> StackForm | str:  # fmt: skip
    """The compiled form of a task list ``stack`` and its solve on a chain of ``dof`` joints
    (``offsets``: the tasks whose residuals are e_p and e_o, or -1), or why it has none;
    without ``chain`` (a kinematics feed: the provider evaluates the tasks) the form has no
    chain and carries no tool entities. A stack solved otherwise than by its pseudo-inverse
    (``pinv_solved`` False: a QP) does not need a compiled pseudo-inverse."""
    if type(stack) is not TaskStack:
        return f"its law {type(stack).__name__} is not a TaskStack"
    pinv = stack.pinv
    if pinv_solved and type(pinv) not in (DampedPinv, PlainPinv):
        return f"its pseudo-inverse {type(pinv).__name__} has no compiled form"
    every = (*stack.tasks, *stack.monitors)
    max_dim = max(max(int(t.dim) for t in every), dof)
    rows = []
    for task in every:
        row = task_row(task, tl.row_size(max_dim), dof, stack.weighted)
        if isinstance(row, str):
            return row
        rows.append(row)
    table = np.ascontiguousarray(np.array(rows))
    numbers = np.zeros(tl.STACK_SIZE)
    if type(pinv) is DampedPinv:
        numbers[tl.S_PINV], numbers[tl.S_ALPHA0], numbers[tl.S_HS] = 1.0, pinv.alpha0, pinv.h_s
        numbers[tl.S_SCHED] = 0.0 if pinv.schedule == "linear" else 1.0
    numbers[tl.S_RTOL] = pinv.rtol
    numbers[tl.S_HMEAS] = 0.0 if stack.h_measure == "position" else 1.0
    numbers[tl.S_EXACT] = 1.0 if stack.exact_null else 0.0
    numbers[tl.S_EP], numbers[tl.S_EO] = offsets
    if chain is not None:
        numbers[tl.S_POINT] = float(table[:, tl.T_READS_POINT].max())
        numbers[tl.S_LINE] = float(table[:, tl.T_READS_LINE].max())
    first = list(stack.levels[0])
    same = [i for i, task in enumerate(every)
            if i in first and _same_rows(task) and table[i, tl.T_SCALE] == 0.0]  # fmt: skip
    numbers[tl.S_REUSE] = 1.0 if first == list(stack.measured) == same else 0.0
    order = np.array([i for level in stack.levels for i in level], dtype=np.int64)
    starts = np.cumsum([0, *(len(level) for level in stack.levels)]).astype(np.int64)
    measured = np.array(stack.measured, dtype=np.int64)
    columns = np.cumsum([0, *(int(t.dim) for t in every)]).astype(np.int64)
    return StackForm(
        chain=np.zeros(0) if chain is None else chain, stack=numbers, rows=table, order=order,
        starts=starts, measured=measured, homes=np.zeros((2, 32)) if homes is None else homes,
        offsets=columns, names=tuple(t.name for t in every), dof=dof, max_dim=max_dim,
        solve_rows=sum(solve_rows(table[i]) for i in order),
        independent=sum(int(table[i, tl.T_NIND]) for i in measured),
    )  # fmt: skip
