"""Iterated QP IK: each step of the damped least-squares IK iteration solves

    min_dq ½‖J dq − e‖² + ½ λ ‖dq‖²   s.t.  max(lower − q, −s) ≤ dq ≤ min(upper − q, s)

with :class:`baselines.qp_solver.QPDifferentialIK` (the joint limits as bounds, s the step
limit), on Pinocchio's kinematics; λ follows the schedule of :mod:`baselines.ik_loop`. The
damping enters as ``√λ I`` rows stacked under J, so the QP's own regularisation is 0. A QP the
backend cannot solve (nearly singular at tiny λ) counts as a refused step.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines.errors import QPSolveError
from cgactl.baselines.ik_loop import LoopSettings
from cgactl.baselines.ik_pinocchio import PinocchioIK
from cgactl.baselines.qp_solver import QPDifferentialIK

FloatArray = NDArray[np.float64]


class QPIK(PinocchioIK):
    """QP IK base frame → tip frame of a Pinocchio model in chain coordinates.

    Args: as :class:`baselines.ik_pinocchio.PinocchioIK`, plus ``solver``, the QP backend
    (``"daqp"``: exact active set, no state carried from one solve to the next).
    """

    def __init__(
        self,
        model: Any,
        tip_frame: str,
        base_frame: str | None,
        lower: Any,
        upper: Any,
        settings: LoopSettings | None = None,
        solver: str = "daqp",
    ) -> None:
        super().__init__(model, tip_frame, base_frame, lower, upper, settings)
        self.qp = QPDifferentialIK(self.dof, solver=solver, regularization=0.0)
        self._eye = np.eye(self.dof)
        self._zeros = np.zeros(self.dof)

    def step(self, J: FloatArray, e: FloatArray, lam: float, q: FloatArray) -> FloatArray:
        """The QP step at q (see the module docstring)."""
        s = self.settings.max_step
        lb = np.maximum(self.lower - q, -s)
        ub = np.minimum(self.upper - q, s)
        J_damped = np.concatenate([J, np.sqrt(lam) * self._eye])
        try:
            return self.qp.solve_bounded(J_damped, np.concatenate([e, self._zeros]), lb, ub)
        except QPSolveError:
            return self._zeros  # no step: refused like a step that does not help, λ grows
