"""QP differential-IK baseline controller: the law's task list solved as a box-constrained QP.

:class:`QPController` is the task-list QP (:class:`baselines.qp_tasks.TaskQPController`) over
the law's own task list (:func:`cgactl.control.tasks.from_law.law_stack`: the position task with
k1 and the direction or line task with k2, the one the combination leaves out a monitor), so
one QP assembly, one active-set refinement and one fast path serve both. The box-only solver
of the IK loop, :class:`baselines.qp_solver.QPDifferentialIK`, is re-exported here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from numpy.typing import ArrayLike

from cgactl.baselines.qp_constrained import ConstrainedQP
from cgactl.baselines.qp_solver import SOLVER_INFINITY, QPDifferentialIK, velocity_bounds
from cgactl.baselines.qp_tasks import TaskQPController
from cgactl.control.law import TaskLaw
from cgactl.control.tasks.from_law import law_stack
from cgactl.errors import InvalidInputError

if TYPE_CHECKING:
    from cgactl.control import KinematicsProvider

__all__ = ["SOLVER_INFINITY", "QPController", "QPDifferentialIK", "velocity_bounds"]


class QPController(TaskQPController):
    """Controller contract (``name``, ``dof``, ``step``) solving the law's task as a QP.

    Each step solves ``min ½‖J q̇ − v‖² + ½ε‖q̇‖²`` for the law's task ``(J, v)`` (the same
    errors, gains and feed-forward as the CGA and Pinocchio controllers) under hard position
    limits ``lower``/``upper`` [rad or m] over one control period ``dt`` [s] and joint velocity
    limits ``velocity_limit`` [unit/s] (scalars or ``(dof,)``). The law's pseudo-inverse is not
    used: the QP's weight ``regularization`` ε is a constant Tikhonov weight
    (``(JᵀJ + εI)⁻¹Jᵀ = Jᵀ(JJᵀ + εI)⁻¹``), not the adaptive damping of eq. 43, so
    ``ControlOutput.alpha`` is 0 and metrics such as the share of damped steps mean the same
    for every method. The limits hold exactly for the zero-order-hold loop ``q + dt·q̇``; RK4
    stages use the same per-period bounds. ``ControlOutput.residuals`` holds the position and
    orientation tasks' residuals.

    ``qp_options`` go to the QP backend (``eps_abs``, ``refine``, ``solver_options``…;
    :class:`~baselines.qp_constrained.ConstrainedQP`). ``tracking_law`` is the TaskLaw given;
    ``law`` is its task list.

    Raises :class:`InvalidInputError` for a law that is not a TaskLaw or a ``"priority"`` law
    (not one least-squares task), and, from :meth:`step`, :class:`JointLimitError` when q is
    outside the limits and :class:`QPSolveError` when the solver fails.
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
        if not isinstance(law, TaskLaw):
            raise InvalidInputError(f"law must be a TaskLaw, got {type(law).__name__}")
        if law.combination == "priority":
            raise InvalidInputError(
                "the QP baseline solves one weighted least-squares task and cannot express the "
                "'priority' combination; use TaskLaw(combination='stacked') (or 'position', "
                "'orientation')"
            )
        #: the TaskLaw this controller solves (``law`` is its task list)
        self.tracking_law = law
        super().__init__(
            kinematics, law_stack(law), lower, upper, velocity_limit, dt, solver=solver,
            regularization=regularization, name=name, **qp_options,
        )  # fmt: skip

    @property
    def qp(self) -> ConstrainedQP:
        """The QP of the law's task (one level, no constraint rows but the box)."""
        return self.level_qps([], 0)[0]

    def __repr__(self) -> str:
        return f"QPController(name={self.name!r}, dof={self.dof}, solver={self.solver!r})"
