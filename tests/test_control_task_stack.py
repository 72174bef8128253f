"""The combiner and the task-list controller: strict priority against an explicit null-space
projection (two and three levels, conflicting tasks); the weighted stack against least squares;
the damped hierarchy's exact projectors; the null-space dimension; every equality task's
residual decays at its gain; and the errors."""

from __future__ import annotations

import numpy as np
import pytest
from task_fixtures import robot

from cgactl.control import (
    CircleReference,
    DampedPinv,
    PlainPinv,
    ReferenceSample,
    SetPoint,
    TaskLaw,
    fit_decay_rate,
    simulate,
)
from cgactl.control.tasks import (
    AxisInPlane,
    AxisOnLine,
    AxisThroughPoint,
    DirectionTask,
    LineTask,
    OutsideSphere,
    PointOnCircle,
    PointOnLine,
    PointOnPlane,
    PointOnSphere,
    PoseTask,
    PositionTask,
    PostureTask,
    TaskController,
    TaskStack,
)
from cgactl.errors import InvalidInputError

UR5 = robot("ur5")
Q0 = UR5.q[0]


def _reference(chain, q, t=0.3):
    kin = chain.kinematics(q)
    circle = CircleReference(centre=kin.position + 0.03, radius=0.05, omega=1.5, plane="xy",
                             direction=kin.direction + np.array([0.1, -0.1, 0.0]))  # fmt: skip
    return circle, circle.sample(t)


def _null_basis(J, rtol=1e-10):
    _, s, Vt = np.linalg.svd(J)
    rank = int(np.count_nonzero(s > rtol * s[0]))
    return Vt[rank:].T


def test_two_conflicting_levels_against_an_explicit_null_space_projection():
    chain, q = UR5.chain, Q0
    kin = chain.kinematics(q)
    # the plane wants the tool 3 cm up, the point 5 cm down and aside: they conflict in z
    plane = PointOnPlane(normal=[0, 0, 1], offset=float(kin.position[2]) + 0.03, gain=2.0)
    point = PositionTask(kin.position + np.array([0.02, -0.01, -0.05]), gain=1.5, priority=1)
    controller = TaskController(chain, TaskStack([plane, point], pinv=PlainPinv()))
    ref = SetPoint(kin.position, kin.direction).sample(0.0)
    qdot, _, info = controller.velocity(q, ref)
    (e0, J0, f0, *_), (e1, J1, f1, *_) = info.values
    v0, v1 = f0 - 2.0 * e0, f1 - 1.5 * e1
    np.testing.assert_allclose(J0 @ qdot, v0, atol=1e-9)  # the higher level is met
    q_first = np.linalg.lstsq(J0, v0, rcond=None)[0]
    Z = _null_basis(J0)
    z = np.linalg.lstsq(J1 @ Z, v1 - J1 @ q_first, rcond=None)[0]
    np.testing.assert_allclose(qdot, q_first + Z @ z, atol=1e-10)
    assert np.linalg.norm(J1 @ qdot - v1) > 1e-3  # the lower one only as far as it can


def test_three_levels_against_explicit_nested_null_spaces():
    panda = robot("panda")
    chain, q = panda.chain, panda.q[0]
    kin = chain.kinematics(q)
    tasks = [
        AxisThroughPoint(kin.position + 0.4 * kin.direction + np.array([0.05, 0, 0]), gain=2.0),
        PositionTask(kin.position + np.array([0.03, 0.02, 0.0]), gain=1.0, priority=1),
        PostureTask(q + 0.2, gain=0.5, priority=2),
    ]
    controller = TaskController(chain, TaskStack(tasks, pinv=PlainPinv()))
    ref = SetPoint(kin.position, kin.direction).sample(0.0)
    qdot, _, info = controller.velocity(q, ref)
    rows = []
    for task, value in zip(tasks, info.values, strict=True):
        v = value.feedforward - task.gain * value.residual
        J = value.jacobian
        if value.basis is not None:
            J, v = value.basis @ J, value.basis @ v
        rows.append((J, v))
    (J0, v0), (J1, v1), (J2, v2) = rows
    expected = np.linalg.lstsq(J0, v0, rcond=None)[0]
    Z = _null_basis(J0)
    for J, v in ((J1, v1), (J2, v2)):
        z = np.linalg.lstsq(J @ Z, v - J @ expected, rcond=None)[0]
        expected = expected + Z @ z
        Z = Z @ _null_basis(J @ Z)
    np.testing.assert_allclose(qdot, expected, atol=1e-10)
    np.testing.assert_allclose(J0 @ qdot, v0, atol=1e-9)


