"""``line`` task: the tool line onto the reference line (eq. 38, ``"line"`` mode).

Residual (6 rows, 4 independent): the bivector difference ``L' − L_ref`` read as Plücker rows
(n' − n_ref [1], m' − m_ref [m]) against the line through x_ref(t) along n_ref; Jacobian J_L
(eq. 26); feed-forward L̇_ref = (ṅ_ref, ẋ_ref × n_ref + x_ref × ṅ_ref). Independent rows: the two
direction rows tangent to n' and the two rows of the closest point c = n' × m' across n' (with
``direction_rows_only`` the first two alone: beside a position task, whose rows already span the
closest point's motion, as a TaskLaw's ``[J_x; J_dir]``). For a fixed target line use
:class:`~cgactl.control.tasks.AxisOnLine`.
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
from cgactl.control.law import tangent_basis
from cgactl.control.task_errors import orientation_error_cga_fast
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.schema import TaskKind, equality_args, shipped_kind

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]


def line_independent_rows(line: FloatArray, J_L: FloatArray) -> FloatArray:
    """``(4, dof)``: the direction rows tangent to n and the motion of the closest point
    c = n × m across n (ċ = ṅ × m + n × ṁ), of a unit line (n, m) with Plücker Jacobian J_L."""
    n, m = line[:3], line[3:]
    B = tangent_basis(n)
    J_c = np.cross(J_L[:3].T, m).T + np.cross(n, J_L[3:].T).T
    return np.vstack([B.T @ J_L[:3], B.T @ J_c])


class LineTask(TaskBase):
    """Tool line L' → the reference line (see the module docstring)."""

    type: ClassVar[str] = "line"
    dim = 6
    independent_rows = 4

    def __init__(
        self,
        *,
        name: str | None = None,
        gain: ArrayLike = 1.0,
        weight: float = 1.0,
        priority: int = 0,
        direction_rows_only: bool = False,
    ) -> None:
        super().__init__(name=name, gain=gain, weight=weight, priority=priority)
        self.follows_reference = True
        if direction_rows_only:
            self.independent_rows = 2

    def evaluate(self, state: TaskInput) -> TaskValue:
        ref = state.reference(self.name)
        kin = state.kin
        e = orientation_error_cga_fast("line", kin.line, ref.line)
        independent = line_independent_rows(kin.line, kin.J_L)[: self.independent_rows]
        return TaskValue(e, kin.J_L, ref.line_rate, independent)


@njit(cache=True)
def line_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`LineTask`: L' − L_ref (Plücker), J_L and the line's four rows."""
    pl, JL = kin[tp.KIN_PL], kin[tp.KIN_JL]
    B = work[tp.WORK_B]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    ref_line = np.zeros(6)
    x1, x2, x3 = ref[lay.R_POS], ref[lay.R_POS + 1], ref[lay.R_POS + 2]  # ReferenceSample.line
    u1, u2, u3 = ref[lay.R_VEL], ref[lay.R_VEL + 1], ref[lay.R_VEL + 2]
    r1, r2, r3 = ref[lay.R_DIR], ref[lay.R_DIR + 1], ref[lay.R_DIR + 2]
    w1, w2, w3 = ref[lay.R_RATE], ref[lay.R_RATE + 1], ref[lay.R_RATE + 2]
    ref_line[0], ref_line[1], ref_line[2] = r1, r2, r3
    ref_line[3], ref_line[4], ref_line[5] = (
        x2 * r3 - x3 * r2,
        x3 * r1 - x1 * r3,
        x1 * r2 - x2 * r1,
    )
    ff[0], ff[1], ff[2] = w1, w2, w3  # and line_rate
    ff[3] = (u2 * r3 - u3 * r2) + (x2 * w3 - x3 * w2)
    ff[4] = (u3 * r1 - u1 * r3) + (x3 * w1 - x1 * w3)
    ff[5] = (u1 * r2 - u2 * r1) + (x1 * w2 - x2 * w1)
    tp.line_difference(pl, ref_line, JL, res, jac, 6)
    tp.line_rows(pl[3:9].copy(), JL, B, ind)
    return lay.OK


def pack_line(task: LineTask, row: FloatArray, dof: int) -> None:
    """A line task always follows the reference's line."""
    row[tl.T_FOLLOW] = 1.0


KERNEL = shipped(TaskKernel(LineTask, 2.0, line_kernel, pack_line))


def _build(v: Mapping[str, Any]) -> LineTask:
    return LineTask(**equality_args(v))


STUDY = shipped_kind(TaskKind(
    "line", "tool line on the reference line: L' − L_ref on six Plücker rows (4 independent)",
    (), _build, reference=True, unit="1, length",
))  # fmt: skip
