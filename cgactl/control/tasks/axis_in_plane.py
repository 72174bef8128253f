"""``axis_in_plane`` task: the tool axis L' lies in a plane π = n_π + d e∞.

``L' ∧ π`` is the flat point where the axis meets the plane, with weight (its e123
coefficient) n'·n_π; it vanishes when the axis lies in the plane. Residual (2 rows, 2
independent): ``(⟨L' ∧ π⟩_{e123}, X'·π)`` = (n'·n_π [1], the sine of the angle between axis and
plane; n_π·x' − d [m], the height of the tool point, which lies on the axis, above the plane).
Jacobian: the same products on the columns of dL'/dq and dX'/dq; feed-forward for a plane
translating at v: ``(−⟨L' ∧ π̇⟩_{e123}, −X'·π̇)`` = (0, n_π·v). The tool point must lie on the
tool axis (the default: the tip frame's origin and z axis); a point off it raises.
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
from cgactl.basis import NAME_TO_INDEX
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.point_on_plane import PlaneTarget, point_plane_value
from cgactl.control.tasks.products import columns, stacked
from cgactl.control.tasks.schema import NORMAL, OFFSET, TaskKind, shipped_kind, target_args
from cgactl.errors import InvalidInputError

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]
_E123 = NAME_TO_INDEX["e123"]
#: [m] how far the tool point may lie from the tool axis.
ON_AXIS_TOL = 1e-9


class AxisInPlane(TaskBase):
    """Tool axis in a plane (see the module docstring). Give ``plane`` (IPNS or OPNS) or
    ``normal`` + ``offset``."""

    type: ClassVar[str] = "axis_in_plane"
    dim = 2
    independent_rows = 2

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
        L, dL = state.tool_line()
        X, _ = state.tool_point()
        off_axis = float(np.linalg.norm(kernels.inner(X, L)[1:4]))
        if off_axis > ON_AXIS_TOL:
            raise InvalidInputError(
                f"task {self.name!r} needs the tool point on the tool axis; it is "
                f"{off_axis:.3g} m off it (set the chain's ee_point on its ee_line)"
            )
        pi, pi_rate = self.target.entity.at(state.t)
        angle = columns("outer", stacked(L, dL), pi)[_E123]
        height = point_plane_value(state, self.target)
        J = np.vstack([angle[1:], height.jacobian])
        rate = np.array([0.0, height.feedforward[0]])
        if self.target.entity.moving:
            rate[0] = -float(kernels.outer(L, pi_rate)[_E123])
        return TaskValue(np.array([angle[0], height.residual[0]]), J, rate, J)


@njit(cache=True)
def axis_plane_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`AxisInPlane`: L' ∧ π (e123) and the height X'·π."""
    XS, LS = kin[tp.KIN_XS], kin[tp.KIN_LS]
    now, rate = work[tp.WORK_NOW], work[tp.WORK_RATE]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    dof = q.shape[0]
    X = XS[:, 0].copy()
    L = LS[:, 0].copy()
    off = kernels.inner(X, L)
    if math.sqrt(off[1] * off[1] + off[2] * off[2] + off[3] * off[3]) > ON_AXIS_TOL:
        return lay.FAIL_TASK
    tp.entity_at(row, tl.T_ENT, t, now, rate)
    angle = tp.outer_columns(LS, now, True)
    height = tp.inner_columns(XS, now, True)
    moving = row[tl.T_MOVING] == 1.0
    res[0] = angle[tp.E123, 0]
    res[1] = height[0, 0]
    for j in range(dof):
        jac[0, j] = angle[tp.E123, 1 + j]
        jac[1, j] = height[0, 1 + j]
        ind[0, j] = jac[0, j]
        ind[1, j] = jac[1, j]
    ff[0] = -kernels.outer(L, rate)[tp.E123] if moving else 0.0
    ff[1] = -kernels.inner(X, rate)[0] if moving else 0.0
    return lay.OK


def pack_axis_plane(task: AxisInPlane, row: FloatArray, dof: int) -> None:
    """The target plane (a moving entity) into the row."""
    tp.pack_entity(row, tl.T_ENT, task.target.entity)


KERNEL = shipped(TaskKernel(AxisInPlane, 11.0, axis_plane_kernel, pack_axis_plane,
                            reads_point=True, reads_line=True, same_rows=True))  # fmt: skip


def _build(v: Mapping[str, Any]) -> AxisInPlane:
    return AxisInPlane(normal=v["normal"], offset=v["offset"], **target_args(v))


STUDY = shipped_kind(TaskKind(
    "axis_in_plane", "tool axis in a plane: (n'·n_π [1], n_π·x' − d [length]), 2 rows",
    (NORMAL, OFFSET), _build, entity="plane", unit="1, length", reach="entity",
))  # fmt: skip
