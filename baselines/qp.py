"""QP differential-IK baseline controller: the law's task solved as a box-constrained QP.

The solver itself (OSQP set up once and warm-started, or any qpsolvers backend) is
:class:`baselines.qp_solver.QPDifferentialIK`; it is re-exported here.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.baselines.qp_common import controller_limits
from cgactl.baselines.qp_fast import fast_path
from cgactl.baselines.qp_solver import SOLVER_INFINITY, QPDifferentialIK, velocity_bounds
from cgactl.control import ControlOutput, SolveInfo, manipulability
from cgactl.control.compiled import active_path
from cgactl.control.controller import control_output
from cgactl.errors import InvalidInputError
from cgactl.validation import real_array

if TYPE_CHECKING:
    from cgactl.chain.result import ChainKinematics
    from cgactl.control import KinematicsProvider, TaskLaw
    from cgactl.control.compiled.integrate import LoopRun
    from cgactl.control.references import ReferenceSample

FloatArray = NDArray[np.float64]

__all__ = ["SOLVER_INFINITY", "QPController", "QPDifferentialIK", "velocity_bounds"]


class QPController:
    """Controller contract (``name``, ``dof``, ``step``) solving the law's task as a QP.

    Each step builds the task ``(J, v) = law.task(kinematics(q), ref)`` (the same errors,
    gains and feed-forward as the CGA and Pinocchio controllers) and solves it with
    :class:`QPDifferentialIK` under hard position limits ``lower``/``upper`` [rad or m] over one
    control period ``dt`` [s] and joint velocity limits ``velocity_limit`` [unit/s] (scalars or
    ``(dof,)``). The law's pseudo-inverse is not used: the QP's Tikhonov weight
    ``regularization`` ε is a constant Tikhonov weight (``(JᵀJ + εI)⁻¹Jᵀ = Jᵀ(JJᵀ + εI)⁻¹``), not
    the adaptive damping of eq. 43, so ``ControlOutput.alpha`` is 0 and metrics such as the
    share of damped steps mean the same for every method. The limits hold exactly for the
    zero-order-hold loop ``q + dt·q̇``; RK4 stages use the same per-period bounds.

    ``qp_options`` go to :class:`QPDifferentialIK` (``eps_abs``, ``refine``, ``solver_options``…).

    Raises :class:`InvalidInputError` for a ``"priority"`` law (not one least-squares task),
    and, from :meth:`step`, :class:`JointLimitError` when q is outside the limits and
    :class:`QPSolveError` when the solver fails.
    """

    def __init__(
        self,
        kinematics: KinematicsProvider,
        law: TaskLaw,
        lower: ArrayLike,
        upper: ArrayLike,
        velocity_limit: ArrayLike,
        dt: float,
        *,
        solver: str = "osqp",
        regularization: float = 1e-6,
        name: str = "qp",
        **qp_options: Any,
    ) -> None:
        if law.combination == "priority":
            raise InvalidInputError(
                "the QP baseline solves one weighted least-squares task and cannot express the "
                "'priority' combination; use TaskLaw(combination='stacked') (or 'position', "
                "'orientation')"
            )
        self.kinematics = kinematics
        self.law = law
        self.name = name
        dof = int(kinematics.dof)
        self.lower, self.upper, self.velocity_limit, self.dt = controller_limits(
            list(kinematics.joint_names), lower, upper, velocity_limit, dt
        )
        self.qp = QPDifferentialIK(
            dof,
            solver=solver,
            regularization=regularization,
            joint_names=list(kinematics.joint_names),
            **qp_options,
        )
        limits = (self.lower, self.upper, self.velocity_limit, self.dt)
        self._fast = fast_path(kinematics, law, self.qp, limits, self.python_step)

    @property
    def dof(self) -> int:
        """Number of joints."""
        return self.qp.n

    def __repr__(self) -> str:
        return f"QPController(name={self.name!r}, dof={self.dof}, solver={self.qp.solver!r})"

    def check_q(self, q: ArrayLike) -> FloatArray:
        """Validate a configuration: shape ``(dof,)`` and finite."""
        return real_array(q, "q", (self.dof,), expected=f"({self.dof},)")

    def velocity(
        self, q: FloatArray, ref: ReferenceSample
    ) -> tuple[FloatArray, ChainKinematics, SolveInfo]:
        """``(q̇, kinematics, SolveInfo)`` at configuration q for the reference sample ref (on
        the fast path when :meth:`step` would take it)."""
        if self._fast is not None and active_path() != "python":
            solved = self._fast.velocity(q, ref)
            if solved is not None:
                return solved
        return self.python_velocity(q, ref)

    def python_velocity(
        self, q: FloatArray, ref: ReferenceSample
    ) -> tuple[FloatArray, ChainKinematics, SolveInfo]:
        """:meth:`velocity` through the Python objects (the readable reference path)."""
        kin = self.kinematics.kinematics(q)
        task = self.law.task(kin, ref)
        qp = self.qp
        lb, ub = velocity_bounds(
            q, self.lower, self.upper, self.velocity_limit, self.dt,
            joint_names=qp.joint_names, limit_tolerance=qp.limit_tolerance,
        )  # fmt: skip
        qdot = qp.solve_box(task.J, task.v, lb, ub)
        measure = task.J_x if self.law.h_measure == "position" else task.J_independent
        # α is the adaptive (eq. 43) damping: none here; ε is in self.qp.regularization
        return qdot, kin, SolveInfo(task, 0.0, manipulability(measure))

    def step(self, t: float, q: ArrayLike, ref: ReferenceSample) -> ControlOutput:
        """Evaluate the QP law at time t [s], configuration q and reference sample ref: on the
        fast path (:mod:`baselines.qp_fast`) when there is one and the path in force is not
        ``"python"``, else (and for any step the fast path hands back) :meth:`python_step`."""
        if self._fast is not None and active_path() != "python":
            out = self._fast.step(t, q, ref)
            if out is not None:
                return out
        return self.python_step(t, q, ref)

    def compiled_run(
        self, reference: Any, q0: FloatArray, dt: float, n: int, integrator: str
    ) -> LoopRun | None:
        """The closed loop of :func:`cgactl.control.simulate` on the fast path (n samples at
        period dt [s]), or None (no fast path, RK4, a reference without a compiled form)."""
        if self._fast is None:
            return None
        return self._fast.run(reference, q0, dt, n, integrator)

    def python_step(self, t: float, q: ArrayLike, ref: ReferenceSample) -> ControlOutput:
        """:meth:`step` through the Python objects (the readable reference path)."""
        q_arr = self.check_q(q)
        start = time.perf_counter()
        qdot, kin, info = self.python_velocity(q_arr, ref)
        elapsed = time.perf_counter() - start
        return control_output(t, qdot, kin, info, self.law.h_measure, elapsed)