def test_exact_projectors_keep_a_damped_level_from_leaking():
    panda = robot("panda")
    chain, q = panda.chain, panda.q[0]
    kin = chain.kinematics(q)
    look = AxisThroughPoint(kin.position + 0.4 * kin.direction + np.array([0.1, 0, 0]), gain=2.0)
    posture = PostureTask(q + 0.3, gain=1.0, priority=1)
    damped = DampedPinv(alpha0=0.02, h_s=1.0)  # h of J_x < 1: damped at every step
    ref = SetPoint(kin.position, kin.direction).sample(0.0)
    alone = TaskController(chain, TaskStack([look], pinv=damped)).velocity(q, ref)[0]
    for exact, leak in ((True, 1e-12), (False, 1e-4)):
        stack = TaskStack([look, posture], pinv=damped, exact_null=exact)
        qdot, _, info = TaskController(chain, stack).velocity(q, ref)
        J = info.values[0].independent
        difference = float(np.abs(J @ qdot - J @ alone).max())
        assert (difference < leak) if exact else (difference > leak)


def test_weighted_stack_is_weighted_least_squares():
    chain, q = UR5.chain, Q0
    kin = chain.kinematics(q)
    tasks = [
        PositionTask(kin.position + np.array([0.02, 0.0, -0.01]), gain=1.0, weight=4.0),
        PointOnLine(point=kin.position + np.array([0.0, 0.03, 0.0]), direction=[1, 0, 0], gain=2.0,
                    weight=0.25),
        DirectionTask([0.1, 0.0, -1.0], gain=1.0),
        PointOnSphere(centre=kin.position + np.array([0.1, 0, 0]), radius=0.12, gain=1.0,
                      weight=2.0),
    ]  # fmt: skip
    controller = TaskController(chain, TaskStack(tasks, pinv=PlainPinv()))
    qdot, _, info = controller.velocity(q, SetPoint(kin.position, kin.direction).sample(0.0))
    A = np.vstack([np.sqrt(t.weight) * v.jacobian for t, v in zip(tasks, info.values, strict=True)])
    b = np.concatenate([np.sqrt(t.weight) * (v.feedforward - t.gain * v.residual)
                        for t, v in zip(tasks, info.values, strict=True)])  # fmt: skip
    np.testing.assert_allclose(qdot, np.linalg.pinv(A, rtol=1e-10) @ b, atol=1e-10)


def test_null_space_dimension_and_recorded_residuals():
    panda = robot("panda")
    chain, q = panda.chain, panda.q[0]
    kin = chain.kinematics(q)
    look = AxisThroughPoint(kin.position + 0.4 * kin.direction, gain=2.0)
    plane = PointOnPlane(normal=[0, 0, 1], offset=float(kin.position[2]), gain=1.0)
    obstacle = OutsideSphere(
        centre=kin.position + np.array([0.3, 0, 0]), radius=0.1, name="obstacle"
    )
    cases = [([look], 5), ([look, plane], 4), ([look, plane, PostureTask(q, priority=1)], 4),
             ([PoseTask(rotation=kin.pose[:3, :3])], 1)]  # fmt: skip
    for tasks, expected in cases:
        stack = TaskStack(tasks, monitors=[obstacle])
        out = TaskController(chain, stack).step(
            0.0, q, SetPoint(kin.position, kin.direction).sample(0.0)
        )
        assert out.nullspace_dim == expected
        assert set(out.residuals) == {t.name for t in tasks} | {"obstacle"}
        np.testing.assert_allclose(out.residuals["obstacle"], [0.2], atol=1e-12)


