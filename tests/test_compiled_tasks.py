"""The compiled task list (cgactl.control.compiled: task_eval, stack_step, task_loop) against the
Python task objects: every shipped task's residual, Jacobian, feed-forward and independent rows
at random configurations on five robots (≤ 1e-12), whole steps of weighted and prioritised
stacks (q̇, diagnostics, null-space dimension) for both pseudo-inverses and h measures, whole runs
(ZOH and RK4) on both paths, the fallback to Python and why, and the same errors on both
paths."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from task_fixtures import ROBOTS, every_task, robot

from cgactl import SerialChain
from cgactl.control import CircleReference, DampedPinv, PlainPinv, SetPoint, simulate, use_path
from cgactl.control.compiled import CompiledTaskStep, layout, stack_form
from cgactl.control.tasks import (
    EQUALITY,
    AxisInPlane,
    AxisThroughPoint,
    PointOnPlane,
    PointOnSphere,
    PositionTask,
    PostureTask,
    TaskController,
    TaskInput,
    TaskStack,
    TaskValue,
    ToolSource,
)
from cgactl.errors import CgaError, ShapeError, SimulationError

RNG = np.random.default_rng(11)
TOL = 1e-12
TIMES = (0.0, 0.37)


def _circle(chain: Any, q: np.ndarray) -> CircleReference:
    kin = chain.kinematics(q)
    direction = kin.direction + np.array([0.1, -0.1, 0.05])
    return CircleReference(centre=kin.position + 0.02, radius=0.05, omega=1.5, plane="xy",
                           direction=direction / np.linalg.norm(direction))  # fmt: skip


def _alone(task: Any, dof: int) -> TaskController:
    """A controller whose stack holds ``task`` (an inequality as a monitor of a posture)."""
    if task.kind == EQUALITY:
        return TaskStack([task])
    return TaskStack([PostureTask(np.zeros(dof))], monitors=[task])


@pytest.mark.parametrize("name", ROBOTS)
def test_every_task_equals_the_python_task_at_random_q(name: str, tmp_path: Any) -> None:
    bot = robot(name, tmp_path)
    chain = bot.chain
    source = ToolSource(chain)
    for q0 in bot.q[:2]:
        reference = _circle(chain, q0)
        for task in every_task(chain, q0):
            stack = _alone(task, chain.dof)
            step = CompiledTaskStep(TaskController(chain, stack))
            index = len(stack.tasks) - 1 if task.kind == EQUALITY else 1
            for t in TIMES:
                q = q0 + 0.05 * RNG.standard_normal(chain.dof)
                sample = reference.sample(t)
                code = step(t, q, step.load_reference(sample))
                try:
                    want = task.evaluate(TaskInput(q, chain.kinematics(q), sample, t, source))
                except CgaError:
                    assert code == layout.FAIL_TASK, (name, task.name)
                    continue
                assert code == layout.OK, (name, task.name, layout.FAILURES.get(code))
                got = step.value(index)
                for part, a, b in zip(TaskValue._fields[:4], got, want[:4], strict=True):
                    np.testing.assert_allclose(
                        a, b, rtol=0, atol=TOL, err_msg=f"{task.name} {part}"
                    )


def _stacks(chain: Any, q: np.ndarray) -> list[TaskStack]:
    kin = chain.kinematics(q)
    x, n = kin.position, kin.direction
    side = np.cross(n, [0.3, 0.5, 0.8])
    side /= np.linalg.norm(side)
    look = AxisThroughPoint(x + 0.3 * n + 0.04 * side, velocity=[0.0, 0.04, 0.0], gain=2.0)
    plane = PointOnPlane(normal=[0, 0, 1], offset=float(x[2]) - 0.01, gain=5.0, weight=3.0)
    trace = PositionTask(gain=2.0, priority=1, weight=0.5)
    posture = PostureTask(q + 0.1, gain=0.5, priority=2)
    sphere = PointOnSphere(centre=x + 0.2 * side, radius=0.17, gain=1.0, priority=1)
    return [
        TaskStack([look, plane, trace, posture]),
        TaskStack([look, plane, trace, posture], pinv=DampedPinv(alpha0=0.02, h_s=5.0)),
        TaskStack(
            [look, plane, sphere, posture],
            pinv=DampedPinv(alpha0=0.02, h_s=5.0),
            exact_null=False,
            h_measure="task",
        ),
        TaskStack([look, trace, posture], pinv=PlainPinv(), h_measure="task"),
        TaskStack([plane, PositionTask(gain=2.0)], monitors=[posture]),  # one weighted level
        TaskStack([posture]),  # nothing measured: σ_min 0, the whole null space
    ]


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_whole_steps_equal_the_python_step(name: str) -> None:
    bot = robot(name)
    chain, q0 = bot.chain, bot.q[0]
    reference = _circle(chain, q0)
    for stack in _stacks(chain, q0):
        controller = TaskController(chain, stack)
        step = CompiledTaskStep(controller)
        for t in TIMES:
            q = q0 + 0.05 * RNG.standard_normal(chain.dof)
            sample = reference.sample(t)
            with use_path("python"):
                want = controller.step(t, q, sample)
            assert step(t, q, step.load_reference(sample)) == layout.OK
            scale = max(1.0, float(np.abs(want.qdot).max()))
            np.testing.assert_allclose(step.qdot, want.qdot, rtol=0, atol=TOL * scale)
            np.testing.assert_allclose(step.errors, np.concatenate([want.e_p, want.e_o]),
                                       rtol=0, atol=1e-15)  # fmt: skip
            for i, key in enumerate(layout.DIAG_NAMES):
                value = getattr(want, key)
                if key == "condition" and value > 1e10:  # σ_min at rounding: a noise ratio
                    assert step.diag[i] > 1e10
                    continue
                assert step.diag[i] == pytest.approx(value, rel=1e-12, abs=1e-14), key
            assert step.diag[-1] == want.nullspace_dim


@pytest.mark.parametrize("integrator", ["zoh", "rk4"])
def test_whole_runs_agree_on_both_paths(integrator: str) -> None:
    bot = robot("panda")
    chain, q0 = bot.chain, bot.q[0]
    stack = _stacks(chain, q0)[1]
    reference = _circle(chain, q0)
    args = {"dt": 1e-2, "duration": 2.0, "integrator": integrator}
    fast = simulate(TaskController(chain, stack), reference, q0, **args)
    with use_path("python"):
        slow = simulate(TaskController(chain, stack), reference, q0, **args)
    assert (fast.path, slow.path, fast.path_reason) == ("compiled", "python", "")
    assert slow.path_reason == "the path in force is 'python'"
    keys = ("q", "qdot", "pose", "position", "direction", "ref_position", "e_p", "e_o", "V_p",
            "V_o", "alpha", "h", "manipulability", "sigma_min", "nullspace_dim")  # fmt: skip
    for key in keys:
        np.testing.assert_allclose(getattr(fast, key), getattr(slow, key), rtol=0, atol=TOL)
    assert list(fast.residuals) == list(slow.residuals)
    for key, value in slow.residuals.items():
        np.testing.assert_allclose(fast.residuals[key], value, rtol=0, atol=TOL)


class _PluginTask(PositionTask):
    """A task the compiled step does not know (a subclass: its evaluate may differ)."""

    type = "plugin_position"


def test_a_task_without_a_compiled_form_runs_in_python_and_says_why() -> None:
    bot = robot("ur5")
    chain, q0 = bot.chain, bot.q[0]
    stack = TaskStack([_PluginTask(name="mine"), PostureTask(q0, priority=1)])
    controller = TaskController(chain, stack)
    reason = stack_form(controller)
    assert isinstance(reason, str) and "'mine' (_PluginTask)" in reason
    run = simulate(controller, _circle(chain, q0), q0, dt=1e-2, duration=0.1)
    assert run.path == "python" and "'mine' (_PluginTask) has no compiled form" in run.path_reason
    pin = TaskController(bot.pinocchio, TaskStack([PositionTask()]))
    run = simulate(pin, _circle(chain, q0), q0, dt=1e-2, duration=0.1)
    assert run.path == "compiled-step" and run.path_reason == ""  # the provider's task feed
    short = TaskStack([PositionTask(), PostureTask(q0[:3], priority=1)])  # q_ref of 3 joints
    assert "q_ref has 3 joints" in str(stack_form(TaskController(chain, short)))


def _both(fn: Any) -> list[CgaError]:
    """``fn()``'s exception on the compiled and on the Python path."""
    errors = []
    for path in ("auto", "python"):
        with use_path(path), pytest.raises(CgaError) as info:
            fn()
        errors.append(info.value)
    return errors


