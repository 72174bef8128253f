"""``point_on_circle`` task: the tool point on a circle z (IPNS bivector, z ∝ s_z ∧ π_z).

The circle's carrier plane π_z and its sphere s_z (centred in that plane) are read from z in
the algebra (:func:`~cgactl.control.tasks.targets.circle_parts`). Residual (2 rows, 2
independent, [m]): ``(X'·π_z, sqrt(ρ² − 2 X'·s_z) − ρ)`` = (height n·(x' − c) above the
carrier plane, |x' − c| − ρ); both vanish exactly on the circle. Jacobian: the same products on
the columns of dX'/dq (the second divided by −r, r = |x' − c|); feed-forward for a circle
translating at v: ``(−X'·π̇_z, (X'·ṡ_z)/r)`` = (n·v, (x' − c)·v/r).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.task_layout as tl
import cgactl.control.compiled.task_parts as tp
from cgactl import kernels
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.products import columns, stacked
from cgactl.control.tasks.schema import CENTRE, NORMAL, RADIUS, TaskKind, shipped_kind, target_args
from cgactl.control.tasks.targets import (
    MovingEntity,
    circle_entity,
    circle_parts,
    circle_target,
    velocity_vector,
)
from cgactl.errors import DegenerateGeometryError

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]


class PointOnCircle(TaskBase):
    """Tool point on a circle (see the module docstring). Give ``circle`` (IPNS or OPNS, e.g.
    :func:`cgactl.circle_through`) or ``centre`` + ``normal`` + ``radius`` (> 0)."""

    type: ClassVar[str] = "point_on_circle"
    dim = 2
    independent_rows = 2

    def __init__(
        self,
        circle: Any = None,
        *,
        centre: ArrayLike | None = None,
        normal: ArrayLike | None = None,
        radius: float | None = None,
        velocity: ArrayLike | None = None,
        name: str | None = None,
        gain: ArrayLike = 1.0,
        weight: float = 1.0,
        priority: int = 0,
    ) -> None:
        super().__init__(name=name, gain=gain, weight=weight, priority=priority)
        self.what = f"task {self.name!r}"
        self.centre, self.normal, self.radius = circle_target(
            circle, centre, normal, radius, self.what
        )
        self.velocity = velocity_vector(velocity, self.what)
        self.circle = circle_entity(self.centre, self.normal, self.radius)
        plane, sphere = circle_parts(self.circle)
        self.plane = MovingEntity(plane, self.velocity)
        self.sphere = MovingEntity(sphere, self.velocity)
        self.radius_sq = float((sphere * sphere).coefficients[0])

    def evaluate(self, state: TaskInput) -> TaskValue:
        X, dX = state.tool_point()
        both = stacked(X, dX)
        pi, pi_rate = self.plane.at(state.t)
        s, s_rate = self.sphere.at(state.t)
        height = columns("inner", both, pi)[0]
        radial = columns("inner", both, s)[0]
        r = math.sqrt(max(self.radius_sq - 2.0 * float(radial[0]), 0.0))
        if not r > 0.0:
            raise DegenerateGeometryError(self.what, "the tool point is at the circle's centre")
        J = np.vstack([height[1:], radial[1:] * (-1.0 / r)])
        rate = np.zeros(2)
        if self.plane.moving:
            rate[0] = -float(kernels.inner(X, pi_rate)[0])
            rate[1] = float(kernels.inner(X, s_rate)[0]) / r
        return TaskValue(np.array([height[0], r - self.radius]), J, rate, J)


@njit(cache=True)
def circle_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`PointOnCircle`: the height over its plane, the distance to its
    sphere's centre minus ρ."""
    XS = kin[tp.KIN_XS]
    now, rate, now2, rate2 = (
        work[tp.WORK_NOW],
        work[tp.WORK_RATE],
        work[tp.WORK_NOW2],
        work[tp.WORK_RATE2],
    )
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    dof = q.shape[0]
    tp.entity_at(row, tl.T_ENT, t, now, rate)
    tp.entity_at(row, tl.T_ENT2, t, now2, rate2)
    height = tp.inner_columns(XS, now, True)
    radial = tp.inner_columns(XS, now2, True)
    r = math.sqrt(max(row[tl.T_RADIUS_SQ] - 2.0 * radial[0, 0], 0.0))
    if not r > 0.0:
        return lay.FAIL_TASK
    f = -1.0 / r
    for j in range(dof):
        jac[0, j] = height[0, 1 + j]
        jac[1, j] = radial[0, 1 + j] * f
        ind[0, j] = jac[0, j]
        ind[1, j] = jac[1, j]
    ff[0] = 0.0
    ff[1] = 0.0
    if row[tl.T_MOVING] == 1.0:
        X = XS[:, 0].copy()
        ff[0] = -kernels.inner(X, rate)[0]
        ff[1] = kernels.inner(X, rate2)[0] / r
    res[0] = height[0, 0]
    res[1] = r - row[tl.T_RADIUS]
    return lay.OK


def pack_circle(task: PointOnCircle, row: FloatArray, dof: int) -> None:
    """The circle's plane and sphere (moving entities), ρ [m] and s²."""
    tp.pack_entity(row, tl.T_ENT, task.plane)
    tp.pack_entity(row, tl.T_ENT2, task.sphere)
    row[tl.T_RADIUS], row[tl.T_RADIUS_SQ] = task.radius, task.radius_sq


KERNEL = shipped(TaskKernel(PointOnCircle, 8.0, circle_kernel, pack_circle, reads_point=True,
                            same_rows=True))  # fmt: skip


def _build(v: Mapping[str, Any]) -> PointOnCircle:
    return PointOnCircle(centre=v["centre"], normal=v["normal"], radius=v["radius"],
                         **target_args(v))  # fmt: skip


STUDY = shipped_kind(TaskKind(
    "point_on_circle", "tool point on a circle: (height above its plane, |x' − c| − ρ) "
    "[length], 2 rows",
    (CENTRE, NORMAL, RADIUS), _build, entity="circle", reach="entity",
))  # fmt: skip
