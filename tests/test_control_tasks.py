"""Every task class: the CGA residual, Jacobian, feed-forward and independent rows equal the
Euclidean twin on Pinocchio (baselines.twins: distances and cross products on
Pinocchio's frame Jacobians) to 1e-12, the Jacobian equals central finite differences of the
residual in q and the feed-forward minus the finite difference in t, to 1e-7 — on the paper arm,
ur5, panda and a URDF with unaligned and prismatic joints. Plus the protocol's counts and the
targets' validation."""

from __future__ import annotations

import numpy as np
import pytest
from task_fixtures import ROBOTS, every_task, robot

from cgactl import circle_through, plane, sphere
from cgactl.control import CircleReference
from cgactl.control.tasks import (
    AxisInPlane,
    PointOnCircle,
    PointOnLine,
    PointOnPlane,
    PointOnSphere,
    PostureTask,
    TaskController,
    TaskStack,
    evaluate_tasks,
)
from cgactl.control.tasks.controller import evaluate_with
from cgactl.errors import DegenerateGeometryError, InvalidInputError, ShapeError

ROWS = {  # type: (dim, independent rows)
    "position": (3, 3), "direction": (3, 2), "line": (6, 4), "point_on_plane": (1, 1),
    "point_on_sphere": (1, 1), "point_on_line": (3, 2), "point_on_circle": (2, 2),
    "axis_through_point": (3, 2), "axis_on_line": (6, 4), "axis_in_plane": (2, 2),
    "axis_tangent_to_sphere": (1, 1), "inside_sphere": (1, 0), "outside_sphere": (1, 0),
    "above_plane": (1, 0),
}  # fmt: skip


def _reference(chain, q):
    kin = chain.kinematics(q)
    return CircleReference(
        centre=kin.position + 0.02, radius=0.05, omega=1.5, plane="xy",
        direction=kin.direction + np.array([0.1, -0.1, 0.0]),
    )  # fmt: skip


@pytest.mark.parametrize("name", ROBOTS)
def test_cga_tasks_equal_their_euclidean_twins_and_finite_differences(name, tmp_path):
    bot = robot(name, tmp_path)
    chain, twin = bot.chain, bot.pinocchio
    cga_hook, cga_source = evaluate_with(chain)
    pin_hook, pin_source = evaluate_with(twin)
    assert cga_hook is None and pin_hook is not None
    step, t = 1e-6, 0.4
    for q in bot.q:
        tasks = every_task(chain, q)
        reference = _reference(chain, q)
        ref = reference.sample(t)

        def cga(q_, ref_, tasks=tasks):
            return evaluate_tasks(tasks, None, cga_source, q_, chain.kinematics(q_), ref_)

        values = cga(q, ref)
        twins = evaluate_tasks(tasks, pin_hook, pin_source, q, twin.kinematics(q), ref)
        for task, value, other in zip(tasks, values, twins, strict=True):
            for field, a, b in zip(value._fields, value, other, strict=True):
                if a is None or b is None:  # the optional basis: both or neither
                    assert a is None and b is None, (task.name, field)
                    continue
                np.testing.assert_allclose(a, b, atol=1e-12, err_msg=f"{task.name} {field}")
        for j in range(chain.dof):
            dq = np.zeros(chain.dof)
            dq[j] = step
            plus, minus = cga(q + dq, ref), cga(q - dq, ref)
            for task, value, p, m in zip(tasks, values, plus, minus, strict=True):
                fd = (p.residual - m.residual) / (2 * step)
                np.testing.assert_allclose(value.jacobian[:, j], fd, atol=1e-7, err_msg=task.name)
        later, earlier = cga(q, reference.sample(t + step)), cga(q, reference.sample(t - step))
        for task, value, p, m in zip(tasks, values, later, earlier, strict=True):
            fd = -(p.residual - m.residual) / (2 * step)
            np.testing.assert_allclose(value.feedforward, fd, atol=1e-7, err_msg=task.name)


