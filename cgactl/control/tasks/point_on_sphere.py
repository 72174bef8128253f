"""``point_on_sphere`` task: the tool point on a sphere s = up(c) − ½ρ² e∞ (weight 1).

Residual (1 row, 1 independent, [m]): the signed distance ``sqrt(ρ² − 2 X'·s) − ρ`` =
|x' − c| − ρ (``X'·s = ½(ρ² − |x' − c|²)``, eq. 8); Jacobian ``−((dX'/dq_j)·s)/r`` with
r = |x' − c|; feed-forward ``(X'·ṡ)/r`` for a sphere translating at v. Undefined at the centre.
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
from cgactl.control.tasks.schema import CENTRE, RADIUS, TaskKind, shipped_kind, target_args
from cgactl.control.tasks.targets import MovingEntity, sphere_target, velocity_vector
from cgactl.entities.sphere import sphere
from cgactl.errors import DegenerateGeometryError

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]


class SphereTarget:
    """A sphere (centre [m], radius > 0 [m]) moving at ``velocity`` [m/s], and its entity."""

    def __init__(self, entity: Any, centre: Any, radius: Any, velocity: Any, what: str) -> None:
        self.centre, self.radius = sphere_target(entity, centre, radius, what)
        self.velocity = velocity_vector(velocity, what)
        s = sphere(self.centre, self.radius)
        self.entity = MovingEntity(s, self.velocity)
        self.radius_sq = float((s * s).coefficients[0])  # s² = ρ² for weight 1
        self.what = what


def point_sphere_value(state: TaskInput, target: SphereTarget) -> TaskValue:
    """The signed distance ``sqrt(ρ² − 2X'·s) − ρ`` with its Jacobian and feed-forward."""
    X, dX = state.tool_point()
    s, s_rate = target.entity.at(state.t)
    values = columns("inner", stacked(X, dX), s)[0]
    r = math.sqrt(max(target.radius_sq - 2.0 * float(values[0]), 0.0))
    if not r > 0.0:
        raise DegenerateGeometryError(target.what, "the tool point is at the sphere's centre")
    J = (values[1:] * (-1.0 / r))[None, :]
    rate = np.zeros(1)
    if target.entity.moving:
        rate[0] = float(kernels.inner(X, s_rate)[0]) / r
    return TaskValue(np.array([r - target.radius]), J, rate, J)


class PointOnSphere(TaskBase):
    """Tool point on a sphere (see the module docstring). Give ``sphere`` (IPNS or OPNS) or
    ``centre`` + ``radius`` (> 0)."""

    type: ClassVar[str] = "point_on_sphere"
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
        return point_sphere_value(state, self.target)


@njit(cache=True)
def sphere_distance(
    row: FloatArray, q: FloatArray, t: float, XS: FloatArray, now: FloatArray, rate: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, sign: float,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :func:`point_sphere_value`, times ``sign`` (−1: inside_sphere)."""
    dof = q.shape[0]
    tp.entity_at(row, tl.T_ENT, t, now, rate)
    values = tp.inner_columns(XS, now, True)
    X = XS[:, 0].copy()
    r = math.sqrt(max(row[tl.T_RADIUS_SQ] - 2.0 * values[0, 0], 0.0))
    if not r > 0.0:
        return lay.FAIL_TASK
    f = -1.0 / r
    res[0] = sign * (r - row[tl.T_RADIUS])
    for j in range(dof):
        jac[0, j] = sign * (values[0, 1 + j] * f)
        ind[0, j] = jac[0, j]
    ff[0] = 0.0
    if row[tl.T_MOVING] == 1.0:
        ff[0] = sign * (kernels.inner(X, rate)[0] / r)
    return lay.OK


@njit(cache=True)
def sphere_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled point_on_sphere (and outside_sphere): |x' − c| − ρ."""
    XS = kin[tp.KIN_XS]
    now, rate = work[tp.WORK_NOW], work[tp.WORK_RATE]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    return sphere_distance(row, q, t, XS, now, rate, res, jac, ff, ind, 1.0)


def pack_sphere(task: Any, row: FloatArray, dof: int) -> None:
    """The target sphere (a moving entity), ρ [m] and s² into the row."""
    target = task.target
    tp.pack_entity(row, tl.T_ENT, target.entity)
    row[tl.T_RADIUS], row[tl.T_RADIUS_SQ] = target.radius, target.radius_sq


KERNEL = shipped(TaskKernel(PointOnSphere, 6.0, sphere_kernel, pack_sphere, reads_point=True,
                            same_rows=True))  # fmt: skip


def _build(v: Mapping[str, Any]) -> PointOnSphere:
    return PointOnSphere(centre=v["centre"], radius=v["radius"], **target_args(v))


STUDY = shipped_kind(TaskKind(
    "point_on_sphere", "tool point on a sphere: |x' − c| − ρ [length], 1 row",
    (CENTRE, RADIUS), _build, entity="sphere", reach="entity",
))  # fmt: skip
