"""``point_on_line`` task: the tool point on a line L = n Ie − e∞ ∧ m (unit n).

Residual (3 rows, 2 independent, [m]): the Euclidean part of ``X'·L`` = n × x' + m = n × (x' − p),
the perpendicular offset from the line (p any point on it; X'·L = 0 on the line); Jacobian
the Euclidean part of ``(dX'/dq_j)·L`` = n × J_x; feed-forward ``−(X'·L̇)`` = n × v for a line
translating at v (ṁ = v × n). Independent rows: the two across n.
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
from cgactl.control.law import tangent_basis
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.products import columns, stacked
from cgactl.control.tasks.schema import DIRECTION, POINT, TaskKind, shipped_kind, target_args
from cgactl.control.tasks.targets import MovingEntity, line_entity, line_target, velocity_vector

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]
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


@njit(cache=True)
def point_line_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`PointOnLine`: X'·L (3 rows) and its two rows across the line."""
    XS = kin[tp.KIN_XS]
    now, rate = work[tp.WORK_NOW], work[tp.WORK_RATE]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    dof = q.shape[0]
    tp.entity_at(row, tl.T_ENT, t, now, rate)
    values = tp.inner_columns(XS, now, True)
    X = XS[:, 0].copy()
    moving = row[tl.T_MOVING] == 1.0
    lr = kernels.inner(X, rate)
    for k in range(3):
        res[k] = values[1 + k, 0]
        ff[k] = -lr[1 + k] if moving else 0.0
        for j in range(dof):
            jac[k, j] = values[1 + k, 1 + j]
    for a in range(2):
        c1, c2, c3 = (
            row[tl.T_ACROSS + 3 * a],
            row[tl.T_ACROSS + 3 * a + 1],
            row[tl.T_ACROSS + 3 * a + 2],
        )
        for j in range(dof):
            ind[a, j] = c1 * jac[0, j] + c2 * jac[1, j] + c3 * jac[2, j]
    return lay.OK


def pack_point_line(task: PointOnLine, row: FloatArray, dof: int) -> None:
    """The target line (a moving entity) and the fixed basis across it."""
    tp.pack_entity(row, tl.T_ENT, task.target.entity)
    row[tl.T_ACROSS : tl.T_ACROSS + 6] = np.asarray(task.across).ravel()


KERNEL = shipped(TaskKernel(PointOnLine, 7.0, point_line_kernel, pack_point_line,
                            reads_point=True))  # fmt: skip


def _build(v: Mapping[str, Any]) -> PointOnLine:
    return PointOnLine(point=v["point"], direction=v["direction"], **target_args(v))


STUDY = shipped_kind(TaskKind(
    "point_on_line", "tool point on a line: X'·L = n × (x' − p) [length], 3 rows (2 independent)",
    (POINT, DIRECTION), _build, entity="line", reach="entity",
))  # fmt: skip
