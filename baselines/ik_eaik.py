"""EAIK (the ``ik-peers`` extra) as an IK method: every analytic solution of a chain with a
known decomposition (6R arms such as the UR family), the one inside the limits nearest the seed.

The chain is given to EAIK as its joint axes and points on them at q = 0 in the base frame
(``H``, ``P``) and the tip's rotation, read from Pinocchio's model; a chain EAIK cannot
decompose (redundant arms, a prismatic or helical joint, no known subproblem split) raises
:class:`baselines.errors.ChainNotSupportedError` with the reason. Each solution's angles are
moved by whole turns into the limits, nearest the seed; least-squares solutions (EAIK's
``is_LS``: the pose is not reached) are dropped. Iterations are recorded as 0, restarts as 0.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines.errors import ChainNotSupportedError
from cgactl.baselines.ik_peers import import_peer
from cgactl.chain.from_pinocchio import chain_path, frame_id
from cgactl.ik import IKResult

FloatArray = NDArray[np.float64]
METHOD = "eaik"


def axes_at_zero(
    model: Any, tip_frame: str, base_frame: str
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(H (dof, 3), P (dof + 1, 3), R (3, 3))``: unit joint axes and the offsets between
    points on consecutive axes (base → axis 1, ..., axis n → tip) [m] in the base frame at
    q = 0, and the tip's rotation there; ChainNotSupportedError for a joint that is not a
    revolute one with its own coordinate."""
    import pinocchio as pin

    path = chain_path(model, tip_frame, base_frame)
    data = model.createData()
    q0 = pin.neutral(model)
    J = pin.computeJointJacobians(model, data, q0)  # world frame, at the world origin
    pin.framesForwardKinematics(model, data, q0)
    base = data.oMf[frame_id(model, base_frame)]
    tip = base.inverse() * data.oMf[frame_id(model, tip_frame)]
    R_b, t_b = base.rotation, base.translation
    axes, points = [], []
    for k, screw in enumerate(path.screws):
        if screw.kind != "revolute" or screw.sign != 1.0 or screw.coordinate != k:
            raise ChainNotSupportedError(
                METHOD, f"joint {screw.name!r} is not a revolute joint with its own coordinate"
            )
        v, w = J[:3, screw.column], J[3:, screw.column]
        axes.append(R_b.T @ w)
        points.append(R_b.T @ (np.cross(w, v) - t_b))  # the axis point nearest the world origin
    H = np.array(axes)
    corners = np.vstack([np.zeros(3), np.array(points), tip.translation])
    return H, np.diff(corners, axis=0), np.array(tip.rotation)


class EaikIK:
    """EAIK's analytic IK of base frame → tip frame of a Pinocchio model.

    Args:
        model: Pinocchio model (base frame fixed to the root); ``tip_frame``/``base_frame``.
        lower, upper: ``(dof,)`` joint limits [rad] (±inf: continuous).
    """

    def __init__(self, model: Any, tip_frame: str, base_frame: str, lower: Any, upper: Any) -> None:
        pybindings = import_peer("eaik.pybindings.EAIK", "eaik")
        H, P, R = axes_at_zero(model, tip_frame, base_frame)
        self.dof = H.shape[0]
        if self.dof > 6:
            raise ChainNotSupportedError(
                METHOD,
                f"{self.dof} joints: EAIK solves chains of at most 6 (a redundant arm "
                "needs joints fixed by hand)",
            )
        try:
            self._robot = pybindings.Robot(H.T, P.T, R, [], True)
        except (RuntimeError, ValueError) as exc:
            raise ChainNotSupportedError(METHOD, f"EAIK refuses the chain: {exc}") from exc
        if not self._robot.has_known_decomposition():
            raise ChainNotSupportedError(
                METHOD,
                f"no known decomposition (EAIK: {self._robot.get_kinematic_family()!r})",
            )
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)

    def forward(self, q: Any) -> FloatArray:
        """EAIK's base → tip 4×4 pose at q."""
        pose: FloatArray = np.asarray(self._robot.fwdkin(np.asarray(q, dtype=np.float64)))
        return pose

    def nearest_in_limits(self, solutions: FloatArray, seed: FloatArray) -> FloatArray | None:
        """The row of ``solutions`` (angles moved by whole turns towards the seed, then into
        the limits) inside the limits and nearest the seed (Euclidean), or None."""
        turn = 2.0 * math.pi
        q = solutions + turn * np.round((seed - solutions) / turn)
        q = np.where(q > self.upper, q - turn, q)
        q = np.where(q < self.lower, q + turn, q)
        inside = ((q >= self.lower) & (q <= self.upper)).all(axis=1)
        if not inside.any():
            return None
        q = q[inside]
        best: FloatArray = q[int(np.argmin(((q - seed) ** 2).sum(axis=1)))]
        return best

    def solve(self, target: Any, seed: Any, restarts: Any) -> IKResult:
        """Every analytic solution for the 4×4 base → tip ``target``; the one inside the
        limits nearest ``seed`` (``restarts`` unused). Not converged: no exact solution in the
        limits (q = the seed)."""
        seed = np.asarray(seed, dtype=np.float64)
        found = self._robot.calculate_IK(np.ascontiguousarray(target, dtype=np.float64))
        Q = np.asarray(found.Q, dtype=np.float64).reshape(-1, self.dof)
        exact = ~np.asarray(found.is_LS, dtype=bool).reshape(-1)
        q = self.nearest_in_limits(Q[exact], seed) if exact.any() else None
        if q is None:
            return IKResult(seed.copy(), False, 0, 0)
        return IKResult(q, True, 0, 0)
