"""Compiled forms of task-list controllers: a :class:`~cgactl.control.tasks.TaskController` over
a :class:`~cgactl.SerialChain` whose :class:`~cgactl.control.tasks.TaskStack` holds only the
shipped task classes packs into rows of numbers (:mod:`.task_layout`); anything else (a plugin's
task, a subclass, another kinematics provider) has none, and :func:`stack_form` says why. Over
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
from cgactl.control.dls import DampedPinv, PlainPinv
from cgactl.control.tasks import (
    EQUALITY,
    AbovePlane,
    AxisInPlane,
    AxisOnLine,
    AxisTangentToSphere,
    AxisThroughPoint,
    DirectionTask,
    InsideSphere,
    LineTask,
    OutsideSphere,
    PointOnCircle,
    PointOnLine,
    PointOnPlane,
    PointOnSphere,
    PoseTask,
    PositionTask,
    PostureTask,
    TaskController,
    TaskStack,
)
from cgactl.entities.line import plucker_to_blades

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

CODES: dict[type, float] = {
    PositionTask: tl.POSITION, DirectionTask: tl.DIRECTION, LineTask: tl.LINE,
    PoseTask: tl.POSE, PostureTask: tl.POSTURE, PointOnPlane: tl.POINT_ON_PLANE,
    PointOnSphere: tl.POINT_ON_SPHERE, PointOnLine: tl.POINT_ON_LINE,
    PointOnCircle: tl.POINT_ON_CIRCLE, AxisThroughPoint: tl.AXIS_THROUGH_POINT,
    AxisOnLine: tl.AXIS_ON_LINE, AxisInPlane: tl.AXIS_IN_PLANE,
    OutsideSphere: tl.OUTSIDE_SPHERE, InsideSphere: tl.INSIDE_SPHERE,
    AbovePlane: tl.ABOVE_PLANE, AxisTangentToSphere: tl.AXIS_TANGENT_TO_SPHERE,
}  # fmt: skip


#: Tasks solved on exactly their independent rows (the Jacobian is those rows, or the look-at
#: task's basis puts them there): a first level of only these, unscaled, that is also the
#: measured set, gives the diagnostics' singular values from its own SVD.
SAME_ROWS = (tl.POSITION, tl.POSE, tl.POINT_ON_PLANE, tl.POINT_ON_SPHERE, tl.POINT_ON_CIRCLE,
             tl.AXIS_THROUGH_POINT, tl.AXIS_IN_PLANE, tl.AXIS_TANGENT_TO_SPHERE)  # fmt: skip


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

    def workspace(
        self,
    ) -> tuple[tuple[FloatArray, ...], tuple[FloatArray, ...], tuple[FloatArray, ...]]:
        """Fresh work arrays for this form (:func:`.task_layout.workspace`)."""
        return tl.workspace(self.dof, self.rows.shape[0], self.max_dim, self.solve_rows,
                            self.independent)  # fmt: skip

    def fed_workspace(self, n_tasks: int | None = None) -> tuple[Any, ...]:
        """Fresh work arrays for this form whose kinematics and task values are the flat
        buffers of a ``task_feed`` hook (:func:`.task_layout.fed_workspace`; ``n_tasks`` task
        rows, default every task and monitor): (mats, cubes, vecs, kinematics, values)."""
        n = self.rows.shape[0] if n_tasks is None else n_tasks
        return tl.fed_workspace(self.dof, n, self.max_dim, self.solve_rows, self.independent)


def _entity(row: FloatArray, slot: int, moving: Any) -> None:
    """A MovingEntity's coefficients, generator and velocity into the row."""
    row[slot : slot + 32] = moving.entity
    row[tl.T_GEN : tl.T_GEN + 32] = moving.generator
    row[tl.T_VEL : tl.T_VEL + 3] = moving.velocity
    row[tl.T_MOVING] = 1.0 if moving.moving else 0.0


