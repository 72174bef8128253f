"""A tracking controller over a task list: :class:`TaskController` (the ``cga`` and
``pinocchio`` methods of task studies).

Each step evaluates every task (and monitor) on the kinematics provider, solves the
:class:`~cgactl.control.tasks.TaskStack` and reports the usual :class:`ControlOutput` plus each
task's residual and the null-space dimension dof − rank. How a task is evaluated depends on the
provider: one with an ``evaluate_task(task, state)`` hook (``PinocchioKinematics``: the
Euclidean twins) answers itself; otherwise the task's own CGA evaluation runs on the tool
entities the provider carries (:class:`~cgactl.control.tasks.base.ToolSource`).

For a task list, ``ControlOutput.e_p`` and ``e_o`` (and V_p, V_o) are the tool's offsets
x' − x_ref and n' − n_ref from the reference sample the step saw, whatever the tasks are.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.chain.result import ChainKinematics
from cgactl.control.controller import (
    ControlOutput,
    KinematicsProvider,
    TrackingController,
    check_kinematics,
    control_output,
)
from cgactl.control.law import SolveInfo, Task
from cgactl.control.references import ReferenceSample, check_sample
from cgactl.control.tasks.base import ControlTask, TaskInput, TaskValue, ToolSource
from cgactl.control.tasks.stack import TaskStack
from cgactl.errors import InvalidInputError

FloatArray = NDArray[np.float64]
Evaluator = Callable[[ControlTask, TaskInput], TaskValue]
_new = object.__new__


@dataclass(frozen=True)
class TaskSolveInfo(SolveInfo):
    """:class:`SolveInfo` of a task list, with every task's and monitor's value."""

    values: Sequence[TaskValue] = field(default_factory=tuple)


def evaluate_with(provider: Any) -> tuple[Evaluator | None, ToolSource]:
    """The provider's ``evaluate_task`` hook (or None: the tasks' CGA path) and its tool source."""
    hook = getattr(provider, "evaluate_task", None)
    return (hook if callable(hook) else None), ToolSource(provider)


def evaluate_tasks(
    tasks: Sequence[ControlTask],
    hook: Evaluator | None,
    source: ToolSource,
    q: FloatArray,
    kin: ChainKinematics,
    ref: ReferenceSample | None,
) -> list[TaskValue]:
    """Every task's :class:`TaskValue` at (q, kin, ref) (module docstring for who evaluates)."""
    state = TaskInput(q, kin, ref, 0.0 if ref is None else float(ref.t), source)
    if hook is None:
        return [task.evaluate(state) for task in tasks]
    return [hook(task, state) for task in tasks]


def diagnostic_task(
    kin: ChainKinematics,
    ref: ReferenceSample,
    J: FloatArray,
    v: FloatArray,
    J_ind: FloatArray,
    e_p: FloatArray | None = None,
    e_o: FloatArray | None = None,
) -> Task:
    """The :class:`~cgactl.control.Task` record of a task-list step (module docstring); e_p and
    e_o are computed unless a task that follows the reference already gave them."""
    if e_p is None:
        e_p = kin.position - ref.position
    if e_o is None:
        e_o = kin.direction - ref.direction
    # the frozen dataclass filled without its __init__ (which costs more than the rest of the
    # record, ~4 µs a step); every field is set here
    task = _new(Task)
    task.__dict__.update(
        J=J, v=v, J_x=kin.J_x, v_p=ref.velocity, J_o=kin.J_L[:3], v_o=ref.direction_rate,
        e_p=e_p, e_o=e_o, V_p=0.5 * float(e_p @ e_p), V_o=0.5 * float(e_o @ e_o),
        J_independent=J_ind,
    )  # fmt: skip
    return task


def solve_info(task: Task, alpha: float, h: float, values: Sequence[TaskValue]) -> TaskSolveInfo:
    """A :class:`TaskSolveInfo` (filled without the frozen dataclass's __init__)."""
    info = _new(TaskSolveInfo)
    info.__dict__.update(task=task, alpha=alpha, h=h, values=values)
    return info


