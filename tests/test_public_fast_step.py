"""The public ``step`` of TrackingController and TaskController is the compiled step: the same
ControlOutput as the Python path (``use_path("python")``), field by field, at random q and along
closed loops, and the same errors. (The QP controllers' public steps, on their own fast paths,
are held to their Python paths in test_qp_fast.py and test_task_qp_fast.py.)"""

from __future__ import annotations

import itertools
import os
import pickle
import subprocess
import sys
from typing import Any

import numpy as np
import pytest
from task_fixtures import robot

from cgactl.control import (
    CircleReference,
    ControlOutput,
    DampedPinv,
    PlainPinv,
    TaskLaw,
    TrackingController,
    use_path,
)
from cgactl.control.tasks import (
    AxisThroughPoint,
    PointOnPlane,
    PositionTask,
    PostureTask,
    TaskController,
    TaskStack,
)
from cgactl.errors import CgaError, InvalidInputError, NonFiniteError, ShapeError

RNG = np.random.default_rng(19)
TOL = 1e-12
SCALARS = ("V_p", "V_o", "alpha", "h", "manipulability", "sigma_min", "condition")
ARRAYS = ("qdot", "pose", "position", "direction", "e_p", "e_o")
TASK = ("J", "v", "J_x", "v_p", "J_o", "v_o", "e_p", "e_o", "V_p", "V_o", "J_independent")
LAWS = [
    TaskLaw(
        k1=k1,
        k2=k2,
        orientation_mode=mode,
        combination=comb,
        pinv=pinv,
        h_measure=hm,
        error_path=path,
    )
    for (mode, comb, pinv), (hm, path, k1, k2) in zip(
        itertools.product(
            ("direction", "line"),
            ("stacked", "priority", "position", "orientation"),
            (DampedPinv(0.02, 0.5, "squared"), PlainPinv()),
        ),
        itertools.cycle(
            [("position", "cga", 1.0, 2.0), ("task", "numpy", np.array([1.0, 2.0, 3.0]), 2.5)]
        ),
    )
]


def _close(a: Any, b: Any, what: str, scale: float = 1.0) -> None:
    np.testing.assert_allclose(a, b, rtol=0, atol=TOL * scale, err_msg=what)


def assert_same(fast: ControlOutput, slow: ControlOutput) -> None:
    """Every field of two outputs equal to 1e-12 (q̇ relative to its size), compute_time apart."""
    scale = max(1.0, float(np.abs(slow.qdot).max()))
    for name in ARRAYS:
        _close(getattr(fast, name), getattr(slow, name), name, scale)
    for name in SCALARS:
        a, b = getattr(fast, name), getattr(slow, name)
        if name == "condition" and b > 1e10:  # σ_min at rounding: a ratio of noise
            assert a > 1e10
            continue
        assert a == pytest.approx(b, rel=TOL, abs=TOL), name
    assert fast.nullspace_dim == slow.nullspace_dim
    assert fast.info.alpha == pytest.approx(slow.info.alpha, rel=TOL, abs=TOL)
    assert fast.info.h == pytest.approx(slow.info.h, rel=TOL, abs=TOL)
    for name in TASK:
        a, b = getattr(fast.info.task, name), getattr(slow.info.task, name)
        assert np.shape(a) == np.shape(b), name
        _close(a, b, f"task.{name}", scale)
    assert list(fast.residuals) == list(slow.residuals)
    for name, value in slow.residuals.items():
        _close(fast.residuals[name], value, f"residual {name}")
    for a, b in zip(getattr(fast.info, "values", ()), getattr(slow.info, "values", ()),
                    strict=True):  # fmt: skip
        for part_a, part_b in zip(a, b, strict=True):
            assert (part_a is None) == (part_b is None)
            if part_b is not None:
                _close(part_a, part_b, "task value", scale)


def _both(controller: Any, t: float, q: np.ndarray, sample: Any) -> tuple[Any, Any]:
    fast = controller.step(t, q, sample)
    with use_path("python"):
        slow = controller.step(t, q, sample)
    return fast, slow


