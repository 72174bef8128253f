"""QP differential IK over a task list: the ``qp`` method of task studies.

Per control step (period ``dt``):

- equality tasks are least-squares costs ``½‖√w (J q̇ − (f − K e))‖²`` (the same residuals, gains
  and feed-forward as the pseudo-inverse controllers) plus the Tikhonov term ``½ε‖q̇‖²``;
  several priority levels are solved as a cascade of QPs (level k keeps the task velocities
  ``J_i q̇`` every higher level i < k reached, as independent equality rows: an orthonormal
  basis of their row space);
- inequalities ``h(q, t) ≥ 0`` are linear constraints on q̇ in velocity-damper form
  ``J q̇ ≥ f − γ h`` (h may shrink at most at the rate γ·h);
- joint position limits over one period and the joint speed limits are the velocity box
  (as in :class:`baselines.qp.QPController`).

``exact`` (default): the linearised damper holds for the continuous law but a zero-order-hold
step ``q_{k+1} = q_k + dt q̇`` moves along the curved constraint, so h(q_{k+1}) can come out
below the damper's bound by O(dt²|q̇|²) and, near an active constraint, below zero. The step is
therefore made exact for the discrete step: after the cascade, every inequality is evaluated
at the predicted ``(q_k + dt q̇, t_k + dt)``; where ``h(q_{k+1}) < (1 − γ dt) h(q_k)`` the row
is re-linearised there (Newton on ``c(q̇) = h(q_k + dt q̇, t_k + dt) − (1 − γ dt) h(q_k, t_k)``)
and the cascade solved again, until every ``c ≥ −tolerance``. Since ``1 − γ dt > 0``, a
feasible start then stays feasible step after step (``constraint_violation_max`` ≤ the
tolerance) under the zero-order hold.

Over a :class:`~cgactl.SerialChain` or a provider with a ``task_feed`` hook (Pinocchio's, with
the compiled Euclidean twins) whose stack has a compiled form, with the ``osqp`` backend,
:meth:`TaskQPController.step`, :meth:`~TaskQPController.velocity` and the closed loop of
:func:`cgactl.control.simulate` run on the fast path (:mod:`baselines.qp_task_fast`: compiled
tasks, rows and level QPs around the same OSQP problems) unless the path in force is
``"python"``; ``python_step``/``python_velocity`` are the readable reference path, and
``fast_path_reason`` says why a controller has no fast path.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.baselines.errors import QPSolveError
from cgactl.baselines.qp_common import controller_limits
from cgactl.baselines.qp_constrained import ConstrainedQP
from cgactl.baselines.qp_solver import velocity_bounds
from cgactl.baselines.qp_task_fast import TaskQPFastPath, fast_path
from cgactl.baselines.qp_task_rows import EXACT_TOLERANCE, HELD_RTOL, MAX_CORRECTIONS
from cgactl.control import ControlOutput, manipulability
from cgactl.control.compiled import active_path
from cgactl.control.controller import check_kinematics
from cgactl.control.references import check_sample
from cgactl.control.tasks import TaskStack, TaskValue, evaluate_tasks
from cgactl.control.tasks.controller import (
    diagnostic_task,
    evaluate_with,
    reference_offsets,
    solve_info,
    task_step,
)
from cgactl.errors import InvalidInputError
from cgactl.validation import real_array

if TYPE_CHECKING:
    from cgactl.chain.result import ChainKinematics
    from cgactl.control import KinematicsProvider, SolveInfo
    from cgactl.control.compiled.integrate import LoopRun
    from cgactl.control.references import ReferenceSample

FloatArray = NDArray[np.float64]


class TaskQPController:
    """Controller contract (``name``, ``dof``, ``check_q``, ``velocity``, ``step``) solving a
    :class:`~cgactl.control.tasks.TaskStack` as QPs (module docstring).

    Args: ``kinematics`` provider, ``law`` the task stack (its pseudo-inverse is not used),
    ``lower``/``upper`` [rad or m], ``velocity_limit`` [unit/s], ``dt`` [s], ``solver``,
    ``regularization`` ε, ``exact`` (the discrete-step correction), ``name``, and ``qp_options``
    for :class:`~baselines.qp_constrained.ConstrainedQP`.

    Attributes: ``corrections`` (how many re-linearisations the exact step needed so far),
    ``qps`` (one :class:`~baselines.qp_constrained.ConstrainedQP` per priority level, set up at
    the first step), ``fast_path_reason`` (empty when the fast path is available), and what the
    fast path reads: ``solver``, ``regularization``, ``all_tasks`` (tasks then monitors),
    ``task_names``, ``reference_offsets``, ``inequalities`` (indices of the inequality tasks)
    and their damper ``rates`` γ [1/s].
    """

    def __init__(
        self,
        kinematics: KinematicsProvider,
        law: TaskStack,
        lower: ArrayLike,
        upper: ArrayLike,
        velocity_limit: ArrayLike,
        dt: float,
        *,
        solver: str = "osqp",
        regularization: float = 1e-6,
        exact: bool = True,
        name: str = "qp",
        **qp_options: Any,
    ) -> None:
        if not isinstance(law, TaskStack):
            raise InvalidInputError(f"law must be a TaskStack, got {type(law).__name__}")
        self.kinematics = kinematics
        self.law = law
        self.name = name
        self.joint_names = list(kinematics.joint_names)
        self.lower, self.upper, self.velocity_limit, self.dt = controller_limits(
            self.joint_names, lower, upper, velocity_limit, dt
        )
        self.exact = exact
        self.solver = solver
        self.regularization = float(regularization)
        self.corrections = 0
        self._hook, self._source = evaluate_with(kinematics)
        self.all_tasks = (*law.tasks, *law.monitors)
        self.task_names = tuple(t.name for t in self.all_tasks)
        self.reference_offsets = reference_offsets(self.all_tasks)
        self.inequalities = [i for i, t in enumerate(law.tasks) if t.kind == "inequality"]
        self.rates = np.array([law.tasks[i].rate for i in self.inequalities])  # type: ignore[attr-defined]
        self._qp_args: dict[str, Any] = {
            "solver": solver, "regularization": regularization, **qp_options,
        }  # fmt: skip
        #: one QP per priority level, set up at the first step (when the level sizes are known)
        self.qps: list[ConstrainedQP] = []
        fast = fast_path(self)
        self._fast: TaskQPFastPath | None = None if isinstance(fast, str) else fast
        self.fast_path_reason = fast if isinstance(fast, str) else ""

    @property
    def dof(self) -> int:
        """Number of joints."""
        return int(self.kinematics.dof)

    def __repr__(self) -> str:
        return f"TaskQPController(name={self.name!r}, dof={self.dof}, law={self.law!r})"

    def check_q(self, q: ArrayLike) -> FloatArray:
        """Validate a configuration: shape ``(dof,)`` and finite."""
        return real_array(q, "q", (self.dof,), expected=f"({self.dof},)")

    def _cascade(
        self,
        levels: list[tuple[FloatArray, FloatArray]],
        lb: FloatArray,
        ub: FloatArray,
        G_ineq: FloatArray,
        g_ineq: FloatArray,
    ) -> FloatArray:
        """q̇ of the level QPs in priority order. Level k keeps what the levels above reached:
        the component of q̇ in the row space of their stacked Jacobians equals the previous
        level's (``V_rᵀ q̇ = V_rᵀ q̇_{k−1}`` with V_r an orthonormal basis of that row space, of
        rank r by an SVD with the 1e-10 relative cut; zero rows pad it to a fixed size), so the
        equality rows are independent however the tasks' rows depend on each other."""
        n = self.dof
        self.level_qps([J.shape[0] for J, _ in levels[:-1]], G_ineq.shape[0])
        held: list[FloatArray] = []
        qdot = np.zeros(n)
        infinite = np.full(g_ineq.size, np.inf)
        for k, (J, v) in enumerate(levels):
            rows = self.qps[k].m - G_ineq.shape[0]
            G_eq = np.zeros((rows, n))
            if held:
                _, s, Vt = np.linalg.svd(np.vstack(held), full_matrices=False)
                rank = int(np.count_nonzero(s > HELD_RTOL * s[0])) if s.size else 0
                G_eq[:rank] = Vt[:rank]
            reached = G_eq @ qdot
            G = np.vstack([G_ineq, G_eq])
            qdot = self.qps[k].solve(
                J, v, lb, ub, G, np.concatenate([g_ineq, reached]),
                np.concatenate([infinite, reached]),
            )  # fmt: skip
            held.append(J)
        return qdot

    def level_qps(self, sizes: list[int], inequalities: int) -> list[ConstrainedQP]:
        """The level QPs, made at the first call: level k holds the inequalities and at most
        dof rows of the levels above (``sizes``: the row counts of every level but the last)."""
        if not self.qps:
            n = self.dof
            held = np.cumsum([0, *sizes])
            self.qps = [
                ConstrainedQP(n, inequalities + min(int(m), n), **self._qp_args) for m in held
            ]
        return self.qps

    def velocity(
        self, q: FloatArray, ref: ReferenceSample
    ) -> tuple[FloatArray, ChainKinematics, SolveInfo]:
        """``(q̇, kinematics, SolveInfo)`` at q [rad] for the reference sample ``ref`` (on the
        fast path when there is one and the path in force is not ``"python"``)."""
        check_sample(ref)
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
        check_kinematics(kin)
        values = evaluate_tasks(self.all_tasks, self._hook, self._source, q, kin, ref)
        law = self.law
        levels = [law.level_rows(values, level) for level in law.levels]
        lb, ub = velocity_bounds(q, self.lower, self.upper, self.velocity_limit, self.dt,
                                 joint_names=self.joint_names)  # fmt: skip
        ineq = [values[i] for i in self.inequalities]
        h_now = np.array([value.residual[0] for value in ineq])
        G = np.vstack([value.jacobian for value in ineq]) if ineq else np.zeros((0, self.dof))
        g = np.array([value.feedforward[0] for value in ineq]) - self.rates * h_now
        qdot = self._cascade(levels, lb, ub, G, g)
        if self.exact and ineq:
            qdot = self._exact_step(q, ref, qdot, h_now, levels, lb, ub)
        J = levels[0][0] if len(levels) == 1 else np.vstack([J for J, _ in levels])
        v = levels[0][1] if len(levels) == 1 else np.concatenate([v for _, v in levels])
        J_ind = law.independent_rows(values)
        p, o = self.reference_offsets
        task = diagnostic_task(
            kin, ref, J, v, J_ind,
            None if p < 0 else values[p].residual, None if o < 0 else values[o].residual,
        )  # fmt: skip
        measure = kin.J_x if law.h_measure == "position" else J_ind
        # α is the adaptive (eq. 43) damping: none here; ε is the QPs' regularization
        return qdot, kin, solve_info(task, 0.0, manipulability(measure), tuple(values))

    def _exact_step(
        self,
        q: FloatArray,
        ref: ReferenceSample,
        qdot: FloatArray,
        h_now: FloatArray,
        levels: list[tuple[FloatArray, FloatArray]],
        lb: FloatArray,
        ub: FloatArray,
    ) -> FloatArray:
        """Re-linearise the inequalities at the predicted next state until the discrete damper
        ``h(q + dt q̇, t + dt) ≥ (1 − γ dt) h(q, t)`` holds (module docstring)."""
        dt = self.dt
        tasks = [self.law.tasks[i] for i in self.inequalities]
        floor = (1.0 - self.rates * dt) * h_now
        later = None if ref is None else _shifted(ref, dt)
        for _ in range(MAX_CORRECTIONS + 1):
            q_next = q + dt * qdot
            kin = self.kinematics.kinematics(q_next)
            values: list[TaskValue] = evaluate_tasks(tasks, self._hook, self._source, q_next,
                                                     kin, later)  # fmt: skip
            c = np.array([value.residual[0] for value in values]) - floor
            if (c >= 0.0).all():
                return qdot
            self.corrections += 1
            G = np.vstack([value.jacobian for value in values])
            g = G @ qdot - (c - EXACT_TOLERANCE) / dt
            qdot = self._cascade(levels, lb, ub, G, g)
        raise QPSolveError(
            self.qps[-1].solver,
            "exact step did not converge",
            {"q": q, "qdot": qdot, "c": c},
            f"the inequalities stay {float(-c.min()):.3g} below the damper after "
            f"{MAX_CORRECTIONS} corrections",
        )

    def step(self, t: float, q: ArrayLike, ref: ReferenceSample) -> ControlOutput:
        """Evaluate the QP law at time t [s], configuration q and reference sample ref: on the
        fast path when there is one and the path in force is not ``"python"``, else (and for
        any step the fast path hands back) :meth:`python_step`."""
        check_sample(ref)
        if self._fast is not None and active_path() != "python":
            out = self._fast.step(t, q, ref)
            if out is not None:
                return out
        return self.python_step(t, q, ref)

    def python_step(self, t: float, q: ArrayLike, ref: ReferenceSample) -> ControlOutput:
        """:meth:`step` through the Python objects (the readable reference path)."""
        return task_step(_PythonPath(self), self.task_names, t, q, ref)

    def compiled_run(
        self, reference: Any, q0: FloatArray, dt: float, n: int, integrator: str
    ) -> LoopRun | str:
        """The closed loop of :func:`cgactl.control.simulate` on the fast path (n samples at
        period dt [s]), or why it does not run (no fast path, RK4, a reference without a
        compiled form)."""
        if self._fast is None:
            return f"TaskQPController has no fast path: {self.fast_path_reason}"
        run = self._fast.run(reference, q0, dt, n, integrator)
        if run is None:
            return f"the fast path of TaskQPController does not run {integrator} or this reference"
        return run


class _PythonPath:
    """The controller as ``task_step`` sees it, with ``velocity`` on the Python path."""

    def __init__(self, controller: TaskQPController) -> None:
        self.check_q = controller.check_q
        self.velocity = controller.python_velocity
        self.law = controller.law


def _shifted(ref: ReferenceSample, dt: float) -> Any:
    """The reference sample's time moved by dt (targets of inequalities are their own
    entities, so only t matters for them)."""
    return replace(ref, t=ref.t + dt)
