"""IK to geometric primitives on Pinocchio: the damped least-squares loop of
:mod:`baselines.ik_loop` on the stacked residuals of the tasks' Euclidean twins
(:mod:`baselines.twins`, distances and cross products on Pinocchio's kinematics; no
cgactl algebra). The classical CLIK answer to "put the tool point on this plane".
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines.ik_loop import LoopSettings, pinned_damped_step, solve_with_restarts
from cgactl.baselines.pinocchio_kinematics import PinocchioKinematics
from cgactl.baselines.twins import evaluate_twin
from cgactl.control.tasks import TaskInput, ToolSource
from cgactl.ik import TASK_TOLERANCE, IKResult, wrap_angles

FloatArray = NDArray[np.float64]


class PinocchioTaskIK:
    """``solve_tasks(tasks, seed, restarts) -> IKResult`` base frame → tip frame of a Pinocchio
    model (tool point and line ``ee_point``/``ee_line`` in the tip frame), converged when
    every residual row is within ``settings.tolerance`` (default 1e-6, in each task's unit)."""

    def __init__(
        self,
        model: Any,
        tip_frame: str,
        base_frame: str | None,
        lower: Any,
        upper: Any,
        settings: LoopSettings | None = None,
        *,
        ee_point: Any = None,
        ee_line: Any = None,
    ) -> None:
        self.kinematics = PinocchioKinematics(
            model, tip_frame, base_frame, ee_point=ee_point, ee_line=ee_line
        )
        self.source = ToolSource(self.kinematics)
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self.continuous = np.isinf(self.lower) & np.isinf(self.upper)
        self.settings = settings or LoopSettings(tolerance=TASK_TOLERANCE)

    def residual(self, tasks: Sequence[Any], q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(r (m,), J (m, dof))``: the twins' stacked residuals and Jacobians at q."""
        state = TaskInput(q, self.kinematics.kinematics(q), None, 0.0, self.source)
        values = [evaluate_twin(task, state) for task in tasks]
        return (
            np.concatenate([v.residual for v in values]),
            np.vstack([v.jacobian for v in values]),
        )

    def solve_tasks(self, tasks: Sequence[Any], seed: Any, restarts: Any) -> IKResult:
        """Solve from ``seed``, then each row of ``restarts (R, dof)`` while the last failed;
        ``residual`` of the result: the stacked residual reached."""

        def evaluate(q: FloatArray) -> tuple[FloatArray, FloatArray]:
            r, J = self.residual(tasks, q)
            return -r, J  # the loop's e is target − current

        def step(J: FloatArray, e: FloatArray, lam: float, q: FloatArray) -> FloatArray:
            return pinned_damped_step(J, e, lam, q, self.lower, self.upper, self.settings.max_step)

        seed = np.asarray(seed, dtype=np.float64)
        starts = np.asarray(restarts, dtype=np.float64).reshape(-1, seed.shape[0])
        result = solve_with_restarts(
            evaluate, step, seed, starts, self.lower, self.upper, self.settings
        )
        residual = self.residual(tasks, result.q)[0]
        q = wrap_angles(result.q, self.continuous)
        return IKResult(q, result.converged, result.iterations, result.restarts, residual)