def _reference(chain: Any, q: np.ndarray) -> CircleReference:
    kin = chain.kinematics(q)
    direction = kin.direction + np.array([0.1, -0.1, 0.05])
    return CircleReference(centre=kin.position + 0.02, radius=0.05, omega=1.5, plane="xy",
                           direction=direction / np.linalg.norm(direction))  # fmt: skip


def _loop(controller: Any, reference: Any, q0: np.ndarray, steps: int = 25) -> None:
    """A zero-order-hold loop on the public step, each step held to the Python step."""
    q = q0.copy()
    for k in range(steps):
        t = 0.01 * k
        fast, slow = _both(controller, t, q, reference.sample(t))
        assert_same(fast, slow)
        q = q + 0.01 * slow.qdot


UR5 = robot("ur5")


@pytest.mark.parametrize("law", LAWS, ids=lambda law: repr(law)[8:70])
def test_tracking_step_equals_the_python_step(law: TaskLaw) -> None:
    chain, q0 = UR5.chain, UR5.q[0]
    controller = TrackingController(chain, law)
    reference = _reference(chain, q0)
    for t in (0.0, 0.37):
        q = q0 + 0.1 * RNG.standard_normal(chain.dof)
        assert_same(*_both(controller, t, q, reference.sample(t)))
    _loop(controller, reference, q0)
    assert controller._fast is not None and controller._fast[2] is not None


def _stacks(chain: Any, q: np.ndarray) -> list[TaskStack]:
    kin = chain.kinematics(q)
    x, n = kin.position, kin.direction
    side = np.cross(n, [0.3, 0.5, 0.8])
    side /= np.linalg.norm(side)
    look = AxisThroughPoint(x + 0.3 * n + 0.04 * side, velocity=[0.0, 0.04, 0.0], gain=2.0)
    plane = PointOnPlane(normal=[0, 0, 1], offset=float(x[2]) - 0.01, gain=5.0)
    posture = PostureTask(q + 0.1, gain=0.5, priority=1)
    return [
        TaskStack([plane, look, posture]),  # the goal row of the benchmark
        TaskStack(
            [look, plane, PositionTask(gain=2.0, priority=1, weight=0.5), posture],
            pinv=DampedPinv(alpha0=0.02, h_s=5.0),
        ),
        TaskStack([look, plane, posture], pinv=PlainPinv(), h_measure="task"),
        TaskStack([plane, PositionTask(gain=2.0)], monitors=[posture], pinv=PlainPinv()),
        TaskStack([posture]),  # nothing measured: σ_min 0, the whole null space
    ]


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_task_step_equals_the_python_step(name: str) -> None:
    bot = UR5 if name == "ur5" else robot(name)
    chain, q0 = bot.chain, bot.q[0]
    reference = _reference(chain, q0)
    for stack in _stacks(chain, q0):
        controller = TaskController(chain, stack)
        for t in (0.0, 0.37):
            q = q0 + 0.05 * RNG.standard_normal(chain.dof)
            assert_same(*_both(controller, t, q, reference.sample(t)))
        _loop(controller, reference, q0, 10)
        assert controller._fast is not None and controller._fast[2] is not None


def _errors(
    controller: Any, q: Any, sample: Any, kind: type[Exception] = CgaError
) -> list[tuple[type, str]]:
    got = []
    for path in ("auto", "python"):
        with use_path(path), pytest.raises(kind) as info:
            controller.step(0.0, q, sample)
        got.append((type(info.value), str(info.value)))
    return got


