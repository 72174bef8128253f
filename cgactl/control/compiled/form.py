"""The one compiled form of a controller (:class:`.task_form.StackForm`, the task-list engine):
a :class:`~cgactl.control.tasks.TaskController` over a :class:`~cgactl.SerialChain` packs its
stack; a :class:`~cgactl.control.TrackingController` whose law is a
:class:`~cgactl.control.TaskLaw` packs :func:`law_stack`, the law's task list
(:meth:`TaskLaw.tasks`) solved as the law solves it. Anything else has none (the reason).

What makes the task list compute the law's numbers (:mod:`cgactl.control.law` is the readable
reference): the law's gains, pseudo-inverse and h measure, the damped null-space projector
(``exact_null=False``), and the one of position and orientation that the combination does not
control evaluated as a monitor, so that e_p, e_o, V_p and V_o are always the law's errors (a
line's six for e_o). The law's independent rows (h of ``h_measure="task"``, σ_min, condition)
take a line's two direction rows when the position is also controlled (``[J_x; J_dir]``, as
:meth:`TaskLaw.task`), its four rows when it is alone. With ``error_path="numpy"`` the position
residual is x' − x_ref (the task row's ``T_PLAIN``), else eq. 29 in the algebra. With a line
in the first level, its SVD starts cold (``S_COLD``: the rows are dependent).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

import cgactl.control.compiled.task_layout as tl
from cgactl.chain.serial_chain import SerialChain
from cgactl.control.compiled.task_form import StackForm, list_form, stack_form, task_list_form
from cgactl.control.controller import TrackingController
from cgactl.control.law import TaskLaw
from cgactl.control.tasks import DirectionTask, LineTask, PositionTask, TaskController, TaskStack

#: The names of the law's two tasks (:func:`cgactl.control.tasks.from_law.law_tasks`).
POSITION, ORIENTATION = "position", "orientation"


def law_stack(law: TaskLaw) -> TaskStack:
    """The law's task list as a :class:`TaskStack` solved as the law solves it (module
    docstring); the task the combination leaves out is a monitor."""
    tasks = law.tasks()
    names = {task.name for task in tasks}
    other: list[Any] = []
    if POSITION not in names:
        other.append(PositionTask(name=POSITION, gain=np.asarray(law.k1)))
    if ORIENTATION not in names:
        kind = DirectionTask if law.orientation_mode == "direction" else LineTask
        other.append(kind(name=ORIENTATION, gain=np.asarray(law.k2)))
    return TaskStack(tasks, pinv=law.pinv_solver, h_measure=law.h_measure, monitors=other,
                     exact_null=False)  # fmt: skip


def law_form(controller: Any) -> StackForm | str:
    """The compiled form of a ``TrackingController`` with a ``TaskLaw`` over a SerialChain, or
    why it has none."""
    law = controller.law
    if type(law) is not TaskLaw:
        return f"its law {type(law).__name__} is not a TaskLaw"
    if type(controller.kinematics) is not SerialChain:
        return f"its kinematics {type(controller.kinematics).__name__} is not a SerialChain"
    return law_list_form(law, controller.kinematics)


def law_list_form(law: TaskLaw, chain: Any = None, dof: int = 0) -> StackForm | str:
    """The compiled form of the law's task list over a SerialChain ``chain``, or without one
    (``dof`` joints: a kinematics feed), or why it has none."""
    stack = law_stack(law)
    names = [task.name for task in (*stack.tasks, *stack.monitors)]
    offsets = (names.index(POSITION), names.index(ORIENTATION))
    form = (
        list_form(stack, offsets, dof) if chain is None else task_list_form(chain, stack, offsets)
    )
    if isinstance(form, str):
        return form
    return law_rows(form, law)


def law_rows(form: StackForm, law: TaskLaw) -> StackForm:
    """``form`` of :func:`law_stack` with the law's position error and independent rows (module
    docstring) and its errors as the reported ones (no residuals, no null-space dimension)."""
    rows = form.rows.copy()
    orientation = int(form.stack[tl.S_EO])
    if law.error_path == "numpy":  # x' − x_ref, not eq. 29 (the law's numpy error path)
        rows[int(form.stack[tl.S_EP]), tl.T_PLAIN] = 1.0
    if law.orientation_mode == "line" and law.combination in ("stacked", "priority"):
        rows[orientation, tl.T_NIND] = 2.0  # [J_x; J_dir]
    independent = sum(int(rows[i, tl.T_NIND]) for i in form.measured)
    numbers = form.stack.copy()
    if law.orientation_mode == "line" and law.combination in ("stacked", "orientation"):
        # the Plücker rows are dependent (rank 4 of 6): the first level's Jacobi starts cold,
        # as a warm start's rotations amplify the round-off of their zero singular values
        numbers[tl.S_COLD] = 1.0
    return replace(form, stack=numbers, rows=np.ascontiguousarray(rows), independent=independent,
                   reports_tasks=False)  # fmt: skip


def controller_form(controller: Any) -> StackForm | str:
    """The compiled form of ``controller`` (module docstring), or why it has none (then the
    Python path runs)."""
    if type(controller) is TaskController:
        return stack_form(controller)
    if type(controller) is TrackingController:
        return law_form(controller)
    return f"{type(controller).__name__} has no compiled form"
