"""pink, the external QP-IK peer: its ``solve_ik`` iterated to a target pose.

Each iteration is one call of ``pink.solve_ik`` on a ``FrameTask`` of the tip frame (position
and orientation cost 1, gain 1, ``dt`` = 1 so that a step is a full Gauss–Newton step of the
task) with pink's ``ConfigurationLimit`` (its default gain 0.5), followed by
``Configuration.integrate_inplace``. An attempt stops on the same test as every method (every
position axis [m] and rotation axis [rad] of the base-frame pose error within the tolerance),
after ``iterations`` steps, or when the error has not dropped below 99 % of its best value for
``patience`` steps (pink has no step refusal to tell that it is stuck), or when pink's QP
reports no solution. Restarts as for every
method. pink is imported when the solver is built: it comes with ``pip install 'cgactl[bench]'``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines.errors import MissingDependencyError
from cgactl.chain.from_pinocchio import PinocchioMap, chain_path, frame_id
from cgactl.ik import DEFAULT_TOLERANCE, IKResult, pose_error, wrap_angles

FloatArray = NDArray[np.float64]


def import_pink() -> Any:
    """The ``pink`` module, or :class:`MissingDependencyError` naming the extra to install."""
    try:
        import pink
    except ImportError as exc:
        raise MissingDependencyError("pink", "pin-pink", "bench") from exc
    return pink


class PinkIK:
    """pink IK base frame → tip frame of a Pinocchio model, in chain coordinates.

    Args:
        model: Pinocchio model whose base frame is fixed to its root (the pink task is in the
            world frame; the target is moved there by the constant root → base placement).
        tip_frame, base_frame: frame names.
        lower, upper: ``(dof,)`` limits [rad or m] (±inf for continuous joints).
        iterations: pink steps per attempt; ``patience`` steps without progress end it.
        tolerance: [m and rad] on every axis. ``solver``: pink's QP backend.
        damping: pink's ``solve_ik`` damping (its default 1e-12).
    """

    def __init__(
        self,
        model: Any,
        tip_frame: str,
        base_frame: str | None,
        lower: Any,
        upper: Any,
        *,
        iterations: int = 100,
        patience: int = 10,
        tolerance: float = DEFAULT_TOLERANCE,
        solver: str = "daqp",
        damping: float = 1e-12,
    ) -> None:
        pink = import_pink()
        import pinocchio as pin
        from pink.limits import ConfigurationLimit
        from pink.tasks import FrameTask

        self._pin = pin
        self._solve_ik = pink.solve_ik
        self._no_solution = pink.exceptions.NoSolutionFound
        path = chain_path(model, tip_frame, base_frame)
        self.map = PinocchioMap(
            path.joints, np.array(pin.neutral(model), dtype=float), path.coordinates
        )
        self.dof = len(path.coordinates)
        self.model = model
        self.tip_frame = tip_frame
        self.tip_id = frame_id(model, tip_frame)
        data = model.createData()
        pin.framesForwardKinematics(model, data, pin.neutral(model))
        self.root_from_base = (
            pin.SE3.Identity() if base_frame is None else data.oMf[frame_id(model, base_frame)]
        )
        self.base_from_root = self.root_from_base.inverse()
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self.continuous = np.isinf(self.lower) & np.isinf(self.upper)
        self.iterations = iterations
        self.patience = patience
        self.tolerance = tolerance
        self.solver = solver
        self.damping = damping
        self.configuration = pink.Configuration(model, data, pin.neutral(model))
        self.task = FrameTask(tip_frame, position_cost=1.0, orientation_cost=1.0, gain=1.0)
        self.limits = [ConfigurationLimit(model)]

    def _error(self, target: FloatArray) -> FloatArray:
        tip = self.configuration.data.oMf[self.tip_id]
        pose = np.ascontiguousarray((self.base_from_root * tip).homogeneous)
        pos, rot = pose_error(target, pose)
        return np.concatenate([pos, rot])

    def solve(self, target: Any, seed: Any, restarts: Any) -> IKResult:
        """Solve for the 4×4 base → tip ``target`` from ``seed``, then the ``restarts`` rows."""
        pin = self._pin
        target = np.ascontiguousarray(target, dtype=np.float64)
        self.task.set_target(self.root_from_base * pin.SE3(target))
        starts = np.asarray(restarts, dtype=np.float64).reshape(-1, self.dof)
        configuration = self.configuration
        total = 0
        attempt = 0
        e = np.full(6, np.inf)
        for attempt in range(starts.shape[0] + 1):
            start = np.asarray(seed, dtype=np.float64) if attempt == 0 else starts[attempt - 1]
            start = np.minimum(np.maximum(start, self.lower), self.upper)
            configuration.update(self.map.to_pinocchio(start))
            e = self._error(target)
            best, stalled = float(e @ e), 0
            for _ in range(self.iterations):
                if np.abs(e).max() <= self.tolerance:
                    break
                total += 1
                try:
                    velocity = self._solve_ik(
                        configuration,
                        [self.task],
                        1.0,
                        self.solver,
                        damping=self.damping,
                        limits=self.limits,
                        safety_break=False,
                    )
                except self._no_solution:
                    break  # pink's QP failed at this configuration: end the attempt
                configuration.integrate_inplace(velocity, 1.0)
                e = self._error(target)
                err = float(e @ e)
                if err < 0.99 * best:
                    best, stalled = err, 0
                else:
                    stalled += 1
                    if stalled >= self.patience:
                        break
            if np.abs(e).max() <= self.tolerance:
                break
        q = self.map.from_pinocchio(configuration.q)
        return IKResult(
            wrap_angles(q, self.continuous),
            bool(np.abs(e).max() <= self.tolerance),
            total,
            attempt,
        )
