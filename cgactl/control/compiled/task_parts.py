"""The compiled pieces a task kernel is made of (numba): the product columns of the tool
entities, a moving target at t, the blade ↔ Plücker reading of a line, eq. 29 and the
independent rows of a line. The shipped tasks' kernels (each in its task's file) and a
plugin's kernel use them; their arithmetic is the Python tasks' in the algebra, operation for
operation (the same product tables column by column of :mod:`cgactl.control.tasks.products`,
the translators of :class:`~cgactl.control.tasks.targets.MovingEntity`, the index tables of
:mod:`cgactl.entities.line`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.task_layout as tl
from cgactl import kernels
from cgactl.basis import NAME_TO_INDEX
from cgactl.chain.motor_algebra import motor_from_pose
from cgactl.conformal import einf, up_coefficients
from cgactl.control.compiled.linalg import tangent_rows
from cgactl.control.tasks.products import product_columns
from cgactl.entities.line import DIRECTION_INDEX, DIRECTION_SIGN, MOMENT_E4, MOMENT_E5

FloatArray = NDArray[np.float64]

EINF = np.ascontiguousarray(einf.coefficients, dtype=np.float64)
_IN = kernels.SPARSE["inner"]
_OUT = kernels.SPARSE["outer"]
INNER_PTR, INNER_COLS, INNER_RES, INNER_SIGN = _IN.ptr, _IN.cols, _IN.result, _IN.sign
OUTER_PTR, OUTER_COLS, OUTER_RES, OUTER_SIGN = _OUT.ptr, _OUT.cols, _OUT.result, _OUT.sign
N_INDEX = np.array(DIRECTION_INDEX, dtype=np.int64)
N_SIGN = np.array(DIRECTION_SIGN, dtype=np.float64)
M4 = np.array(MOMENT_E4, dtype=np.int64)
M5 = np.array(MOMENT_E5, dtype=np.int64)
E23, E13, E12 = NAME_TO_INDEX["e23"], NAME_TO_INDEX["e13"], NAME_TO_INDEX["e12"]
E123 = NAME_TO_INDEX["e123"]
#: positions in a kernel's three tuples (the contract of cgactl.control.tasks.kernel)
KIN_PL, KIN_JL, KIN_JXW, KIN_POSE, KIN_XS, KIN_LS = range(6)
WORK_NOW, WORK_RATE, WORK_NOW2, WORK_RATE2, WORK_B = range(5)
OUT_RES, OUT_JAC, OUT_FF, OUT_IND, OUT_BAS = range(5)
up_nb = njit(cache=True)(up_coefficients)
motor_from_pose_nb = njit(cache=True)(motor_from_pose)


@njit(cache=True)
def inner_columns(A: FloatArray, b: FloatArray, tool_left: bool) -> FloatArray:  # pragma: no cover
    """Columns of ``A (32, n)`` · ``b`` (tool_left) or ``b`` · columns (32, n)."""
    return product_columns(A, b, tool_left, INNER_PTR, INNER_COLS, INNER_RES, INNER_SIGN)


@njit(cache=True)
def outer_columns(A: FloatArray, b: FloatArray, tool_left: bool) -> FloatArray:  # pragma: no cover
    """Columns of ``A (32, n)`` ∧ ``b`` (tool_left) or ``b`` ∧ columns (32, n)."""
    return product_columns(A, b, tool_left, OUTER_PTR, OUTER_COLS, OUTER_RES, OUTER_SIGN)


@njit(cache=True)
def entity_at(
    row: FloatArray, slot: int, t: float, now: FloatArray, rate: FloatArray
) -> None:  # pragma: no cover - compiled
    """``(E(t), Ė(t))`` of the entity at ``row[slot:slot+32]`` (MovingEntity.at)."""
    entity = row[slot : slot + 32].copy()
    if row[tl.T_MOVING] == 0.0:
        now[:] = entity
        rate[:] = 0.0
        return
    vec = np.zeros(32)
    for k in range(3):
        vec[1 + k] = row[tl.T_VEL + k] * t
    shift = kernels.gp(vec, EINF)
    T = -0.5 * shift
    T[0] += 1.0
    T_rev = 0.5 * shift
    T_rev[0] += 1.0
    now[:] = kernels.sandwich(T, entity, T_rev)
    gen = row[tl.T_GEN : tl.T_GEN + 32].copy()
    rate[:] = 0.5 * (kernels.gp(now, gen) - kernels.gp(gen, now))


@njit(cache=True)
def blades(p: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """entities.line.plucker_to_blades of a (6,) Plücker vector."""
    out = np.zeros(32)
    for k in range(3):
        out[N_INDEX[k]] = N_SIGN[k] * p[k]
        out[M4[k]] = p[3 + k]
        out[M5[k]] = p[3 + k]
    return out


@njit(cache=True)
def plucker(c: FloatArray, col: int, out: FloatArray, o: int) -> None:  # pragma: no cover
    """entities.line.blades_to_plucker of column ``col`` of c (32, n) into out[o:o+6]."""
    for k in range(3):
        out[o + k] = N_SIGN[k] * c[N_INDEX[k], col]
        out[o + 3 + k] = 0.5 * (c[M4[k], col] + c[M5[k], col])


@njit(cache=True)
def position_error(x: FloatArray, x_ref: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """Eq. 29 ``(up(x_ref) ∧ up(x'))·e∞``, e1..e3 (task_errors.position_error_cga_fast)."""
    eps = kernels.inner(kernels.outer(up_nb(x_ref), up_nb(x)), EINF)
    for k in range(3):
        out[k] = eps[1 + k]


@njit(cache=True)
def line_rows(
    line: FloatArray, JL: FloatArray, B: FloatArray, ind: FloatArray
) -> None:  # pragma: no cover - compiled
    """tasks.line.line_independent_rows: ind[:4] of a unit line (n, m) with Plücker rows JL."""
    tangent_rows(line[0], line[1], line[2], B)
    for j in range(JL.shape[1]):
        a1, a2, a3 = JL[0, j], JL[1, j], JL[2, j]
        b1, b2, b3 = JL[3, j], JL[4, j], JL[5, j]
        c1 = (a2 * line[5] - a3 * line[4]) + (line[1] * b3 - line[2] * b2)
        c2 = (a3 * line[3] - a1 * line[5]) + (line[2] * b1 - line[0] * b3)
        c3 = (a1 * line[4] - a2 * line[3]) + (line[0] * b2 - line[1] * b1)
        ind[0, j] = B[0] * a1 + B[1] * a2 + B[2] * a3
        ind[1, j] = B[3] * a1 + B[4] * a2 + B[5] * a3
        ind[2, j] = B[0] * c1 + B[1] * c2 + B[2] * c3
        ind[3, j] = B[3] * c1 + B[4] * c2 + B[5] * c3


@njit(cache=True)
def point_target(row: FloatArray, t: float, ref: FloatArray, x_ref: FloatArray,
                 rate: FloatArray) -> None:  # fmt: skip  # pragma: no cover
    """PositionTask.target: (x_ref, ẋ_ref) of the reference or of the moving point."""
    for k in range(3):
        if row[tl.T_FOLLOW] == 1.0:
            x_ref[k] = ref[lay.R_POS + k]
            rate[k] = ref[lay.R_VEL + k]
        else:
            x_ref[k] = row[tl.T_POINT + k] + t * row[tl.T_VEL + k]
            rate[k] = row[tl.T_VEL + k]


@njit(cache=True)
def line_difference(
    pl: FloatArray, ref_line: FloatArray, JL: FloatArray, res: FloatArray, jac: FloatArray, n: int
) -> None:  # pragma: no cover - compiled
    """The first ``n`` Plücker rows of L' − L_ref (the tool line of ``pl[3:9]``) into ``res``
    and of J_L into ``jac`` (a direction's 3 rows, a line's 6)."""
    diff = np.empty((32, 1))
    diff[:, 0] = blades(pl[3:9].copy()) - blades(ref_line)
    e6 = np.empty(6)
    plucker(diff, 0, e6, 0)
    for k in range(n):
        res[k] = e6[k]
        for j in range(JL.shape[1]):
            jac[k, j] = JL[k, j]


def pack_entity(row: FloatArray, slot: int, moving: Any) -> None:
    """A :class:`~cgactl.control.tasks.targets.MovingEntity`'s coefficients at ``slot``, its
    generator v e∞ and velocity [m/s] into a task row."""
    row[slot : slot + 32] = moving.entity
    row[tl.T_GEN : tl.T_GEN + 32] = moving.generator
    row[tl.T_VEL : tl.T_VEL + 3] = moving.velocity
    row[tl.T_MOVING] = 1.0 if moving.moving else 0.0
