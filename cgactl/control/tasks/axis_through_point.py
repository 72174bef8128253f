"""``axis_through_point`` task: the tool axis L' passes through a point P ("look at").

Residual (3 rows, 2 independent, [m]): the Euclidean part of ``P·L'`` = n' × p + m' =
n' × (p − c'), the offset of P from the tool axis (c' any point on it; P·L' = 0 when the axis
contains P); Jacobian the Euclidean part of ``P·(dL'/dq_j)``; feed-forward ``−(Ṗ·L')`` = −n' × v
for a point moving at v. Independent rows: the two across n' (``basis``: the residual is
always across n', but its along-axis derivative −ṅ'·e only vanishes at the goal, so the task is
solved on the two rows across n'). The residual does not tell the axis pointing at P from
pointing away from it: start facing the point.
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
from cgactl.conformal import up
from cgactl.control.compiled.linalg import tangent_rows
from cgactl.control.law import tangent_basis
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.products import columns, stacked
from cgactl.control.tasks.schema import POINT, TaskKind, shipped_kind, target_args
from cgactl.control.tasks.targets import MovingEntity, point_target, velocity_vector
from cgactl.entities.line import blades_to_plucker

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]
_ZERO3 = np.zeros(3)


class AxisThroughPoint(TaskBase):
    """Tool axis through a point (see the module docstring). Give ``point`` (a 3-vector or a
    conformal point)."""

    type: ClassVar[str] = "axis_through_point"
    dim = 3
    independent_rows = 2

    def __init__(
        self,
        point: Any = None,
        *,
        velocity: ArrayLike | None = None,
        name: str | None = None,
        gain: ArrayLike = 1.0,
        weight: float = 1.0,
        priority: int = 0,
    ) -> None:
        super().__init__(name=name, gain=gain, weight=weight, priority=priority)
        what = f"task {self.name!r}"
        self.point = point_target(point, what)
        self.velocity = velocity_vector(velocity, what)
        self.entity = MovingEntity(up(self.point), self.velocity)

    def evaluate(self, state: TaskInput) -> TaskValue:
        L, dL = state.tool_line()
        P, P_rate = self.entity.at(state.t)
        values = columns("inner", stacked(L, dL), P, tool_left=False)[1:4]
        J = values[:, 1:]
        rate = -kernels.inner(P_rate, L)[1:4] if self.entity.moving else _ZERO3
        across = tangent_basis(np.asarray(blades_to_plucker(L)[:3], dtype=np.float64)).T
        return TaskValue(values[:, 0], J, rate, across @ J, across)


@njit(cache=True)
def look_at_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`AxisThroughPoint`: P·L' (3 rows), solved on the two rows across
    the axis in the basis it writes to ``bas``."""
    LS = kin[tp.KIN_LS]
    now, rate, B = work[tp.WORK_NOW], work[tp.WORK_RATE], work[tp.WORK_B]
    res, jac, ff, ind, bas = (
        out[tp.OUT_RES],
        out[tp.OUT_JAC],
        out[tp.OUT_FF],
        out[tp.OUT_IND],
        out[tp.OUT_BAS],
    )
    dof = q.shape[0]
    tp.entity_at(row, tl.T_ENT, t, now, rate)
    values = tp.inner_columns(LS, now, False)
    moving = row[tl.T_MOVING] == 1.0
    L = LS[:, 0].copy()
    pr = kernels.inner(rate, L)
    for k in range(3):
        res[k] = values[1 + k, 0]
        ff[k] = -pr[1 + k] if moving else 0.0
        for j in range(dof):
            jac[k, j] = values[1 + k, 1 + j]
    n6 = np.empty(6)
    tp.plucker(LS, 0, n6, 0)
    tangent_rows(n6[0], n6[1], n6[2], B)
    for a in range(2):
        for k in range(3):
            bas[a, k] = B[3 * a + k]
        for j in range(dof):
            ind[a, j] = B[3 * a] * jac[0, j] + B[3 * a + 1] * jac[1, j] + B[3 * a + 2] * jac[2, j]
    return lay.OK


def pack_look_at(task: AxisThroughPoint, row: FloatArray, dof: int) -> None:
    """The target point's entity (moving) into the row."""
    tp.pack_entity(row, tl.T_ENT, task.entity)


KERNEL = shipped(TaskKernel(AxisThroughPoint, 9.0, look_at_kernel, pack_look_at,
                            reads_line=True, basis=True, same_rows=True))  # fmt: skip


def _build(v: Mapping[str, Any]) -> AxisThroughPoint:
    return AxisThroughPoint(v["point"], **target_args(v))


STUDY = shipped_kind(TaskKind(
    "axis_through_point", "tool axis through a point ('look at'): P·L' = n' × (p − c') "
    "[length], 3 rows (2 independent)",
    (POINT,), _build, entity="point",
))  # fmt: skip
