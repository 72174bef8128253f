"""``axis_tangent_to_sphere`` task: the tool axis L' touches a sphere s = up(c) − ½ρ² e∞ (a tool
run along a ball).

Residual (1 row, 1 independent, [m]): ``d − ρ`` with d = |w| the distance from the centre c to
the tool axis, w the Euclidean part of ``s·L'`` = n' × c + m' = n' × (c − c') (c' any point on
the axis; e∞·L' = 0, so s·L' = up(c)·L', the look-at task's product on the sphere itself).
Jacobian ``(w·W_j)/d`` with W_j the Euclidean part of ``s·(dL'/dq_j)``; feed-forward
``−(w·(ṡ·L'))/d`` for a sphere translating at v (= −(w·(n' × v))/d).

Line through the centre (d = 0): the gradient of d is undefined there (every unit vector
across n' gives a subgradient), and within rounding of it the direction w/d is noise, so the
task raises :class:`~cgactl.errors.DegenerateGeometryError` for d ≤ ``THROUGH_CENTRE_TOL``
rather than pick one; the compiled step fails on the same test and its Python replay raises.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl import kernels
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.point_on_sphere import SphereTarget
from cgactl.control.tasks.products import columns, stacked
from cgactl.errors import DegenerateGeometryError

FloatArray = NDArray[np.float64]
#: [m] a distance from the centre to the tool axis at or below which the axis passes through it.
THROUGH_CENTRE_TOL = 1e-9
THROUGH_CENTRE = "the tool axis passes through the sphere's centre (the gradient is undefined)"


class AxisTangentToSphere(TaskBase):
    """Tool axis tangent to a sphere (see the module docstring). Give ``sphere`` (IPNS or
    OPNS) or ``centre`` [m] + ``radius`` (> 0) [m]."""

    type: ClassVar[str] = "axis_tangent_to_sphere"
    dim = 1
    independent_rows = 1

    def __init__(
        self,
        sphere: Any = None,
        *,
        centre: ArrayLike | None = None,
        radius: float | None = None,
        velocity: ArrayLike | None = None,
        name: str | None = None,
        gain: ArrayLike = 1.0,
        weight: float = 1.0,
        priority: int = 0,
    ) -> None:
        super().__init__(name=name, gain=gain, weight=weight, priority=priority)
        self.target = SphereTarget(sphere, centre, radius, velocity, f"task {self.name!r}")

    def evaluate(self, state: TaskInput) -> TaskValue:
        L, dL = state.tool_line()
        s, s_rate = self.target.entity.at(state.t)
        values = columns("inner", stacked(L, dL), s, tool_left=False)[1:4]
        w = values[:, 0]
        d = math.sqrt(float(w @ w))
        if not d > THROUGH_CENTRE_TOL:
            raise DegenerateGeometryError(self.target.what, THROUGH_CENTRE)
        J = (w @ values[:, 1:])[None, :] / d
        rate = np.zeros(1)
        if self.target.entity.moving:
            rate[0] = -float(w @ kernels.inner(s_rate, L)[1:4]) / d
        return TaskValue(np.array([d - self.target.radius]), J, rate, J)
