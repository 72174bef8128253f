"""``point_on_line`` task: the tool point on a line L = n Ie − e∞ ∧ m (unit n).

Residual (3 rows, 2 independent, [m]): the Euclidean part of ``X'·L`` = n × x' + m = n × (x' − p),
the perpendicular offset from the line (p any point on it; X'·L = 0 on the line); Jacobian
the Euclidean part of ``(dX'/dq_j)·L`` = n × J_x; feed-forward ``−(X'·L̇)`` = n × v for a line
translating at v (ṁ = v × n). Independent rows: the two across n.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl import kernels
from cgactl.control.law import tangent_basis
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.products import columns, stacked
from cgactl.control.tasks.targets import MovingEntity, line_entity, line_target, velocity_vector

FloatArray = NDArray[np.float64]
_ZERO3 = np.zeros(3)


class LineTarget:
    """A line (unit direction, moment [m]) moving at ``velocity`` [m/s], and its entity."""

    def __init__(self, entity: Any, point: Any, direction: Any, velocity: Any, what: str) -> None:
        self.direction, self.moment = line_target(entity, point, direction, what)
        self.velocity = velocity_vector(velocity, what)
        self.entity = MovingEntity(line_entity(self.direction, self.moment), self.velocity)


class PointOnLine(TaskBase):
    """Tool point on a line (see the module docstring). Give ``line`` (IPNS or OPNS) or
    ``point`` + ``direction``; ``across``: the ``(2, 3)`` orthonormal rows across its direction."""

    type: ClassVar[str] = "point_on_line"
    dim = 3
    independent_rows = 2

    def __init__(
        self,
        line: Any = None,
        *,
        point: ArrayLike | None = None,
        direction: ArrayLike | None = None,
        velocity: ArrayLike | None = None,
        name: str | None = None,
        gain: ArrayLike = 1.0,
        weight: float = 1.0,
        priority: int = 0,
    ) -> None:
        super().__init__(name=name, gain=gain, weight=weight, priority=priority)
        self.target = LineTarget(line, point, direction, velocity, f"task {self.name!r}")
        self.across = tangent_basis(self.target.direction).T

    def evaluate(self, state: TaskInput) -> TaskValue:
        X, dX = state.tool_point()
        L, L_rate = self.target.entity.at(state.t)
        values = columns("inner", stacked(X, dX), L)[1:4]
        J = values[:, 1:]
        rate = -kernels.inner(X, L_rate)[1:4] if self.target.entity.moving else _ZERO3
        return TaskValue(values[:, 0], J, rate, self.across @ J)
