"""``axis_on_line`` task: the tool axis L' coincides with a line L, same orientation (a peg
onto a hole's axis).

Residual (6 rows, 4 independent): the bivector difference ``L' − L`` read as Plücker rows
(n' − n [1], m' − m [m]), eq. 38 with a fixed target line; Jacobian the Plücker rows of
dL'/dq (= J_L); feed-forward ``L̇`` = (0, v × n) for a line translating at v. Independent rows:
the two direction rows tangent to n' and the two of the closest point c' = n' × m' across n'.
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
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.line import line_independent_rows
from cgactl.control.tasks.point_on_line import LineTarget
from cgactl.control.tasks.schema import DIRECTION, POINT, TaskKind, shipped_kind, target_args
from cgactl.entities.line import blades_to_plucker

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]
_ZERO6 = np.zeros(6)


class AxisOnLine(TaskBase):
    """Tool axis onto a line (see the module docstring). Give ``line`` (IPNS or OPNS) or
    ``point`` + ``direction`` (the direction the tool axis must take)."""

    type: ClassVar[str] = "axis_on_line"
    dim = 6
    independent_rows = 4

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

    def evaluate(self, state: TaskInput) -> TaskValue:
        L, dL = state.tool_line()
        target, target_rate = self.target.entity.at(state.t)
        e = np.asarray(blades_to_plucker(L - target), dtype=np.float64)
        J = np.asarray(blades_to_plucker(dL), dtype=np.float64)
        rate = (
            np.asarray(blades_to_plucker(target_rate), dtype=np.float64)
            if self.target.entity.moving
            else _ZERO6
        )
        line = np.asarray(blades_to_plucker(L), dtype=np.float64)
        return TaskValue(e, J, rate, line_independent_rows(line, J))


@njit(cache=True)
def axis_line_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`AxisOnLine`: L' − L (Plücker), dL'/dq and the line's four rows."""
    LS = kin[tp.KIN_LS]
    now, rate, B = work[tp.WORK_NOW], work[tp.WORK_RATE], work[tp.WORK_B]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    dof = q.shape[0]
    tp.entity_at(row, tl.T_ENT, t, now, rate)
    diff = np.empty((32, 1))
    for i in range(32):
        diff[i, 0] = LS[i, 0] - now[i]
    tp.plucker(diff, 0, res, 0)
    col = np.empty(6)
    for j in range(dof):
        tp.plucker(LS, 1 + j, col, 0)
        for k in range(6):
            jac[k, j] = col[k]
    if row[tl.T_MOVING] == 1.0:
        rr = np.empty((32, 1))
        rr[:, 0] = rate
        tp.plucker(rr, 0, ff, 0)
    else:
        for k in range(6):
            ff[k] = 0.0
    line = np.empty(6)
    tp.plucker(LS, 0, line, 0)
    tp.line_rows(line, jac[:6], B, ind)
    return lay.OK


def pack_axis_line(task: AxisOnLine, row: FloatArray, dof: int) -> None:
    """The target line (a moving entity) into the row."""
    tp.pack_entity(row, tl.T_ENT, task.target.entity)


KERNEL = shipped(TaskKernel(AxisOnLine, 10.0, axis_line_kernel, pack_axis_line,
                            reads_line=True))  # fmt: skip


def _build(v: Mapping[str, Any]) -> AxisOnLine:
    return AxisOnLine(point=v["point"], direction=v["direction"], **target_args(v))


STUDY = shipped_kind(TaskKind(
    "axis_on_line", "tool axis onto a line, same orientation: L' − L on six Plücker rows (4 "
    "independent)",
    (POINT, DIRECTION), _build, entity="line", unit="1, length", reach="entity",
))  # fmt: skip
