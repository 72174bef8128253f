"""The task-list QP baseline: the exact discrete step keeps inequalities under the zero-order hold
(the linearised velocity damper does not), the unconstrained QP is the Tikhonov least-squares
solution, the cascade keeps the higher levels' task velocities and matches the pseudo-inverse
hierarchy, OSQP is set up once per level and agrees with daqp, and its errors."""

from __future__ import annotations

import numpy as np
import pytest
from task_fixtures import robot

from cgactl.baselines.errors import QPSolveError
from cgactl.baselines.qp_constrained import ConstrainedQP
from cgactl.baselines.qp_tasks import TaskQPController
from cgactl.control import CircleReference, PlainPinv, SetPoint, simulate, use_path
from cgactl.control.tasks import (
    AbovePlane,
    DirectionTask,
    InsideSphere,
    PointOnPlane,
    PositionTask,
    PostureTask,
    TaskController,
    TaskStack,
)
from cgactl.errors import InvalidInputError

UR5 = robot("ur5")
SPEC_LIMITS = dict(lower=-2 * np.pi, upper=2 * np.pi, velocity_limit=3.0)


def _workspace_run(exact: bool):
    """The ur5 tracks a circle that leaves a workspace sphere and dips under a floor."""
    chain, q0 = UR5.chain, np.array(UR5.q[0])
    kin = chain.kinematics(q0)
    circle = CircleReference(centre=kin.position, radius=0.15, omega=2.0, plane="yz",
                             direction=kin.direction)  # fmt: skip
    stack = TaskStack([
        PositionTask(name="position", gain=1.0), DirectionTask(name="orientation", gain=2.0),
        InsideSphere(centre=kin.position + np.array([0, 0, 0.05]), radius=0.12, rate=20.0,
                     name="ball"),
        AbovePlane(normal=[0, 0, 1], offset=float(kin.position[2]) - 0.08, rate=20.0,
                   name="floor"),
    ])  # fmt: skip
    controller = TaskQPController(chain, stack, dt=1e-3, exact=exact, **SPEC_LIMITS)
    run = simulate(controller, circle, q0, dt=1e-3, duration=1.2)
    return run, controller


def test_the_exact_step_keeps_the_inequalities_under_zero_order_hold():
    exact, controller = _workspace_run(True)
    linear, _ = _workspace_run(False)
    for name in ("ball", "floor"):
        assert exact.residuals[name][0, 0] > 0.0
        assert -exact.residuals[name].min() <= 1e-9, name  # never below the boundary
    assert controller.corrections > 0  # the linearised rows alone were not enough
    # the linearised damper lets the concave workspace bound be crossed by O(dt²|q̇|²) a step
    assert -linear.residuals["ball"].min() > 1e-7
    assert all(qp.setup_count == 1 for qp in controller.qps)  # OSQP set up once


def test_unconstrained_single_level_is_tikhonov_least_squares():
    chain, q = UR5.chain, UR5.q[1]
    kin = chain.kinematics(q)
    tasks = [PositionTask(kin.position + np.array([0.02, -0.01, 0.03]), gain=2.0),
             PointOnPlane(normal=[0, 1, 1], offset=0.1, gain=1.0, weight=3.0)]  # fmt: skip
    qp = TaskQPController(chain, TaskStack(tasks), dt=1e-3, regularization=1e-6, **SPEC_LIMITS)
    qdot, _, info = qp.velocity(q, SetPoint(kin.position, kin.direction).sample(0.0))
    rows = [
        (np.sqrt(t.weight) * v.jacobian,
         np.sqrt(t.weight) * (v.feedforward - t.gain * v.residual))
        for t, v in zip(tasks, info.values[:2], strict=True)
    ]  # fmt: skip
    J = np.vstack([r[0] for r in rows])
    v = np.concatenate([r[1] for r in rows])
    expected = np.linalg.solve(J.T @ J + 1e-6 * np.eye(6), J.T @ v)
    np.testing.assert_allclose(qdot, expected, atol=1e-10)


def test_cascade_keeps_the_higher_levels_and_matches_the_hierarchy():
    panda = robot("panda")
    chain, q = panda.chain, panda.q[0]
    kin = chain.kinematics(q)
    tasks = [PointOnPlane(normal=[0, 0, 1], offset=float(kin.position[2]) + 0.02, gain=2.0),
             PositionTask(kin.position + np.array([0.03, 0.02, -0.04]), gain=1.0, priority=1),
             PostureTask(q + 0.1, gain=0.5, priority=2)]  # fmt: skip
    ref = SetPoint(kin.position, kin.direction).sample(0.0)
    qp = TaskQPController(chain, TaskStack(tasks), dt=1e-3, regularization=1e-9, **SPEC_LIMITS)
    qdot, _, info = qp.velocity(q, ref)
    dls = TaskController(chain, TaskStack(tasks, pinv=PlainPinv())).velocity(q, ref)[0]
    (e0, J0, f0, *_) = info.values[0]
    np.testing.assert_allclose(J0 @ qdot, f0 - 2.0 * e0, atol=1e-8)
    np.testing.assert_allclose(qdot, dls, atol=1e-6)  # ε = 1e-9 and OSQP's tolerance


def test_osqp_and_daqp_agree_on_a_constrained_problem():
    rng = np.random.default_rng(3)
    J, v = rng.standard_normal((4, 6)), rng.standard_normal(4)
    G = rng.standard_normal((3, 6))
    lb, ub = np.full(6, -0.4), np.full(6, 0.5)
    g_lo, g_hi = np.array([-0.1, -np.inf, 0.2]), np.array([np.inf, 0.05, 0.2])
    answers = [ConstrainedQP(6, 3, solver=s).solve(J, v, lb, ub, G, g_lo, g_hi)
               for s in ("osqp", "daqp")]  # fmt: skip
    np.testing.assert_allclose(answers[0], answers[1], atol=1e-8)
    x = answers[0]
    assert G[0] @ x >= -0.1 - 1e-10 and G[1] @ x <= 0.05 + 1e-10
    assert abs(G[2] @ x - 0.2) < 1e-10
    with pytest.raises(QPSolveError):
        ConstrainedQP(6, 1).solve(J, v, lb, ub, np.ones((1, 6)), np.array([100.0]),
                                  np.array([np.inf]))  # fmt: skip


def test_task_qp_errors():
    with pytest.raises(InvalidInputError, match="TaskStack"):
        TaskQPController(UR5.chain, object(), dt=1e-3, **SPEC_LIMITS)  # type: ignore[arg-type]
    stack = TaskStack([PositionTask()])
    with pytest.raises(InvalidInputError, match="dt"):
        TaskQPController(UR5.chain, stack, dt=0.0, **SPEC_LIMITS)
    controller = TaskQPController(UR5.chain, stack, dt=1e-3, **SPEC_LIMITS)
    for not_a_sample in (None, np.zeros(3)):
        for path in ("auto", "python"):
            with use_path(path), pytest.raises(InvalidInputError, match="ReferenceSample"):
                controller.step(0.0, UR5.q[0], not_a_sample)  # type: ignore[arg-type]
