"""The classical CLIK baseline: the damped least-squares IK iteration of :class:`cgactl.ik.CgaIK`
on Pinocchio's kinematics, in Python, written as a Pinocchio user would: per iteration
``computeJointJacobians`` + ``updateFramePlacement`` + ``getFrameJacobian(LOCAL_WORLD_ALIGNED)``
of the tip frame. The base frame must be fixed to the model's root (a reduced model whose
joints are the chain's); its constant placement turns the world pose and Jacobian into base
coordinates."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines.ik_loop import LoopSettings, pinned_damped_step, solve_with_restarts
from cgactl.chain.from_pinocchio import PinocchioMap, chain_path, frame_id
from cgactl.errors import InvalidInputError
from cgactl.ik import IKResult, pose_error_kernel, wrap_angles

FloatArray = NDArray[np.float64]


class PinocchioIK:
    """IK base frame → tip frame of a Pinocchio model in chain coordinates.

    Args:
        model: Pinocchio model; ``tip_frame``/``base_frame`` frame names (base None = root).
        lower, upper: ``(dof,)`` limits [rad or m], ±inf for continuous joints.
        settings: budget and damping (:class:`baselines.ik_loop.LoopSettings`).
    """

    def __init__(
        self,
        model: Any,
        tip_frame: str,
        base_frame: str | None,
        lower: Any,
        upper: Any,
        settings: LoopSettings | None = None,
    ) -> None:
        import pinocchio as pin

        path = chain_path(model, tip_frame, base_frame)
        base = 0 if base_frame is None else frame_id(model, base_frame)
        if model.frames[base].parentJoint != 0:
            raise InvalidInputError(
                f"base frame {base_frame!r} moves with joint "
                f"{model.names[model.frames[base].parentJoint]!r}: lock the joints above it "
                "(pinocchio.buildReducedModel)"
            )
        self._pin = pin
        self.model = model
        self.data = model.createData()
        self.map = PinocchioMap(
            path.joints, np.array(pin.neutral(model), dtype=float), path.coordinates
        )
        self.columns = np.array(self.map.columns)
        self.tip_id = frame_id(model, tip_frame)
        pin.framesForwardKinematics(model, self.data, pin.neutral(model))
        self.base_from_root = self.data.oMf[base].inverse()
        self._R = np.ascontiguousarray(self.base_from_root.rotation)
        self.dof = len(path.coordinates)
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self.continuous = np.isinf(self.lower) & np.isinf(self.upper)
        self.settings = settings or LoopSettings()
        self._base_is_root = bool(np.array_equal(self._R, np.eye(3)))
        self._error = pose_error_kernel()
        # Every chain joint one Pinocchio coordinate with the identity velocity basis (the
        # common case): the Pinocchio q is written in place; otherwise through the map.
        simple = self.map.identity_basis and all(j.coding.nq == 1 for j in self.map.joints)
        self._q_index: NDArray[np.int64] | None = None
        if simple:
            self._q_index = np.empty(self.dof, dtype=np.int64)
            for joint in self.map.joints:
                self._q_index[joint.coordinates[0]] = joint.idx_q
        self._q_pin = np.array(self.map.neutral, dtype=float)

    def step(self, J: FloatArray, e: FloatArray, lam: float, q: FloatArray) -> FloatArray:
        """Damped normal equations with limit pinning (the step of cgactl.ik)."""
        return pinned_damped_step(J, e, lam, q, self.lower, self.upper, self.settings.max_step)

    def evaluate(self, target: FloatArray, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Pose error against the base-frame ``target`` and ``[J_x; J_w]`` (6, dof) at q."""
        pin, model, data = self._pin, self.model, self.data
        if self._q_index is None:
            q_pin = self.map.to_pinocchio(q)
        else:
            q_pin = self._q_pin
            q_pin[self._q_index] = q
        pin.computeJointJacobians(model, data, q_pin)
        tip = pin.updateFramePlacement(model, data, self.tip_id)
        J = pin.getFrameJacobian(model, data, self.tip_id, pin.LOCAL_WORLD_ALIGNED)[:, self.columns]
        pose = np.ascontiguousarray((self.base_from_root * tip).homogeneous)
        e = np.empty(6)
        self._error(target, pose, e)
        if self._base_is_root:
            return e, J
        R = self._R
        return e, np.concatenate([R @ J[:3], R @ J[3:]])

    def solve(self, target: Any, seed: Any, restarts: Any) -> IKResult:
        """Solve for the 4×4 base → tip ``target`` from ``seed``, then the ``restarts`` rows."""
        target = np.ascontiguousarray(target, dtype=np.float64)
        result = solve_with_restarts(
            lambda q: self.evaluate(target, q),
            self.step,
            np.asarray(seed, dtype=np.float64),
            np.asarray(restarts, dtype=np.float64).reshape(-1, self.dof),
            self.lower,
            self.upper,
            self.settings,
        )
        return IKResult(
            wrap_angles(result.q, self.continuous),
            result.converged,
            result.iterations,
            result.restarts,
        )