def reference_offsets(tasks: Sequence[ControlTask]) -> tuple[int, int]:
    """Indices of the first position and direction tasks that follow the reference (their
    residuals are x' − x_ref and n' − n_ref), or -1."""
    found = [-1, -1]
    for i, task in enumerate(tasks):
        slot = {"position": 0, "direction": 1}.get(task.type)
        if slot is not None and found[slot] < 0 and getattr(task, "follows_reference", False):
            found[slot] = i
    return found[0], found[1]


class TaskController(TrackingController):
    """``TaskController(kinematics, stack, name)``: a :class:`TrackingController` whose law is
    a :class:`TaskStack` of equality tasks (inequalities need ``baselines.qp_tasks``).

    Attributes: ``evaluation_hook`` (the provider's ``evaluate_task``, or None: the tasks' CGA
    path), ``offsets`` (indices of the tasks whose residuals are e_p and e_o, or -1)."""

    law: TaskStack  # type: ignore[assignment]

    def __init__(self, kinematics: KinematicsProvider, law: TaskStack, name: str = "cga") -> None:
        if not isinstance(law, TaskStack):
            raise InvalidInputError(f"law must be a TaskStack, got {type(law).__name__}")
        if law.inequalities:
            names = [t.name for t in law.inequalities]
            raise InvalidInputError(
                f"inequality tasks {names} need a QP method (kind = 'qp'); a pseudo-inverse "
                "controller cannot keep them (list them as monitors to record them)"
            )
        super().__init__(kinematics, law, name)  # type: ignore[arg-type]
        self.evaluation_hook, self._source = evaluate_with(kinematics)
        self._all = (*law.tasks, *law.monitors)
        self._count = len(law.tasks)
        self._names = tuple(task.name for task in self._all)
        self.offsets = reference_offsets(self._all)

    def __repr__(self) -> str:
        return f"TaskController(name={self.name!r}, dof={self.dof}, law={self.law!r})"

    def velocity(
        self, q: FloatArray, ref: ReferenceSample
    ) -> tuple[FloatArray, ChainKinematics, SolveInfo]:
        """q̇ [rad/s] (no diagnostics): the continuous-time law for integrators."""
        check_sample(ref)
        kin = self.kinematics.kinematics(q)
        check_kinematics(kin)
        state = TaskInput(q, kin, ref, ref.t, self._source)
        hook = self.evaluation_hook
        if hook is None:
            values = [task.evaluate(state) for task in self._all]
        else:
            values = [hook(task, state) for task in self._all]
        # the law reads its tasks' values by index: the monitors after them are not solved
        qdot, alpha, h, J, v, J_ind = self.law.solve(values, kin)
        p, o = self.offsets
        e_p = None if p < 0 else values[p].residual
        e_o = None if o < 0 else values[o].residual
        task = diagnostic_task(kin, ref, J, v, J_ind, e_p, e_o)
        return qdot, kin, solve_info(task, alpha, h, values)

    def python_step(self, t: float, q: ArrayLike, ref: ReferenceSample) -> ControlOutput:
        """:meth:`step` (the task list at time t [s], configuration q [rad] and reference
        sample) through the Python objects: the readable reference path."""
        return task_step(self, self._names, t, q, ref)


def task_step(
    controller: Any, names: Sequence[str], t: float, q: ArrayLike, ref: ReferenceSample
) -> ControlOutput:
    """One step of a task-list controller (its ``check_q``, ``velocity`` and ``law``): the
    :class:`ControlOutput` with every task's (``names``) residual and the null-space dimension."""
    q_arr = controller.check_q(q)
    start = time.perf_counter()
    qdot, kin, info = controller.velocity(q_arr, ref)
    elapsed = time.perf_counter() - start
    residuals = dict(zip(names, [value.residual for value in info.values], strict=True))
    return control_output(
        t, qdot, kin, info, controller.law.h_measure, elapsed, residuals=residuals, nullspace=True
    )
