"""``pose`` task: the tool frame at a target pose (position and full orientation, 6-D).

Residual (6 rows, 6 independent): the position part ``x' − x_ref`` [m] (the Euclidean part of
``(x_ref ∧ X')·e∞``, as :class:`PositionTask`) and the orientation part [rad] read from the
error rotor ``R_e = R' R̃_ref = w − b·(e23, e31, e12)`` of the tool's rotor R' (from the motor of
its pose) and the target's: ``e_o = −2 sgn(w) b`` = 2 sin(θ/2) u ≈ θ u for a rotation by θ
about u (in the base frame). Jacobian ``[J_x; sgn(w) (w I − [v]×) J_w]`` with v = −b (from
``Ṙ' = −½ ω Ie R'``); feed-forward ``(ẋ_ref, 0)``. The position target is the study's reference
(``point`` None) or a point moving at ``velocity``; the orientation is fixed.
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
from cgactl.basis import NAME_TO_INDEX
from cgactl.chain.kernels import motor_from_pose
from cgactl.control.task_errors import position_error_cga_fast
from cgactl.control.tasks.base import TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.position import PositionTask, pack_position, position_rows
from cgactl.control.tasks.schema import (
    TaskKind,
    TaskParam,
    equality_args,
    moving_args,
    shipped_kind,
)
from cgactl.errors import InvalidInputError
from cgactl.multivector import Multivector
from cgactl.validation import rigid_transform

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]
_E23, _E13, _E12 = NAME_TO_INDEX["e23"], NAME_TO_INDEX["e13"], NAME_TO_INDEX["e12"]
_ZERO3 = np.zeros(3)


def rotor_coefficients(s: float, b: Any) -> FloatArray:
    """32 coefficients of the rotor ``s + b1 e23 + b2 e31 + b3 e12``."""
    out = np.zeros(32)
    out[0], out[_E23], out[_E13], out[_E12] = s, b[0], -b[1], b[2]
    return out


def rotation_rotor(rotation: Any) -> FloatArray:
    """The rotor (32 coefficients) of a 3×3 rotation matrix or of a rotor/motor Multivector
    (its rotation part)."""
    if isinstance(rotation, Multivector):
        c = np.asarray(rotation.coefficients, dtype=np.float64)
        s, b = float(c[0]), np.array([c[_E23], -c[_E13], c[_E12]])
        size = float(np.sqrt(s * s + b @ b))
        if size == 0.0:
            raise InvalidInputError("the target rotor has no rotation part (it is zero)")
        return rotor_coefficients(s / size, b / size)
    pose = np.eye(4)
    pose[:3, :3] = np.asarray(rotation, dtype=np.float64)
    m = motor_from_pose(rigid_transform(pose, "target rotation"))
    return rotor_coefficients(m[0], m[1:4])


def pose_orientation(
    pose: FloatArray, J_w: FloatArray, target_reverse: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """``(e_o, J_o)`` of the tool pose (4×4) against the reversed target rotor."""
    m = motor_from_pose(pose)
    error = kernels.gp(rotor_coefficients(m[0], m[1:4]), target_reverse)
    w = float(error[0])
    v = -np.array([error[_E23], -error[_E13], error[_E12]])
    sign = 1.0 if w >= 0.0 else -1.0
    skew = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return 2.0 * sign * v, sign * (w * np.eye(3) - skew) @ J_w


class PoseTask(PositionTask):
    """Tool pose → target pose (see the module docstring). ``rotation``: a 3×3 rotation matrix
    (base frame) or a rotor/motor Multivector; ``target_reverse`` holds its rotor's reverse R̃
    (32 coefficients)."""

    type: ClassVar[str] = "pose"
    dim = 6
    independent_rows = 6

    def __init__(
        self,
        point: Any = None,
        *,
        rotation: Any,
        velocity: ArrayLike | None = None,
        name: str | None = None,
        gain: ArrayLike = 1.0,
        weight: float = 1.0,
        priority: int = 0,
    ) -> None:
        super().__init__(point, velocity=velocity, name=name, gain=gain, weight=weight,
                         priority=priority)  # fmt: skip
        rotor = rotation_rotor(rotation)
        #: the target rotor R_ref (32 coefficients) and its 3×3 rotation matrix
        self.rotor = rotor
        self.target_reverse = rotor * np.where(np.arange(32) == 0, 1.0, -1.0)  # R̃: bivector part −
        w, x, y, z = rotor[0], -rotor[_E23], rotor[_E13], -rotor[_E12]  # quaternion (w, −b)
        self.rotation = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ])  # fmt: skip

    def evaluate(self, state: TaskInput) -> TaskValue:
        x_ref, rate = self.target(state)
        kin = state.kin
        e_o, J_o = pose_orientation(kin.pose, kin.J_w, self.target_reverse)
        e = np.concatenate([position_error_cga_fast(kin.position, x_ref), e_o])
        J = np.vstack([kin.J_x, J_o])
        return TaskValue(e, J, np.concatenate([rate, _ZERO3]), J)


@njit(cache=True)
def pose_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`PoseTask`: the position rows, then :func:`pose_orientation`."""
    pl, Jxw, pose = kin[tp.KIN_PL], kin[tp.KIN_JXW], kin[tp.KIN_POSE]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    position_rows(row, q, t, ref, pl, Jxw, res, jac, ff, ind)
    dof = q.shape[0]
    m = tp.motor_from_pose_nb(pose)
    rotor = np.zeros(32)
    rotor[0], rotor[tp.E23], rotor[tp.E13], rotor[tp.E12] = m[0], m[1], -m[2], m[3]
    error = kernels.gp(rotor, row[tl.T_ENT2 : tl.T_ENT2 + 32].copy())
    w = error[0]
    v = np.array([-error[tp.E23], error[tp.E13], -error[tp.E12]])
    sign = 1.0 if w >= 0.0 else -1.0
    M = np.array([[w, v[2], -v[1]], [-v[2], w, v[0]], [v[1], -v[0], w]])
    for a in range(3):
        for b in range(3):
            M[a, b] = sign * M[a, b]
    for a in range(3):
        res[3 + a] = 2.0 * sign * v[a]
        ff[3 + a] = 0.0
        for j in range(dof):
            acc = M[a, 0] * Jxw[3, j] + M[a, 1] * Jxw[4, j] + M[a, 2] * Jxw[5, j]
            jac[3 + a, j] = acc
            ind[3 + a, j] = acc
    return lay.OK


def pack_pose(task: PoseTask, row: FloatArray, dof: int) -> None:
    """The position's target, then the reversed target rotor R̃ (32 coefficients)."""
    pack_position(task, row, dof)
    row[tl.T_ENT2 : tl.T_ENT2 + 32] = task.target_reverse


KERNEL = shipped(TaskKernel(PoseTask, 3.0, pose_kernel, pack_pose, same_rows=True))


def _build(v: Mapping[str, Any]) -> PoseTask:
    if v.get("point") is None:
        return PoseTask(rotation=v["rotation"], **equality_args(v))
    return PoseTask(v["point"], rotation=v["rotation"], **equality_args(v), **moving_args(v))


STUDY = shipped_kind(TaskKind(
    "pose", "tool frame at a pose: (x' − x_ref [length], 2 sgn(w) v of the error rotor w + v "
    "[rad]), 6 rows",
    (TaskParam("point", "point", "absent", "target point [length] (absent: the reference)",
               tip=True),
     TaskParam("rotation", "rotation", None, "target orientation: roll, pitch, yaw [rad] or "
               "'tip'", tip=True)),
    _build, entity="point", reference=True, unit="length, rad", reach="entity",
))  # fmt: skip
