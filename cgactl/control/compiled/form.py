"""The one compiled form of a controller (:class:`.task_form.StackForm`, the task-list engine):
a :class:`~cgactl.control.tasks.TaskController` over a :class:`~cgactl.SerialChain` packs its
stack; a :class:`~cgactl.control.TrackingController` whose law is a
:class:`~cgactl.control.TaskLaw` packs the law's task list as the law solves it
(:func:`cgactl.control.tasks.from_law.law_stack`, which says how it computes the law's
numbers). Anything else has none (the reason).

Two things the compiled law adds: its errors are the reported ones (no residuals, no null-space
dimension), and with a line in the first level that level's SVD starts cold (``S_COLD``: the
Plücker rows are dependent, rank 4 of 6, and a warm start's rotations amplify the round-off of
their zero singular values).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import cgactl.control.compiled.task_layout as tl
from cgactl.chain.serial_chain import SerialChain
from cgactl.control.compiled.task_form import StackForm, list_form, stack_form, task_list_form
from cgactl.control.controller import TrackingController
from cgactl.control.law import TaskLaw
from cgactl.control.tasks import TaskController
from cgactl.control.tasks.from_law import ORIENTATION, POSITION, law_stack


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
    """``form`` of :func:`law_stack` with the law's errors as the reported ones and a line's
    first level started cold (module docstring)."""
    numbers = form.stack
    if law.orientation_mode == "line" and law.combination in ("stacked", "orientation"):
        numbers = numbers.copy()
        numbers[tl.S_COLD] = 1.0
    return replace(form, stack=numbers, reports_tasks=False)


def controller_form(controller: Any) -> StackForm | str:
    """The compiled form of ``controller`` (module docstring), or why it has none (then the
    Python path runs)."""
    if type(controller) is TaskController:
        return stack_form(controller)
    if type(controller) is TrackingController:
        return law_form(controller)
    return f"{type(controller).__name__} has no compiled form"