def test_bad_input_gives_the_same_errors_on_both_paths() -> None:
    chain, q0 = UR5.chain, UR5.q[0]
    sample = _reference(chain, q0).sample(0.0)
    stack = _stacks(chain, q0)[0]
    for controller in (TrackingController(chain, TaskLaw()), TaskController(chain, stack)):
        bad_q = q0.copy()
        bad_q[2] = np.nan
        cases = ((bad_q, NonFiniteError), (q0[:5], ShapeError), (list(bad_q), NonFiniteError),
                 (np.zeros((6, 1)), ShapeError), (["a"] * 6, InvalidInputError))  # fmt: skip
        for q, kind in cases:
            (a, text_a), (b, text_b) = _errors(controller, q, sample)
            assert a is b and issubclass(a, kind) and text_a == text_b, (text_a, text_b)
        for not_a_sample in ("not a sample", None, q0[:3]):
            (a, text_a), (b, text_b) = _errors(controller, q0, not_a_sample, InvalidInputError)
            assert a is b and text_a == text_b and "ref must be a ReferenceSample" in text_a
        # a list or a strided view of good numbers is converted, as the Python path does
        wide = np.stack([q0, q0], axis=1)[:, 0]
        assert_same(*_both(controller, 0.0, wide, sample))
        assert_same(*_both(controller, 0.0, list(q0), sample))


def test_outputs_do_not_share_memory_and_pickle() -> None:
    chain, q0 = UR5.chain, UR5.q[0]
    reference = _reference(chain, q0)
    for controller in (TrackingController(chain, TaskLaw()),
                       TaskController(chain, _stacks(chain, q0)[1])):  # fmt: skip
        a = controller.step(0.0, q0, reference.sample(0.0))
        b = controller.step(0.1, q0 + 0.1, reference.sample(0.1))
        arrays = [getattr(a, k) for k in ARRAYS] + [getattr(a.info.task, k) for k in TASK[:8]]
        others = [getattr(b, k) for k in ARRAYS] + [getattr(b.info.task, k) for k in TASK[:8]]
        arrays += list(a.residuals.values())
        others += list(b.residuals.values())
        assert not any(np.shares_memory(x, y) for x in arrays for y in others)
        assert not np.allclose(a.qdot, b.qdot)
        copy = pickle.loads(pickle.dumps(a))  # the info's task made on the way
        assert type(copy.info).__name__ in ("SolveInfo", "TaskSolveInfo")
        _close(copy.info.task.J, a.info.task.J, "pickled task")
        _close(copy.qdot, a.qdot, "pickled qdot")


def test_replacing_the_law_rebuilds_the_compiled_step() -> None:
    chain, q0 = UR5.chain, UR5.q[0]
    sample = _reference(chain, q0).sample(0.0)
    controller = TrackingController(chain, TaskLaw(k1=1.0))
    first = controller.step(0.0, q0, sample)
    controller.law = TaskLaw(k1=4.0, combination="position")
    fast, slow = _both(controller, 0.0, q0, sample)
    assert_same(fast, slow)
    assert not np.allclose(fast.qdot, first.qdot)


class _Subclass(TrackingController):
    pass


def test_a_controller_without_a_compiled_form_steps_in_python() -> None:
    chain, q0 = UR5.chain, UR5.q[0]
    sample = _reference(chain, q0).sample(0.0)
    plain = TrackingController(UR5.pinocchio, TaskLaw())  # another kinematics provider
    sub = _Subclass(chain, TaskLaw())
    for controller in (plain, sub):
        out = controller.step(0.0, q0, sample)
        assert controller._fast is not None and controller._fast[2] is None
        want = controller.python_step(0.0, q0, sample)
        for name in ARRAYS:
            np.testing.assert_array_equal(getattr(out, name), getattr(want, name))


def test_the_environment_selects_the_python_step() -> None:
    code = (
        "import numpy as np; from cgactl import robots; from cgactl.control import *;"
        "c = TrackingController(robots.load('paper_arm').cga_chain('arm'), TaskLaw());"
        "s = CircleReference().sample(0.0); c.step(0.0, np.zeros(6), s);"
        "print(c._fast[2].step(0.0, np.zeros(6), s) is None)"
    )
    for value, python in (("python", "True"), ("auto", "False")):
        env = {**os.environ, "CGACTL_PATH": value}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        assert out.stdout.strip() == python, out.stderr
