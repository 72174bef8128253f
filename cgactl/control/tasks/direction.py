"""``direction`` task: the tool axis along a target direction (eq. 38, ``"direction"`` mode).

Residual (3 rows, 2 independent, [1]): the direction part of the bivector difference
``L' − L_ref`` read as Plücker rows, n' − n_ref; Jacobian J_n = the first three rows of
J_L (eq. 26); feed-forward ṅ_ref. Independent rows: the two tangent to n' (n'·ṅ' = 0). The target
is the study's reference (``direction`` None) or a fixed unit direction.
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
from cgactl.control.compiled.linalg import tangent_rows
from cgactl.control.law import tangent_basis
from cgactl.control.task_errors import orientation_error_cga_fast
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.schema import TaskKind, TaskParam, equality_args, shipped_kind
from cgactl.validation import unit_vector

_ZERO3 = np.zeros(3)

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]


class DirectionTask(TaskBase):
    """Tool direction n' → target direction (see the module docstring)."""

    type: ClassVar[str] = "direction"
    dim = 3
    independent_rows = 2

    def __init__(
        self,
        direction: Any = None,
        *,
        name: str | None = None,
        gain: ArrayLike = 1.0,
        weight: float = 1.0,
        priority: int = 0,
    ) -> None:
        super().__init__(name=name, gain=gain, weight=weight, priority=priority)
        self.follows_reference = direction is None
        self.direction = (
            None
            if direction is None
            else unit_vector(direction, "direction", f"task {self.name!r}")[0]
        )
        self._target_line = (
            None if self.direction is None else np.concatenate([self.direction, _ZERO3])
        )

    def evaluate(self, state: TaskInput) -> TaskValue:
        kin = state.kin
        if self._target_line is None:
            ref = state.reference(self.name)
            ref_line = np.concatenate([ref.direction, np.zeros(3)])
            rate = ref.direction_rate
        else:
            ref_line, rate = self._target_line, _ZERO3
        line = kin.line
        J_n = kin.J_L[:3]
        e = orientation_error_cga_fast("direction", line, ref_line)
        return TaskValue(e, J_n, rate, tangent_basis(line[:3]).T @ J_n)


@njit(cache=True)
def direction_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`DirectionTask`: n' − n_ref, its J_L rows and the two rows across n'."""
    pl, JL = kin[tp.KIN_PL], kin[tp.KIN_JL]
    B = work[tp.WORK_B]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    dof = q.shape[0]
    ref_line = np.zeros(6)
    for k in range(3):
        if row[tl.T_FOLLOW] == 1.0:
            ref_line[k] = ref[lay.R_DIR + k]
            ff[k] = ref[lay.R_RATE + k]
        else:
            ref_line[k] = row[tl.T_POINT + k]
            ff[k] = 0.0
    tp.line_difference(pl, ref_line, JL, res, jac, 3)
    tangent_rows(pl[3], pl[4], pl[5], B)
    for j in range(dof):
        ind[0, j] = B[0] * JL[0, j] + B[1] * JL[1, j] + B[2] * JL[2, j]
        ind[1, j] = B[3] * JL[0, j] + B[4] * JL[1, j] + B[5] * JL[2, j]
    return lay.OK


def pack_direction(task: DirectionTask, row: FloatArray, dof: int) -> None:
    """The target direction (or: follow the reference's) into the row."""
    row[tl.T_FOLLOW] = 1.0 if task.direction is None else 0.0
    if task.direction is not None:
        row[tl.T_POINT : tl.T_POINT + 3] = task.direction


KERNEL = shipped(TaskKernel(DirectionTask, 1.0, direction_kernel, pack_direction))


def _build(v: Mapping[str, Any]) -> DirectionTask:
    return DirectionTask(v.get("direction"), **equality_args(v))


STUDY = shipped_kind(TaskKind(
    "direction", "tool direction along a direction (or the reference's): n' − n_ref, 3 rows "
    "(2 independent)",
    (TaskParam("direction", "direction", "absent", "target direction (absent: the reference)",
               tip=True),),
    _build, reference=True, unit="1",
))  # fmt: skip