EQUALITIES = [
    lambda x, n, s, q: PositionTask(x + 0.03 * s, gain=2.0),
    lambda x, n, s, q: DirectionTask(n + 0.05 * s, gain=2.0),
    lambda x, n, s, q: LineTask(gain=2.0),
    lambda x, n, s, q: PostureTask(q + 0.03, gain=2.0),
    lambda x, n, s, q: PoseTask(x + 0.02 * s, gain=2.0, rotation=_tilted(n, s)),
    lambda x, n, s, q: PointOnPlane(normal=n + 0.2 * s, offset=_along(n + 0.2 * s, x) - 0.03,
                                     gain=2.0),
    lambda x, n, s, q: PointOnSphere(centre=x + 0.2 * s, radius=0.17, gain=2.0),
    lambda x, n, s, q: PointOnLine(point=x + 0.03 * s, direction=n + 0.3 * s, gain=2.0),
    lambda x, n, s, q: PointOnCircle(centre=x + 0.12 * s + 0.02 * n, normal=n, radius=0.1,
                                     gain=2.0),
    lambda x, n, s, q: AxisThroughPoint(x + 0.4 * n + 0.03 * s, gain=2.0),
    lambda x, n, s, q: AxisOnLine(point=x + 0.03 * s, direction=n + 0.05 * s, gain=2.0),
    lambda x, n, s, q: AxisInPlane(normal=s, offset=float(s @ x) + 0.03, gain=2.0),
]  # fmt: skip


def _along(normal, x):
    """The offset of the plane with this normal through x."""
    return float(normal @ x / np.linalg.norm(normal))


def _tilted(n, s):
    """The tool frame of UR5 at Q0 turned by 0.05 rad about s."""
    K = np.array([[0, -s[2], s[1]], [s[2], 0, -s[0]], [-s[1], s[0], 0]])
    R = np.eye(3) + np.sin(0.05) * K + (1 - np.cos(0.05)) * K @ K
    return R @ UR5.chain.kinematics(Q0).pose[:3, :3]


@pytest.mark.parametrize("make", EQUALITIES)
def test_every_equality_residual_decays_at_its_gain(make):
    chain, q = UR5.chain, np.array(robot("ur5").q[0])
    kin = chain.kinematics(q)
    x, n = kin.position, kin.direction
    side = np.cross(n, [0.3, 0.5, 0.8])
    side /= np.linalg.norm(side)
    task = make(x, n, side, q)
    reference = SetPoint(x + 0.03 * side, n + 0.05 * side)  # for the tasks that follow one
    controller = TaskController(chain, TaskStack([task], pinv=PlainPinv()))
    run = simulate(controller, reference, q, dt=1e-3, duration=1.5)
    error = np.linalg.norm(run.residuals[task.name], axis=1)
    assert 0.01 < error[0] < 0.1, error[0]  # a few cm (or a few hundredths of a radian) off
    rate = fit_decay_rate(run.t, error, floor=1e-15)  # the first three e-folds
    assert rate == pytest.approx(task.gain[0], rel=0.02), (task.type, rate)


def test_task_list_errors():
    kin = UR5.chain.kinematics(Q0)
    plane = PointOnPlane(normal=[0, 0, 1], offset=0.3)
    obstacle = OutsideSphere(centre=kin.position + np.array([0.3, 0, 0]), radius=0.1)
    with pytest.raises(InvalidInputError, match=r"(?i)qp method"):
        TaskController(UR5.chain, TaskStack([plane, obstacle]))
    with pytest.raises(InvalidInputError, match="at least one equality"):
        TaskStack([obstacle])
    with pytest.raises(InvalidInputError, match="unique"):
        TaskStack([plane, PointOnPlane(normal=[0, 1, 0], offset=0.3)])
    with pytest.raises(InvalidInputError, match="not a task"):
        TaskStack([plane, object()])  # type: ignore[list-item]
    with pytest.raises(InvalidInputError, match="TaskStack"):
        TaskController(UR5.chain, TaskLaw())  # type: ignore[arg-type]
    follower = TaskController(UR5.chain, TaskStack([PositionTask()]))
    with pytest.raises(InvalidInputError, match="follows the reference"):
        from cgactl.control.tasks import evaluate_tasks
        from cgactl.control.tasks.controller import evaluate_with

        hook, source = evaluate_with(UR5.chain)
        evaluate_tasks(follower.law.tasks, hook, source, Q0, kin, None)
    ref = ReferenceSample(0.0, kin.position, np.zeros(3), kin.direction, np.zeros(3))
    out = follower.step(0.0, Q0, ref)
    np.testing.assert_allclose(out.qdot, 0.0, atol=1e-14)
