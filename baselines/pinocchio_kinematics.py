"""The kinematics-provider contract computed by Pinocchio: the reference for cgactl.SerialChain.

``PinocchioKinematics(model, tip_frame, base_frame=None).kinematics(q)`` returns the same
:class:`~cgactl.chain.result.ChainKinematics` as ``SerialChain.kinematics`` for chain
coordinates q (one per joint between base and tip, see ``cgactl.chain.from_pinocchio``):

- root base: pose ``oMf``, J_x and J_w from ``getFrameJacobian(LOCAL_WORLD_ALIGNED)`` after
  ``computeJointJacobians`` + ``updateFramePlacements``;
- other base: pose ``oMb⁻¹ oMt``; relative twist Jacobian = WORLD Jacobians of tip minus base,
  moved to the base frame, then to the tip point (``v_p = v + ω × p``);
- J_L from the twist: ṅ = ω × n, ṁ = v_p × n + p × (ω × n), v_p the velocity of the point p of
  the end-effector line (direction n);
- joints whose Pinocchio velocity is not the chain-coordinate rate (spherical: angular velocity
  in the child frame; planar: linear velocity in the child frame) enter through the exact map
  E of ``PinocchioMap.velocity_basis`` (Jacobian columns J E); mimic joints through
  Pinocchio's mimic model (``mimic=True``), whose leader column already holds the sum.

``kinematics_feed(buffer)`` is the hook of cgactl's compiled step
(:mod:`cgactl.control.compiled.task_feed`): the same Pinocchio calls, their results read from
Pinocchio's own arrays and written into a preallocated buffer in one compiled call, bit for bit
what ``kinematics(q)`` returns.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin
from numba import njit
from numpy.typing import NDArray

from cgactl.chain.from_pinocchio import PinocchioMap, chain_path
from cgactl.chain.result import ChainKinematics
from cgactl.chain.validation import end_effector_line, end_effector_point
from cgactl.validation import real_array

FloatArray = NDArray[np.float64]


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@njit(cache=True)
def _relative_twist(
    R: FloatArray, t: FloatArray, J_rel: FloatArray, p_bt: FloatArray
) -> tuple[FloatArray, FloatArray]:  # pragma: no cover - compiled
    """Relative twist columns ``J_rel (6, dof)`` (world frame, at the world origin) of the tip
    w.r.t. a base at (R, t): the tip-origin velocity and angular velocity in base coordinates,
    v_t = Rᵀ(v + ω × t) + ω_b × p_bt, ω_b = Rᵀ ω."""
    dof = J_rel.shape[1]
    v_t = np.empty((3, dof))
    w_b = np.empty((3, dof))
    for j in range(dof):
        v = J_rel[:3, j]
        w = J_rel[3:, j]
        vo = np.array(
            [
                v[0] + w[1] * t[2] - w[2] * t[1],
                v[1] + w[2] * t[0] - w[0] * t[2],
                v[2] + w[0] * t[1] - w[1] * t[0],
            ]
        )
        wb = R.T @ w
        vb = R.T @ vo
        w_b[:, j] = wb
        v_t[0, j] = vb[0] + wb[1] * p_bt[2] - wb[2] * p_bt[1]
        v_t[1, j] = vb[1] + wb[2] * p_bt[0] - wb[0] * p_bt[2]
        v_t[2, j] = vb[2] + wb[0] * p_bt[1] - wb[1] * p_bt[0]
    return v_t, w_b


@njit(cache=True)
def _line_jacobians(
    R: FloatArray,
    p: FloatArray,
    v: FloatArray,
    w: FloatArray,
    ee_point: FloatArray,
    ee_direction: FloatArray,
    ee_line_point: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:  # pragma: no cover - compiled
    """From the tip pose (R, p) and the tip-origin twist columns (v, w) ``(3, dof)``:
    end-effector point, Plücker line (n, c × n), J_x = v + ω × (R e), and the line Jacobian
    ṅ = ω × n, ṁ = v_c × n + c × ṅ (v_c the velocity of the line point c). Plain vector
    algebra, one compiled call instead of ~20 small numpy calls."""
    dof = v.shape[1]
    r = R @ ee_point
    x = r + p
    n = R @ ee_direction
    c = R @ ee_line_point + p
    rc = c - p
    line = np.empty(6)
    line[:3] = n
    line[3] = c[1] * n[2] - c[2] * n[1]
    line[4] = c[2] * n[0] - c[0] * n[2]
    line[5] = c[0] * n[1] - c[1] * n[0]
    J_x = np.empty((3, dof))
    J_L = np.empty((6, dof))
    for j in range(dof):
        wx, wy, wz = w[0, j], w[1, j], w[2, j]
        J_x[0, j] = v[0, j] + wy * r[2] - wz * r[1]
        J_x[1, j] = v[1, j] + wz * r[0] - wx * r[2]
        J_x[2, j] = v[2, j] + wx * r[1] - wy * r[0]
        vc0 = v[0, j] + wy * rc[2] - wz * rc[1]
        vc1 = v[1, j] + wz * rc[0] - wx * rc[2]
        vc2 = v[2, j] + wx * rc[1] - wy * rc[0]
        nd0 = wy * n[2] - wz * n[1]
        nd1 = wz * n[0] - wx * n[2]
        nd2 = wx * n[1] - wy * n[0]
        J_L[0, j], J_L[1, j], J_L[2, j] = nd0, nd1, nd2
        J_L[3, j] = vc1 * n[2] - vc2 * n[1] + c[1] * nd2 - c[2] * nd1
        J_L[4, j] = vc2 * n[0] - vc0 * n[2] + c[2] * nd0 - c[0] * nd2
        J_L[5, j] = vc0 * n[1] - vc1 * n[0] + c[0] * nd1 - c[1] * nd0
    return x, line, J_x, J_L


class PinocchioKinematics:
    """Pose and Jacobians of base frame → tip frame by Pinocchio (see the module docstring).

    ``ee_point`` [m] and ``ee_line`` (Plücker (n, m)) are in the tip frame, defaults the tip
    origin and its z axis, validated exactly as by SerialChain (finite; |n| = 1 and n·m = 0).
    ``tip_type``/``base_type`` pick a frame among several of the same name (body, joint,
    fixed, op, sensor).
    """

    def __init__(
        self,
        model: Any,
        tip_frame: str,
        base_frame: str | None = None,
        *,
        tip_type: str | None = None,
        base_type: str | None = None,
        ee_point: Any = None,
        ee_line: Any = None,
    ) -> None:
        path = chain_path(model, tip_frame, base_frame, tip_type=tip_type, base_type=base_type)
        self.model = model
        self.data = model.createData()
        self.tip_id = path.tip
        self.base_id = None if base_frame is None else path.base
        self.map = PinocchioMap(path.joints, np.array(pin.neutral(model), dtype=float),
                                path.coordinates)  # fmt: skip
        self.columns = np.array(self.map.columns)
        self._coupled = path.coupled  # a mimic joint on the path
        self._basis = not self.map.identity_basis  # J E needed (spherical, planar joints)
        self.dof = len(path.coordinates)
        self.joint_names = tuple(c.name for c in path.coordinates)
        self.ee_point = np.zeros(3) if ee_point is None else end_effector_point(ee_point)
        line = np.array([0, 0, 1.0, 0, 0, 0]) if ee_line is None else end_effector_line(ee_line)
        self.ee_direction = line[:3]
        self.ee_line_point = _cross(line[:3], line[3:])  # closest point to the tip origin

    def kinematics(self, q: Any, q_full: Any = None) -> ChainKinematics:
        """ChainKinematics at chain coordinates q ``(dof,)`` (other joints from ``q_full``)."""
        q = real_array(q, "q", (self.dof,), expected=f"({self.dof},)")
        model, data = self.model, self.data
        q_pin = self.map.to_pinocchio(q, q_full)
        pin.computeJointJacobians(model, data, q_pin)
        o_M_t = pin.updateFramePlacement(model, data, self.tip_id)
        if self.base_id is None:
            b_M_t = o_M_t
            J = pin.getFrameJacobian(model, data, self.tip_id, pin.LOCAL_WORLD_ALIGNED).reshape(
                6, -1
            )
            J = J[:, self.columns]
            if self._basis:
                J = J @ self.map.velocity_basis(q)
            v_t, w = J[:3], J[3:]  # velocity of the tip origin, angular velocity
        else:
            o_M_b = pin.updateFramePlacement(model, data, self.base_id)
            b_M_t = o_M_b.inverse() * o_M_t
            J_t = pin.getFrameJacobian(model, data, self.tip_id, pin.WORLD).reshape(6, -1)
            J_b = pin.getFrameJacobian(model, data, self.base_id, pin.WORLD).reshape(6, -1)
            J_rel = (J_t - J_b)[:, self.columns]  # relative twist at the world origin
            if self._basis:
                J_rel = np.ascontiguousarray(J_rel @ self.map.velocity_basis(q))
            R, t = o_M_b.rotation, o_M_b.translation
            v_t, w = _relative_twist(R, t, J_rel, b_M_t.translation)
        pose = b_M_t.homogeneous
        x, line, J_x, J_L = _line_jacobians(
            np.ascontiguousarray(pose[:3, :3]),
            pose[:3, 3].copy(),
            np.ascontiguousarray(v_t),
            np.ascontiguousarray(w),
            self.ee_point,
            self.ee_direction,
            self.ee_line_point,
        )
        return ChainKinematics(pose=pose, position=x, line=line, J_x=J_x, J_L=J_L, J_w=w)

    def kinematics_feed(self, buffer: FloatArray) -> Callable[[FloatArray], None] | None:
        """The compiled step's hook (:mod:`cgactl.control.compiled.task_feed`): ``fill(q)`` writes
        :meth:`kinematics` at chain coordinates q ``(dof,)`` into ``buffer``
        ``(25 + 12·dof,)`` (pose 16 | position 3 | line 6 | [J_x; J_w] 6·dof | J_L 6·dof):
        the same Pinocchio calls and arithmetic, no Python objects per step beyond
        Pinocchio's own. None for chains with a velocity basis (spherical, planar joints) or
        a mimic joint on the path (the Python loop runs them)."""
        model, data, tip, base = self.model, self.data, self.tip_id, self.base_id
        coords = self.map.coordinates
        extended = [int(model.joints[c.joint_id].idx_vExtended) for c in coords]
        if self._basis or self._coupled or extended != list(self.columns):
            return None
        below = () if base is None else tuple(model.supports[model.frames[base].parentJoint])
        above = tuple(model.supports[model.frames[tip].parentJoint])
        index = np.array([list(self.columns), [c.joint_id in above for c in coords],
                          [c.joint_id in below for c in coords]], dtype=np.int64)  # fmt: skip
        ee = np.concatenate([self.ee_point, self.ee_direction, self.ee_line_point])
        scatter = all(joint.coding.nq == 1 for joint in self.map.joints)
        q_pin = np.array(self.map.neutral, dtype=np.float64)
        at = np.array([c.idx_q for c in coords], dtype=np.int64)
        J_world = data.J  # a view of Pinocchio's joint Jacobians, refreshed by each call
        R_t, p_t = data.oMf[tip].rotation, data.oMf[tip].translation  # views, likewise
        R_b, p_b = (np.empty((0, 3)), np.empty(0)) if base is None else (
            data.oMf[base].rotation, data.oMf[base].translation)  # fmt: skip

        def fill(q: FloatArray) -> None:
            if scatter:
                q_pin[at] = q
                pin.computeJointJacobians(model, data, q_pin)
            else:  # continuous joints: (cos, sin) as kinematics() builds them
                pin.computeJointJacobians(model, data, self.map.to_pinocchio(q))
            pin.updateFramePlacement(model, data, tip)
            if base is None:
                J = pin.getFrameJacobian(model, data, tip, pin.LOCAL_WORLD_ALIGNED)
                _feed(J, R_t, p_t, R_b, p_b, index, ee, buffer)
                return
            pin.updateFramePlacement(model, data, base)
            _feed(J_world, R_t, p_t, R_b, p_b, index, ee, buffer)

        return fill

    def task_feed(
        self, tasks: Any, max_dim: int, kinematics: FloatArray, values: FloatArray,
        ref: FloatArray,
    ) -> Callable[[FloatArray, float], None] | str:  # fmt: skip
        """The compiled task-list step's hook (:mod:`cgactl.control.compiled.task_feed`):
        ``fill(q, t)`` writes :meth:`kinematics` into ``kinematics`` as :meth:`kinematics_feed`
        does, then the compiled Euclidean twins (:mod:`baselines.twins`) of ``tasks``
        at time t [s] and the reference sample in ``ref`` into ``values``; or why it cannot."""
        if type(self).evaluate_task is not PinocchioKinematics.evaluate_task:
            return f"{type(self).__name__} overrides evaluate_task"
        from cgactl.baselines.twins import compiled_twins, twin_rows

        rows = twin_rows(tasks, self.dof)
        if isinstance(rows, str):
            return rows
        evaluate_twins = compiled_twins()
        fill = self.kinematics_feed(kinematics)
        if fill is None:
            return "its chain has a velocity basis or a mimic joint (no kinematics feed)"

        def fill_tasks(q: FloatArray, t: float) -> None:
            fill(q)
            evaluate_twins(rows, q, t, ref, kinematics, values, max_dim)

        return fill_tasks

    def evaluate_task(self, task: Any, state: Any) -> Any:
        """The controllers' hook for tasks on this provider: the Euclidean twin of ``task``
        (:mod:`baselines.twins`, no cgactl algebra) at a
        :class:`cgactl.control.tasks.TaskInput` built from :meth:`kinematics`."""
        from cgactl.baselines.twins import evaluate_twin

        return evaluate_twin(task, state)


@njit(cache=True)
def _feed(
    J: FloatArray, R_t: FloatArray, p_t: FloatArray, R_b: FloatArray, p_b: FloatArray,
    index: NDArray[np.int64], ee: FloatArray, out: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """:meth:`PinocchioKinematics.kinematics` after Pinocchio's calls, into the packed buffer
    ``out`` (pose 16 | position 3 | line 6 | [J_x; J_w] 6·dof | J_L 6·dof).

    ``index`` ``(3, dof)``: the chain's Jacobian columns and whether each joint supports the
    tip and the base frame; ``ee``: end-effector point, direction and line point (tip frame).
    Root base (``R_b`` empty): J is the tip's LOCAL_WORLD_ALIGNED frame Jacobian and the pose
    the tip placement (R_t, p_t). Base frame: J is Pinocchio's joint Jacobians ``data.J``
    (WORLD), whose columns on a frame's support are that frame's WORLD Jacobian (zero
    elsewhere), so tip minus base on the chain's columns is (column or 0) − (column or 0); the
    pose is oMb⁻¹ oMt as Pinocchio's SE3 product computes it (Rᵀ, −Rᵀp, then the product)."""
    dof = index.shape[1]
    pose = np.zeros((4, 4))
    pose[3, 3] = 1.0
    if R_b.shape[0] == 0:
        pose[:3, :3] = R_t
        pose[:3, 3] = p_t
        v_t = np.empty((3, dof))
        w = np.empty((3, dof))
        for j in range(dof):
            for i in range(3):
                v_t[i, j] = J[i, index[0, j]]
                w[i, j] = J[3 + i, index[0, j]]
    else:
        for i in range(3):
            back = -(R_b[0, i] * p_b[0] + R_b[1, i] * p_b[1] + R_b[2, i] * p_b[2])
            for c in range(3):
                pose[i, c] = R_b[0, i] * R_t[0, c] + R_b[1, i] * R_t[1, c] + R_b[2, i] * R_t[2, c]
            pose[i, 3] = (R_b[0, i] * p_t[0] + R_b[1, i] * p_t[1] + R_b[2, i] * p_t[2]) + back
        J_rel = np.empty((dof, 6)).T  # column-major, as Pinocchio's frame Jacobians
        for j in range(dof):
            for i in range(6):
                x = J[i, index[0, j]]
                J_rel[i, j] = (x if index[1, j] else 0.0) - (x if index[2, j] else 0.0)
        v_t, w = _relative_twist(R_b, p_b, J_rel, pose[:3, 3].copy())
    x, line, J_x, J_L = _line_jacobians(
        np.ascontiguousarray(pose[:3, :3]), pose[:3, 3].copy(), v_t, w, ee[:3], ee[3:6], ee[6:],
    )  # fmt: skip
    out[:16] = pose.ravel()
    out[16:19] = x
    out[19:25] = line
    split = 25 + 6 * dof
    out[25:split].reshape(6, dof)[:3] = J_x
    out[25:split].reshape(6, dof)[3:] = w
    out[split:].reshape(6, dof)[:] = J_L