def test_protocol_counts_and_types():
    bot = robot("ur5")
    tasks = every_task(bot.chain, bot.q[0])
    hook, source = evaluate_with(bot.chain)
    values = evaluate_tasks(tasks, hook, source, bot.q[0], bot.chain.kinematics(bot.q[0]),
                            _reference(bot.chain, bot.q[0]).sample(0.0))  # fmt: skip
    for task, value in zip(tasks, values, strict=True):
        dim, independent = ROWS.get(task.type, (6, 6))
        assert (task.dim, task.independent_rows) == (dim, independent), task.type
        assert value.residual.shape == (dim,) and value.jacobian.shape == (dim, 6)
        assert value.feedforward.shape == (dim,)
        if task.kind == "equality":
            assert value.independent.shape == (independent, 6)
            assert np.linalg.matrix_rank(value.independent) == independent
            if task.type != "axis_through_point":  # its along-axis row is O(|e|), not 0
                # the independent rows span what the task's Jacobian spans
                both = np.vstack([value.jacobian, value.independent])
                assert np.linalg.matrix_rank(both, tol=1e-9) == independent
    assert len({t.type for t in tasks}) == 16
    assert {t.kind for t in tasks} == {"equality", "inequality"}


def test_targets_accept_entities_or_numbers_and_reject_degenerate_ones():
    bot = robot("ur5")
    hook, source = evaluate_with(bot.chain)
    q = bot.q[0]
    kin = bot.chain.kinematics(q)
    pairs = [
        (PointOnPlane(plane([0, 0, 2.0], 0.3)), PointOnPlane(normal=[0, 0, 1], offset=0.3)),
        (PointOnSphere(sphere([0.1, 0, 0.3], 0.2)),
         PointOnSphere(centre=[0.1, 0, 0.3], radius=0.2)),
        (PointOnCircle(circle_through([0.3, 0, 0.2], [0.2, 0.1, 0.2], [0.2, -0.1, 0.2])),
         PointOnCircle(centre=[0.2, 0, 0.2], normal=[0, 0, 1], radius=0.1)),
    ]  # fmt: skip
    for a, b in pairs:
        va, vb = evaluate_tasks([a, b], hook, source, q, kin, None)
        np.testing.assert_allclose(va.residual, vb.residual, atol=1e-13)
        np.testing.assert_allclose(va.jacobian, vb.jacobian, atol=1e-13)
    with pytest.raises(DegenerateGeometryError):
        PointOnPlane(normal=[0, 0, 0], offset=1.0)
    with pytest.raises(DegenerateGeometryError):
        PointOnSphere(centre=[0, 0, 0], radius=0.0)
    with pytest.raises(DegenerateGeometryError, match="radius"):
        PointOnSphere(centre=[0, 0, 0], radius=-1.0)
    with pytest.raises(DegenerateGeometryError):
        PointOnCircle(centre=[0, 0, 0], normal=[0, 0, 1], radius=0.0)
    with pytest.raises(DegenerateGeometryError):
        PointOnLine(point=[0, 0, 0], direction=[0, 0, 0])
    with pytest.raises(InvalidInputError, match="not both"):
        PointOnPlane(plane([0, 0, 1.0], 0.3), normal=[0, 0, 1], offset=0.3)
    with pytest.raises(InvalidInputError, match="needs"):
        PointOnPlane(normal=[0, 0, 1])
    with pytest.raises(InvalidInputError, match="gain"):
        PointOnPlane(normal=[0, 0, 1], offset=0.0, gain=-1.0)
    with pytest.raises(ShapeError):
        PointOnLine(point=[0, 0, 0], direction=[1, 0, 0], gain=[1.0, 2.0])
    with pytest.raises(InvalidInputError, match="priority"):
        PointOnPlane(normal=[0, 0, 1], offset=0.0, priority=-1)
    with pytest.raises(InvalidInputError, match="name"):
        PointOnPlane(normal=[0, 0, 1], offset=0.0, name="a b")


def test_axis_in_plane_needs_the_tool_point_on_the_axis():
    bot = robot("ur5")
    chain = bot.chain
    off = type(chain)(
        chain.generators[:, :], list(chain.joint_types), chain.tip_home,
        joint_names=chain.joint_names, ee_point=[0.05, 0.0, 0.0],
    )  # fmt: skip
    task = AxisInPlane(normal=[1, 0, 0], offset=0.2)
    controller = TaskController(off, TaskStack([task]))
    with pytest.raises(InvalidInputError, match="on the tool axis"):
        controller.velocity(bot.q[0], _reference(chain, bot.q[0]).sample(0.0))
    with pytest.raises(InvalidInputError, match="joints"):
        TaskController(chain, TaskStack([PostureTask(np.zeros(3))])).velocity(
            bot.q[0], _reference(chain, bot.q[0]).sample(0.0)
        )
