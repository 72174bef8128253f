"""The kinematics-provider contract computed by Pinocchio: the reference for cgactl.SerialChain.

``PinocchioKinematics(model, tip_frame, base_frame=None).kinematics(q)`` returns the same
:class:`~cgactl.chain_kinematics.ChainKinematics` as ``SerialChain.kinematics`` for chain
coordinates q (one per joint between base and tip, see ``cgactl.chain_from_pinocchio``):

- root base: pose ``oMf``, J_x and J_w from ``getFrameJacobian(LOCAL_WORLD_ALIGNED)`` after
  ``computeJointJacobians`` + ``updateFramePlacements``;
- other base: pose ``oMb⁻¹ oMt``; relative twist Jacobian = WORLD Jacobians of tip minus base,
  moved to the base frame, then to the tip point (``v_p = v + ω × p``);
- J_L from the twist: ṅ = ω × n, ṁ = v_p × n + p × (ω × n), v_p the velocity of the point p of
  the end-effector line (direction n).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from cgactl.chain_from_pinocchio import PinocchioMap, chain_path, frame_id
from cgactl.chain_kinematics import ChainKinematics
from cgactl.chain_validation import end_effector_line, end_effector_point
from cgactl.errors import NonFiniteError, ShapeError

FloatArray = NDArray[np.float64]


def _skew(a: FloatArray) -> FloatArray:
    """The matrix [a]× with [a]× b = a × b (np.cross costs ~10 µs a call; this ~1 µs)."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _w_cross(w: FloatArray, a: FloatArray) -> FloatArray:
    """``ω_k × a`` for every column ω_k of the (3, dof) array w."""
    return -_skew(a) @ w


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


class PinocchioKinematics:
    """Pose and Jacobians of base frame → tip frame by Pinocchio (see the module docstring).

    ``ee_point`` [m] and ``ee_line`` (Plücker (n, m)) are in the tip frame, defaults the tip
    origin and its z axis, validated exactly as by SerialChain (finite; |n| = 1 and n·m = 0).
    """

    def __init__(
        self,
        model: Any,
        tip_frame: str,
        base_frame: str | None = None,
        *,
        ee_point: Any = None,
        ee_line: Any = None,
    ) -> None:
        path = chain_path(model, tip_frame, base_frame)
        self.model = model
        self.data = model.createData()
        self.tip_id = frame_id(model, tip_frame)
        self.base_id = None if base_frame is None else frame_id(model, base_frame)
        self.columns = np.array([j.idx_v for j in path])
        self.map = PinocchioMap(tuple(path), np.array(pin.neutral(model), dtype=float))
        self.dof = len(path)
        self.joint_names = tuple(j.name for j in path)
        self.ee_point = np.zeros(3) if ee_point is None else end_effector_point(ee_point)
        line = np.array([0, 0, 1.0, 0, 0, 0]) if ee_line is None else end_effector_line(ee_line)
        self.ee_direction = line[:3]
        self.ee_line_point = _cross(line[:3], line[3:])  # closest point to the tip origin

    def kinematics(self, q: Any, q_full: Any = None) -> ChainKinematics:
        """ChainKinematics at chain coordinates q ``(dof,)`` (other joints from ``q_full``)."""
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (self.dof,):
            raise ShapeError("q", f"({self.dof},)", tuple(q.shape))
        if not np.all(np.isfinite(q)):
            raise NonFiniteError("q", int(np.flatnonzero(~np.isfinite(q))[0]))
        model, data = self.model, self.data
        q_pin = self.map.to_pinocchio(q, q_full)
        pin.computeJointJacobians(model, data, q_pin)
        pin.updateFramePlacements(model, data)
        o_M_t = data.oMf[self.tip_id]
        if self.base_id is None:
            b_M_t = o_M_t
            J = pin.getFrameJacobian(model, data, self.tip_id, pin.LOCAL_WORLD_ALIGNED)
            J = J[:, self.columns]
            v_t, w = J[:3], J[3:]  # velocity of the tip origin, angular velocity
        else:
            o_M_b = data.oMf[self.base_id]
            b_M_t = o_M_b.inverse() * o_M_t
            J_t = pin.getFrameJacobian(model, data, self.tip_id, pin.WORLD)
            J_b = pin.getFrameJacobian(model, data, self.base_id, pin.WORLD)
            J_rel = (J_t - J_b)[:, self.columns]  # relative twist at the world origin
            R, t = o_M_b.rotation, o_M_b.translation
            w_o = J_rel[3:]
            v_o = J_rel[:3] + _w_cross(w_o, t)  # at the base origin
            w = R.T @ w_o
            v_b = R.T @ v_o  # base origin velocity, base coordinates
            v_t = v_b + _w_cross(w, b_M_t.translation)
        R_t, p_t = b_M_t.rotation, b_M_t.translation
        position = R_t @ self.ee_point + p_t
        J_x = v_t + _w_cross(w, R_t @ self.ee_point)
        n = R_t @ self.ee_direction
        p_line = R_t @ self.ee_line_point + p_t
        v_line = v_t + _w_cross(w, p_line - p_t)
        n_dot = _w_cross(w, n)
        m_dot = _skew(p_line) @ n_dot - _skew(n) @ v_line
        return ChainKinematics(
            pose=np.array(b_M_t.homogeneous),
            position=position,
            line=np.concatenate([n, _cross(p_line, n)]),
            J_x=J_x,
            J_L=np.concatenate([n_dot, m_dot]),
            J_w=np.array(w),
        )
