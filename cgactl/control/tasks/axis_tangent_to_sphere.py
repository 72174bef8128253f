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
from cgactl.control.tasks.point_on_sphere import SphereTarget, pack_sphere
from cgactl.control.tasks.products import columns, stacked
from cgactl.control.tasks.schema import CENTRE, RADIUS, TaskKind, shipped_kind, target_args
from cgactl.errors import DegenerateGeometryError

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]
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


@njit(cache=True)
def tangent_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`AxisTangentToSphere`: |s·L'| − ρ from the e1..e3 part of s·L'."""
    LS = kin[tp.KIN_LS]
    now, rate = work[tp.WORK_NOW], work[tp.WORK_RATE]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    dof = q.shape[0]
    tp.entity_at(row, tl.T_ENT, t, now, rate)
    values = tp.inner_columns(LS, now, False)
    w1, w2, w3 = values[1, 0], values[2, 0], values[3, 0]
    d = math.sqrt(w1 * w1 + w2 * w2 + w3 * w3)
    if not d > THROUGH_CENTRE_TOL:
        return lay.FAIL_TASK
    res[0] = d - row[tl.T_RADIUS]
    for j in range(dof):
        jac[0, j] = (w1 * values[1, 1 + j] + w2 * values[2, 1 + j]
                     + w3 * values[3, 1 + j]) / d  # fmt: skip
        ind[0, j] = jac[0, j]
    ff[0] = 0.0
    if row[tl.T_MOVING] == 1.0:
        pr = kernels.inner(rate, LS[:, 0].copy())
        ff[0] = -(w1 * pr[1] + w2 * pr[2] + w3 * pr[3]) / d
    return lay.OK


KERNEL = shipped(TaskKernel(AxisTangentToSphere, 15.0, tangent_kernel, pack_sphere,
                            reads_line=True, same_rows=True))  # fmt: skip


def _build(v: Mapping[str, Any]) -> AxisTangentToSphere:
    return AxisTangentToSphere(centre=v["centre"], radius=v["radius"], **target_args(v))


STUDY = shipped_kind(TaskKind(
    "axis_tangent_to_sphere",
    "tool axis tangent to a sphere: |s·L'| − ρ = distance from c to the axis − ρ [length], "
    "1 row (c off the tool axis: 'tip' needs a sideways tip_offset)",
    (CENTRE, RADIUS), _build, entity="sphere",
))  # fmt: skip
