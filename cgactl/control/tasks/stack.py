"""The combiner: a list of tasks solved as a weighted stack or a strict priority hierarchy.

Each equality task i contributes rows ``√w_i J_i q̇ = √w_i (f_i − K_i e_i)`` (gain K_i [1/s],
weight w_i, feed-forward f_i). Tasks of equal ``priority`` are stacked into one level; levels
are solved from priority 0 down by null-space projection (any number of levels):

    q̇_1 = J_1⁺ v_1,                                     N_1 = I − J_1⁺ J_1,
    q̇_k = q̇_{k−1} + (J_k N_{k−1})⁺ (v_k − J_k q̇_{k−1}),  N_k = N_{k−1} − (J_k N_{k−1})⁺ J_k N_{k−1}

with the pseudo-inverse of :mod:`cgactl.control.dls` (the damped one measures h once, on J_x or
on the independent task rows, and damps every level with the same α). With one level this is
the weighted least-squares stack ``q̇ = J⁺ v``. :class:`~cgactl.control.TaskLaw` solves the
paper's position + orientation pair with the same routine
(:func:`cgactl.control.hierarchy.solve_levels`).

Inequalities are constraints of the QP methods (``baselines.qp_tasks``); a stack that holds one
can only be solved there. ``monitors`` are tasks evaluated and recorded, not controlled (an
obstacle a DLS method does not know about).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.result import ChainKinematics
from cgactl.control.dls import DampedPinv, Pinv, PlainPinv, make_pinv
from cgactl.control.hierarchy import solve_levels
from cgactl.control.tasks.base import EQUALITY, INEQUALITY, ControlTask, TaskValue
from cgactl.errors import InvalidInputError, UnknownNameError

FloatArray = NDArray[np.float64]
H_MEASURES = ("position", "task")


class TaskStack:
    """Tasks with gains, weights and priorities, and how they are solved (module docstring).

    Args:
        tasks: the controlled tasks (equalities; inequalities only for the QP methods).
        pinv: :class:`DampedPinv` (default), :class:`PlainPinv` or ``"plain"``/``"dls"``.
        h_measure: ``"position"`` (h of J_x, the tool point's Jacobian) or ``"task"`` (of the
            independent rows of every controlled equality task but the posture tasks).
        monitors: tasks evaluated and recorded each step but not controlled.
        exact_null: null-space projectors from the Moore–Penrose inverses while each level is
            damped (default; see :mod:`cgactl.control.hierarchy`), or False for the damped
            projector :class:`~cgactl.control.TaskLaw` uses.

    Attributes: ``tasks``, ``monitors``, ``equalities``, ``inequalities`` (tuples of tasks),
    ``levels`` (tuple of tuples of indices into ``tasks``, highest priority first), ``pinv``,
    ``h_measure``, ``measured`` (indices of the tasks whose independent rows give h, σ_min and
    the condition number), ``weighted`` (whether any equality's weight differs from 1).
    """

    def __init__(
        self,
        tasks: Sequence[ControlTask],
        *,
        pinv: Pinv | str = "dls",
        h_measure: str = "position",
        monitors: Sequence[ControlTask] = (),
        exact_null: bool = True,
    ) -> None:
        if h_measure not in H_MEASURES:
            raise UnknownNameError("h measure", str(h_measure), list(H_MEASURES))
        self.tasks = tuple(tasks)
        self.monitors = tuple(monitors)
        for task in (*self.tasks, *self.monitors):
            if getattr(task, "kind", None) not in (EQUALITY, INEQUALITY):
                raise InvalidInputError(
                    f"{task!r} is not a task of cgactl.control.tasks (no equality/inequality kind)"
                )
        names = [t.name for t in (*self.tasks, *self.monitors)]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise InvalidInputError(f"task names must be unique; repeated: {duplicates}")
        self.equalities = tuple(t for t in self.tasks if t.kind == EQUALITY)
        self.inequalities = tuple(t for t in self.tasks if t.kind == INEQUALITY)
        if not self.equalities:
            raise InvalidInputError("a task stack needs at least one equality task")
        priorities = sorted({t.priority for t in self.equalities})
        self.levels = tuple(
            tuple(i for i, t in enumerate(self.tasks) if t.kind == EQUALITY and t.priority == p)
            for p in priorities
        )
        self.pinv: Pinv = make_pinv(pinv)
        self.h_measure = h_measure
        self.exact_null = exact_null
        self.measured = tuple(
            i for i, t in enumerate(self.tasks) if t.kind == EQUALITY and t.type != "posture"
        )
        self.weighted = any(t.weight != 1.0 for t in self.equalities)

    @property
    def pinv_solver(self) -> DampedPinv | PlainPinv:
        """The pseudo-inverse object in use."""
        return self.pinv

    def level_rows(
        self, values: Sequence[TaskValue], level: Sequence[int]
    ) -> tuple[FloatArray, FloatArray]:
        """``(J, v)`` of one level: its tasks' rows stacked, each scaled by √weight."""
        tasks = self.tasks
        if len(level) == 1:
            i = level[0]
            return self._rows(tasks[i], values[i])
        rows = [self._rows(tasks[i], values[i]) for i in level]
        return np.vstack([J for J, _ in rows]), np.concatenate([v for _, v in rows])

    def _rows(self, task: ControlTask, value: TaskValue) -> tuple[FloatArray, FloatArray]:
        v = value.feedforward - task.gain * value.residual
        J = value.jacobian
        if value.basis is not None:  # solved on its independent rows (see TaskValue)
            J, v = value.independent, value.basis @ v
        if self.weighted and task.weight != 1.0:
            root = np.sqrt(task.weight)
            return root * J, root * v
        return J, v

    def independent_rows(self, values: Sequence[TaskValue]) -> FloatArray:
        """The independent rows of every controlled equality task but posture, stacked (the
        matrix of h for ``h_measure="task"``, of σ_min and of the null-space dimension)."""
        rows = [values[i].independent for i in self.measured]
        if not rows:
            return np.zeros((0, values[0].jacobian.shape[1]))
        return rows[0] if len(rows) == 1 else np.vstack(rows)

    def solve(
        self, values: Sequence[TaskValue], kin: ChainKinematics
    ) -> tuple[FloatArray, float, float, FloatArray, FloatArray, FloatArray]:
        """``(q̇, α, h, J, v, J_independent)`` for the tasks' values (in ``tasks`` order; values
        after them, the monitors', are not read); J and v are every level's rows stacked,
        highest priority first."""
        if self.inequalities:
            names = [t.name for t in self.inequalities]
            raise InvalidInputError(
                f"inequality tasks {names} need a QP method (kind = 'qp'); a pseudo-inverse "
                "controller cannot keep them"
            )
        levels = [self.level_rows(values, level) for level in self.levels]
        J_ind = self.independent_rows(values)
        measure = kin.J_x if self.h_measure == "position" else J_ind
        qdot, alpha, h = solve_levels(levels, self.pinv, measure, self.exact_null)
        if len(levels) == 1:
            J, v = levels[0]
        else:
            J = np.vstack([J for J, _ in levels])
            v = np.concatenate([v for _, v in levels])
        return qdot, alpha, h, J, v, J_ind

    def __repr__(self) -> str:
        names = ", ".join(f"{t.name}:{t.type}@{t.priority}" for t in self.tasks)
        return f"TaskStack([{names}], h_measure={self.h_measure!r})"
