"""``point_on_plane`` task: the tool point on a plane π = n + d e∞.

Residual (1 row, 1 independent, [m]): ``X'·π`` = n·x' − d, the signed distance (positive on the
side n points to). Jacobian ``(dX'/dq_j)·π`` = nᵀJ_x; feed-forward ``−X'·π̇`` = n·v for a plane
translating at v.
"""

from __future__ import annotations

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
from cgactl.control.tasks.schema import NORMAL, OFFSET, TaskKind, shipped_kind, target_args
from cgactl.control.tasks.targets import MovingEntity, plane_target, velocity_vector
from cgactl.entities.plane import plane

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]


class PlaneTarget:
    """A plane (unit normal, offset [m]) moving at ``velocity`` [m/s], and its entity."""

    def __init__(self, entity: Any, normal: Any, offset: Any, velocity: Any, what: str) -> None:
        self.normal, self.offset = plane_target(entity, normal, offset, what)
        self.velocity = velocity_vector(velocity, what)
        self.entity = MovingEntity(plane(self.normal, self.offset), self.velocity)


def point_plane_value(state: TaskInput, target: PlaneTarget) -> TaskValue:
    """``X'·π`` with its Jacobian and feed-forward (one row)."""
    X, dX = state.tool_point()
    pi, pi_rate = target.entity.at(state.t)
    values = columns("inner", stacked(X, dX), pi)[:1]
    J = values[:, 1:]
    rate = -kernels.inner(X, pi_rate)[:1] if target.entity.moving else np.zeros(1)
    return TaskValue(values[:, 0], J, rate, J)


class PointOnPlane(TaskBase):
    """Tool point on a plane (see the module docstring). Give ``plane`` (an IPNS or OPNS plane
    Multivector) or ``normal`` + ``offset`` (n·x = offset [m] on the plane)."""

    type: ClassVar[str] = "point_on_plane"
    dim = 1
    independent_rows = 1

    def __init__(
        self,
        plane: Any = None,
        *,
        normal: ArrayLike | None = None,
        offset: float | None = None,
        velocity: ArrayLike | None = None,
        name: str | None = None,
        gain: ArrayLike = 1.0,
        weight: float = 1.0,
        priority: int = 0,
    ) -> None:
        super().__init__(name=name, gain=gain, weight=weight, priority=priority)
        self.target = PlaneTarget(plane, normal, offset, velocity, f"task {self.name!r}")

    def evaluate(self, state: TaskInput) -> TaskValue:
        return point_plane_value(state, self.target)


@njit(cache=True)
def plane_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :func:`point_plane_value` (point_on_plane, above_plane)."""
    XS = kin[tp.KIN_XS]
    now, rate = work[tp.WORK_NOW], work[tp.WORK_RATE]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    dof = q.shape[0]
    tp.entity_at(row, tl.T_ENT, t, now, rate)
    values = tp.inner_columns(XS, now, True)
    X = XS[:, 0].copy()
    res[0] = values[0, 0]
    for j in range(dof):
        jac[0, j] = values[0, 1 + j]
        ind[0, j] = values[0, 1 + j]
    ff[0] = -kernels.inner(X, rate)[0] if row[tl.T_MOVING] == 1.0 else 0.0
    return lay.OK


def pack_plane(task: Any, row: FloatArray, dof: int) -> None:
    """The target plane (a moving entity) into the row."""
    tp.pack_entity(row, tl.T_ENT, task.target.entity)


KERNEL = shipped(TaskKernel(PointOnPlane, 5.0, plane_kernel, pack_plane, reads_point=True,
                            same_rows=True))  # fmt: skip


def _build(v: Mapping[str, Any]) -> PointOnPlane:
    return PointOnPlane(normal=v["normal"], offset=v["offset"], **target_args(v))


STUDY = shipped_kind(TaskKind(
    "point_on_plane", "tool point on a plane: X'·π = n·x' − d [length], 1 row",
    (NORMAL, OFFSET), _build, entity="plane", reach="entity",
))  # fmt: skip
