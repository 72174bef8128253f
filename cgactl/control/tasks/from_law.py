"""A :class:`~cgactl.control.TaskLaw` as its task list: what :meth:`TaskLaw.tasks` returns, the
:class:`TaskStack` that solves it as the law does (:func:`law_stack`, also the compiled form's
list) and :class:`LawSolver`, the law's :meth:`~cgactl.control.TaskLaw.solve`.

How the list computes the law's numbers: the law's gains, pseudo-inverse and h measure, the
damped null-space projector (``exact_null=False``), and the one of position and orientation
that the combination does not control evaluated as a monitor, so that e_p, e_o, V_p and V_o are
always the law's errors (a line's six for e_o). With ``error_path="numpy"`` the position
residual is the plain difference x' − x_ref (``PositionTask(plain=True)``), else eq. 29 in the
algebra. A line beside a position task counts only its two direction rows as independent
(``LineTask(direction_rows_only=True)``: the independent rows are ``[J_x; J_dir]``), its four
when it is alone.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.result import ChainKinematics
from cgactl.control.law import LAW_SOLVER, SolveInfo, Task, TaskLaw
from cgactl.control.references import ReferenceSample, check_sample
from cgactl.control.tasks.base import TaskInput, TaskValue, ToolSource
from cgactl.control.tasks.direction import DirectionTask
from cgactl.control.tasks.line import LineTask
from cgactl.control.tasks.position import PositionTask
from cgactl.control.tasks.stack import TaskStack

FloatArray = NDArray[np.float64]
#: The names of the law's two tasks.
POSITION, ORIENTATION = "position", "orientation"
#: The law's tasks read the kinematics and the reference sample, not q (nor the tool source).
_NO_Q = np.zeros(0)
_NO_SOURCE = ToolSource(None)


def _position(law: TaskLaw) -> PositionTask:
    return PositionTask(name=POSITION, gain=np.asarray(law.k1), plain=law.error_path == "numpy")


def _orientation(law: TaskLaw, priority: int = 0) -> Any:
    if law.orientation_mode == "direction":
        return DirectionTask(name=ORIENTATION, gain=np.asarray(law.k2), priority=priority)
    beside_position = law.combination in ("stacked", "priority")
    return LineTask(name=ORIENTATION, gain=np.asarray(law.k2), priority=priority,
                    direction_rows_only=beside_position)  # fmt: skip


def law_tasks(law: TaskLaw) -> list[Any]:
    """``PositionTask`` with k1, ``DirectionTask`` or ``LineTask`` with k2 following the
    reference (in the ``"priority"`` combination the orientation at priority 1), as chosen by
    the law's combination (module docstring)."""
    chosen = {"position": [_position(law)], "orientation": [_orientation(law)]}
    second = 1 if law.combination == "priority" else 0
    return chosen.get(law.combination, [_position(law), _orientation(law, second)])


def law_stack(law: TaskLaw) -> TaskStack:
    """The law's task list as a :class:`TaskStack` solved as the law solves it (module
    docstring); the task the combination leaves out is a monitor."""
    tasks = law_tasks(law)
    names = {task.name for task in tasks}
    other: list[Any] = []
    if POSITION not in names:
        other.append(_position(law))
    if ORIENTATION not in names:
        other.append(_orientation(law))
    return TaskStack(tasks, pinv=law.pinv_solver, h_measure=law.h_measure, monitors=other,
                     exact_null=False)  # fmt: skip


class LawSolver:
    """:meth:`TaskLaw.solve` and :meth:`TaskLaw.task`: the law's :func:`law_stack` evaluated
    by the tasks' own evaluations and solved by :meth:`TaskStack.solve`."""

    def __init__(self, law: TaskLaw) -> None:
        self.stack = stack = law_stack(law)
        self.tasks = (*stack.tasks, *stack.monitors)
        names = [task.name for task in self.tasks]
        self.position, self.orientation = names.index(POSITION), names.index(ORIENTATION)
        self.gains = (np.asarray(law.k1), np.asarray(law.k2))

    def values(self, kin: ChainKinematics, ref: ReferenceSample) -> list[TaskValue]:
        """Every task's and monitor's value at (kin, ref)."""
        check_sample(ref)
        state = TaskInput(_NO_Q, kin, ref, ref.t, _NO_SOURCE)
        return [task.evaluate(state) for task in self.tasks]

    def solve(self, kin: ChainKinematics, ref: ReferenceSample) -> tuple[FloatArray, SolveInfo]:
        """Joint velocities q̇ [rad/s] with the law's task record, damping α and measure h."""
        values = self.values(kin, ref)
        qdot, alpha, h, J, v, J_ind = self.stack.solve(values, kin)
        return qdot, SolveInfo(self.record(values, J, v, J_ind), alpha, h)

    def record(
        self, values: list[TaskValue], J: FloatArray, v: FloatArray, J_ind: FloatArray
    ) -> Task:
        """The :class:`Task` of the solved rows (J, v, J_ind) and both tasks' values (v_p and v_o
        are ``feed-forward − K e`` of both, whichever the combination solves)."""
        position, orientation = values[self.position], values[self.orientation]
        e_p, e_o = position.residual, orientation.residual
        k1, k2 = self.gains
        return Task(
            J=J, v=v, J_x=position.jacobian, v_p=position.feedforward - k1 * e_p,
            J_o=orientation.jacobian, v_o=orientation.feedforward - k2 * e_o, e_p=e_p, e_o=e_o,
            V_p=0.5 * float(e_p @ e_p), V_o=0.5 * float(e_o @ e_o), J_independent=J_ind,
        )  # fmt: skip


LAW_SOLVER.append(LawSolver)  # the hook of cgactl.control.law