def test_bad_input_gives_the_same_errors_on_both_paths() -> None:
    bot = robot("ur5")
    chain, q0 = bot.chain, bot.q[0]
    kin = chain.kinematics(q0)
    reference = SetPoint(kin.position, kin.direction)
    posture = PostureTask(q0, priority=1)
    controller = TaskController(chain, TaskStack([PositionTask(), posture]))
    nan_q = q0.copy()
    nan_q[1] = np.nan
    a, b = _both(lambda: simulate(controller, reference, nan_q, dt=0.01, duration=0.1))
    assert type(a) is type(b) is SimulationError
    assert str(a) == str(b) and "step 0" in str(a) and "index 1" in str(a)
    a, b = _both(lambda: simulate(controller, reference, np.zeros(5), duration=0.1))
    assert type(a) is type(b) is ShapeError and str(a) == str(b)
    lines = np.hstack([np.eye(3), np.zeros((3, 3))])  # a slider, its tool point off its axis
    slider = SerialChain(lines, ["prismatic"] * 3, np.eye(4), joint_names=["x", "y", "z"],
                         ee_point=[0.05, 0.0, 0.0])  # fmt: skip
    cases = [  # degenerate geometry at step 0, a q_ref of the wrong size, a diverging run
        (chain, q0, [PointOnSphere(centre=kin.position, radius=0.1), posture]),
        (slider, np.zeros(3), [AxisInPlane(normal=[0, 0, 1], offset=0.3)]),
        (chain, q0, [PostureTask(q0[:3])]),
        (slider, np.zeros(3), [PostureTask([0.1, -0.2, 0.3], gain=300.0)]),  # k·dt = 3
    ]
    for ch, q, tasks in cases:
        ctrl = TaskController(ch, TaskStack(tasks, pinv=PlainPinv()))
        a, b = _both(lambda c=ctrl, q=q: simulate(c, reference, q, dt=0.01, duration=30.0))
        assert type(a) is type(b) is SimulationError
        assert str(a) == str(b) and a.step == b.step, (str(a), str(b))
        assert a.step > 100 if tasks[0].gain[0] == 300.0 else a.step == 0