def task_row(task: Any, size: int, dof: int, scaled: bool) -> FloatArray | str:
    """The row of one task, or why it has none."""
    code = CODES.get(type(task))
    if code is None:
        return f"task {task.name!r} ({type(task).__name__}) has no compiled form"
    row = np.zeros(size)
    dim = int(task.dim)
    # an inequality (a monitor here) carries its one row as its TaskValue's independent rows
    nind = int(task.independent_rows) if task.kind == EQUALITY else dim
    row[tl.T_CODE], row[tl.T_DIM], row[tl.T_NIND] = code, dim, nind
    row[tl.T_GAIN : tl.T_GAIN + dim] = task.gain
    if scaled and task.weight != 1.0:
        row[tl.T_SCALE], row[tl.T_ROOT] = 1.0, np.sqrt(task.weight)
    if code in (tl.POSITION, tl.POSE):
        row[tl.T_FOLLOW] = 1.0 if task.point is None else 0.0
        if task.point is not None:
            row[tl.T_POINT : tl.T_POINT + 3] = task.point
        row[tl.T_VEL : tl.T_VEL + 3] = task.velocity
        if code == tl.POSE:
            row[tl.T_ENT2 : tl.T_ENT2 + 32] = task.target_reverse
    elif code == tl.DIRECTION:
        row[tl.T_FOLLOW] = 1.0 if task.direction is None else 0.0
        if task.direction is not None:
            row[tl.T_POINT : tl.T_POINT + 3] = task.direction
    elif code == tl.POSTURE:
        if task.q_ref.shape != (dof,):
            return f"task {task.name!r}: q_ref has {task.dim} joints, the chain {dof}"
        row[tl.T_GAIN + dof : tl.T_GAIN + 2 * dof] = task.q_ref
    elif code == tl.POINT_ON_CIRCLE:
        _entity(row, tl.T_ENT, task.plane)
        _entity(row, tl.T_ENT2, task.sphere)
        row[tl.T_RADIUS], row[tl.T_RADIUS_SQ] = task.radius, task.radius_sq
    elif code == tl.AXIS_THROUGH_POINT:
        _entity(row, tl.T_ENT, task.entity)
    elif code != tl.LINE:  # a target entity: plane, sphere or line
        target = task.target
        _entity(row, tl.T_ENT, target.entity)
        if code in (tl.POINT_ON_SPHERE, tl.OUTSIDE_SPHERE, tl.INSIDE_SPHERE,
                    tl.AXIS_TANGENT_TO_SPHERE):  # fmt: skip
            row[tl.T_RADIUS], row[tl.T_RADIUS_SQ] = target.radius, target.radius_sq
        if code == tl.POINT_ON_LINE:
            row[tl.T_ACROSS : tl.T_ACROSS + 6] = np.asarray(task.across).ravel()
    return row


def _solve_rows(row: FloatArray) -> int:
    code = row[tl.T_CODE]
    return int(row[tl.T_NIND] if code == tl.AXIS_THROUGH_POINT else row[tl.T_DIM])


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
    codes = set(table[:, tl.T_CODE].tolist())
    if chain is not None:
        numbers[tl.S_POINT] = 1.0 if codes & set(tl.USES_POINT) else 0.0
        numbers[tl.S_LINE] = 1.0 if codes & set(tl.USES_LINE) else 0.0
    first = list(stack.levels[0])
    same = [i for i in first if table[i, tl.T_CODE] in SAME_ROWS and table[i, tl.T_SCALE] == 0.0]
    numbers[tl.S_REUSE] = 1.0 if first == list(stack.measured) == same else 0.0
    order = np.array([i for level in stack.levels for i in level], dtype=np.int64)
    starts = np.cumsum([0, *(len(level) for level in stack.levels)]).astype(np.int64)
    measured = np.array(stack.measured, dtype=np.int64)
    columns = np.cumsum([0, *(int(t.dim) for t in every)]).astype(np.int64)
    return StackForm(
        chain=np.zeros(0) if chain is None else chain, stack=numbers, rows=table, order=order,
        starts=starts, measured=measured, homes=np.zeros((2, 32)) if homes is None else homes,
        offsets=columns, names=tuple(t.name for t in every), dof=dof, max_dim=max_dim,
        solve_rows=sum(_solve_rows(table[i]) for i in order),
        independent=sum(int(table[i, tl.T_NIND]) for i in measured),
    )  # fmt: skip
