"""``position`` task: the tool point at a target point (eq. 29, ERRATA-corrected).

Residual (3 rows, 3 independent, [m]): the Euclidean part of ``(x_ref ∧ X')·e∞`` = x' − x_ref,
Jacobian J_x (eq. 25), feed-forward ẋ_ref. The target is the study's reference (``point`` None:
x_ref and ẋ_ref of the reference sample) or a point moving at ``velocity``. With ``plain`` the
residual is the plain difference of the points (equal to rounding; a TaskLaw's
``error_path="numpy"``).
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
from cgactl.control.task_errors import position_error_cga_fast
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.schema import (
    TaskKind,
    TaskParam,
    equality_args,
    moving_args,
    shipped_kind,
)
from cgactl.control.tasks.targets import point_target, velocity_vector
from cgactl.errors import InvalidInputError

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]


class PositionTask(TaskBase):
    """Tool point x' → target point (see the module docstring)."""

    type: ClassVar[str] = "position"
    dim = 3
    independent_rows = 3

    def __init__(
        self,
        point: Any = None,
        *,
        velocity: ArrayLike | None = None,
        name: str | None = None,
        gain: ArrayLike = 1.0,
        weight: float = 1.0,
        priority: int = 0,
        plain: bool = False,
    ) -> None:
        super().__init__(name=name, gain=gain, weight=weight, priority=priority)
        what = f"task {self.name!r}"
        self.plain = bool(plain)
        self.follows_reference = point is None
        self.point = None if point is None else point_target(point, what)
        self.velocity = velocity_vector(velocity, what)
        if self.follows_reference and velocity is not None:
            raise InvalidInputError(f"{what}: a velocity needs a target point")

    def target(self, state: TaskInput) -> tuple[Any, Any]:
        """``(x_ref, ẋ_ref)`` at the state's time."""
        if self.point is None:
            ref = state.reference(self.name)
            return ref.position, ref.velocity
        return self.point + state.t * self.velocity, self.velocity

    def evaluate(self, state: TaskInput) -> TaskValue:
        x_ref, rate = self.target(state)
        kin = state.kin
        J_x = kin.J_x
        error = kin.position - x_ref if self.plain else position_error_cga_fast(kin.position, x_ref)
        return TaskValue(error, J_x, rate, J_x)


@njit(cache=True)
def position_rows(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, pl: FloatArray, Jxw: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """Rows 0..2 of a position or pose task: x' − x_ref (eq. 29 in the algebra, or the plain
    difference when the row's T_PLAIN is set: ``PositionTask(plain=True)``), J_x, ẋ_ref."""
    dof = q.shape[0]
    x_ref = np.empty(3)
    v3 = np.empty(3)
    tp.point_target(row, t, ref, x_ref, v3)
    if row[tl.T_PLAIN] == 1.0:  # task_errors.position_error
        for k in range(3):
            res[k] = pl[k] - x_ref[k]
    else:
        tp.position_error(pl[:3].copy(), x_ref, res)
    for k in range(3):
        ff[k] = v3[k]
        for j in range(dof):
            jac[k, j] = Jxw[k, j]
            ind[k, j] = Jxw[k, j]


@njit(cache=True)
def position_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`PositionTask` (the kernel contract of :mod:`.kernel`)."""
    pl, Jxw = kin[tp.KIN_PL], kin[tp.KIN_JXW]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    position_rows(row, q, t, ref, pl, Jxw, res, jac, ff, ind)
    return lay.OK


def pack_position(task: PositionTask, row: FloatArray, dof: int) -> None:
    """The target point (or: follow the reference) and its velocity [m/s] into the row."""
    row[tl.T_FOLLOW] = 1.0 if task.point is None else 0.0
    if task.point is not None:
        row[tl.T_POINT : tl.T_POINT + 3] = task.point
    row[tl.T_VEL : tl.T_VEL + 3] = task.velocity
    row[tl.T_PLAIN] = 1.0 if task.plain else 0.0


KERNEL = shipped(TaskKernel(PositionTask, 0.0, position_kernel, pack_position, same_rows=True))


def _build(v: Mapping[str, Any]) -> PositionTask:
    if v.get("point") is None:
        return PositionTask(**equality_args(v))
    return PositionTask(v["point"], **equality_args(v), **moving_args(v))


STUDY = shipped_kind(TaskKind(
    "position", "tool point at a point (or the reference): x' − x_ref [length], 3 rows",
    (TaskParam("point", "point", "absent", "target point [length] (absent: the reference)",
               tip=True),),
    _build, entity="point", reference=True, reach="entity",
))  # fmt: skip
