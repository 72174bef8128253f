"""The compiled step over Pinocchio (cgactl.control.compiled.task_feed): the provider's
``kinematics_feed`` fill against its own ``kinematics(q)`` on every shipped chain, whole runs
(ZOH and RK4, every combination and orientation mode) on both paths against the Python
objects, the path switch, and the same errors on both paths (NaN q, wrong shape, a diverging
run). The shipped studies' pinocchio cases are in test_compiled_studies.py."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

from cgactl import robots
from cgactl.baselines.pinocchio_kinematics import PinocchioKinematics
from cgactl.chain.kernels import packed_size
from cgactl.control import (
    CallableReference,
    CircleReference,
    SetPoint,
    TaskLaw,
    TrackingController,
    simulate,
    use_path,
)
from cgactl.errors import CgaError, InvalidInputError, ShapeError, SimulationError

#: [m, rad] the fill computes the pose oMb⁻¹ oMt in numba rather than by Pinocchio's SE3
#: product: the same operations, so equal up to how either compiler orders them.
KIN_TOL = 1e-15
TOL = 1e-12  # [rad] trajectories, as every compiled path
CHAINS = [
    (name, chain) for name in robots.names() for chain in robots.load(name).chains
]  # fmt: skip
RNG = np.random.default_rng(11)


def _ur5() -> tuple[Any, Any, np.ndarray]:
    entry = robots.load("ur5")
    kin = entry.pinocchio_kinematics("arm")
    q0 = np.array(entry.chain("arm").q_nominal, dtype=np.float64)
    return entry, kin, q0


def _fill_and_compare(kin: Any, qs: list[np.ndarray]) -> None:
    buffer = np.full(packed_size(kin.dof), np.nan)
    fill = kin.kinematics_feed(buffer)
    assert fill is not None
    for q in qs:
        fill(q)
        n = kin.dof
        J_xw = buffer[25 : 25 + 6 * n].reshape(6, n)
        fed = {"pose": buffer[:16].reshape(4, 4), "position": buffer[16:19],
               "line": buffer[19:25], "J_x": J_xw[:3], "J_w": J_xw[3:],
               "J_L": buffer[25 + 6 * n :].reshape(6, n)}  # fmt: skip
        want = kin.kinematics(q)
        for name, value in fed.items():
            np.testing.assert_allclose(
                value, getattr(want, name), rtol=0, atol=KIN_TOL, err_msg=name
            )


@pytest.mark.parametrize(("robot", "chain"), CHAINS)
def test_feed_fills_what_kinematics_returns(robot: str, chain: str) -> None:
    kin = robots.load(robot).pinocchio_kinematics(chain)
    _fill_and_compare(kin, [RNG.uniform(-2.0, 2.0, kin.dof) for _ in range(8)])


def test_feed_with_the_root_as_base() -> None:
    entry, _, _ = _ur5()
    kin = PinocchioKinematics(entry.model, "tool0")  # base: the model root (LWA Jacobian)
    assert kin.base_id is None
    _fill_and_compare(kin, [RNG.uniform(-2.0, 2.0, kin.dof) for _ in range(8)])


LAWS = [
    TaskLaw(k1=5.0, k2=5.0, orientation_mode=mode, combination=comb, pinv=pinv)
    for mode, comb, pinv in itertools.product(
        ("direction", "line"), ("stacked", "priority", "position", "orientation"),
        ("dls", "plain"),
    )
]  # fmt: skip


@pytest.mark.parametrize("integrator", ["zoh", "rk4"])
@pytest.mark.parametrize(
    "law", LAWS, ids=lambda w: f"{w.orientation_mode}-{w.combination}-{type(w.pinv).__name__}"
)
def test_whole_runs_agree_on_both_paths(integrator: str, law: TaskLaw) -> None:
    _, kin, q0 = _ur5()
    start = kin.kinematics(q0)
    ref = CircleReference(centre=start.position - np.array([0.05, 0.0, 0.0]), radius=0.05,
                          omega=np.pi, plane="xy", direction=start.direction)  # fmt: skip
    controller = TrackingController(kin, law, name="pinocchio")
    args = {"dt": 1e-2, "duration": 2.0, "integrator": integrator, "lower": -3.0, "upper": 3.0}
    fast = simulate(controller, ref, q0, **args)  # type: ignore[arg-type]
    with use_path("python"):
        slow = simulate(controller, ref, q0, **args)  # type: ignore[arg-type]
    assert (fast.path, slow.path) == ("compiled-step", "python")
    assert fast.compute_time.shape == slow.compute_time.shape and (fast.compute_time > 0).all()
    for name in ("q", "qdot", "pose", "position", "direction", "ref_position", "ref_velocity",
                 "ref_direction", "e_p", "e_o", "V_p", "V_o", "alpha", "h", "manipulability",
                 "sigma_min", "limit_margin"):  # fmt: skip
        np.testing.assert_allclose(
            getattr(fast, name), getattr(slow, name), rtol=0, atol=TOL, err_msg=name
        )
    np.testing.assert_allclose(fast.condition, slow.condition, rtol=1e-9)


class _NoFeed:
    """A provider with the hook that declines (returns None)."""

    def __init__(self, kin: Any) -> None:
        self.kin, self.dof, self.joint_names = kin, kin.dof, kin.joint_names

    def kinematics(self, q: Any) -> Any:
        return self.kin.kinematics(q)

    def kinematics_feed(self, buffer: np.ndarray) -> None:
        return None


def test_path_switch() -> None:
    _, kin, q0 = _ur5()
    law = TaskLaw()

    def path(provider: Any, ref: Any) -> str:
        controller = TrackingController(provider, law)
        return simulate(controller, ref, q0, dt=0.1, duration=0.2).path

    assert path(kin, SetPoint(np.array([0.3, 0.1, 0.4]))) == "compiled-step"
    assert path(kin, CallableReference(lambda t: CircleReference().sample(t))) == "python"
    assert path(_NoFeed(kin), SetPoint(np.array([0.3, 0.1, 0.4]))) == "python"
    with use_path("python"):
        assert path(kin, SetPoint(np.array([0.3, 0.1, 0.4]))) == "python"


def _both(fn: Any) -> list[CgaError]:
    """``fn()``'s exception on the compiled-step path and on the Python path."""
    errors = []
    for path in ("auto", "python"):
        with use_path(path), pytest.raises(CgaError) as info:
            fn()
        errors.append(info.value)
    return errors


def _slider() -> PinocchioKinematics:
    """Three prismatic joints along x, y, z in Pinocchio: the error grows by 1 − k·dt."""
    model = pin.Model()
    parent = 0
    for name, joint in (("x", pin.JointModelPX()), ("y", pin.JointModelPY()),
                        ("z", pin.JointModelPZ())):  # fmt: skip
        parent = model.addJoint(parent, joint, pin.SE3.Identity(), name)
    model.addFrame(pin.Frame("tip", parent, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    return PinocchioKinematics(model, "tip")


def test_bad_input_gives_the_same_errors_on_both_paths() -> None:
    _, kin, q0 = _ur5()
    controller = TrackingController(kin, TaskLaw(), name="pinocchio")
    target = SetPoint(np.array([0.3, 0.1, 0.4]))
    nan_q = q0.copy()
    nan_q[1] = np.nan
    a, b = _both(lambda: simulate(controller, target, nan_q, dt=0.01, duration=0.1))
    assert type(a) is type(b) is SimulationError
    assert str(a) == str(b) and "step 0" in str(a) and "index 1" in str(a)
    a, b = _both(lambda: simulate(controller, target, np.zeros(5), duration=0.1))
    assert type(a) is type(b) is ShapeError and str(a) == str(b)
    for integrator in ("zoh", "rk4"):  # k·dt = 3: the error is multiplied by −2 every step
        slide = TrackingController(_slider(), TaskLaw(k1=300.0, combination="position"))
        goal = SetPoint(np.array([0.1, -0.2, 0.3]))
        args = {"dt": 0.01, "duration": 30.0, "integrator": integrator}
        with use_path("auto"):
            assert simulate(slide, goal, np.zeros(3), dt=0.01, duration=0.05).path == (
                "compiled-step"
            )
        a, b = _both(lambda c=slide, r=goal, a=args: simulate(c, r, np.zeros(3), **a))
        assert type(a) is type(b) is SimulationError
        assert str(a) == str(b) and a.step == b.step > 100, (str(a), str(b))


class _FailingFeed(_NoFeed):
    """A provider whose fill raises a CgaError at its third call."""

    def kinematics_feed(self, buffer: np.ndarray) -> Any:  # type: ignore[override]
        inner = self.kin.kinematics_feed(buffer)
        calls = []

        def fill(q: np.ndarray) -> None:
            calls.append(1)
            if len(calls) == 3:
                raise InvalidInputError("the provider failed here")
            inner(q)

        return fill


def test_a_failing_fill_names_its_step() -> None:
    _, kin, q0 = _ur5()
    controller = TrackingController(_FailingFeed(kin), TaskLaw())
    with pytest.raises(SimulationError) as info:
        simulate(controller, SetPoint(np.array([0.3, 0.1, 0.4])), q0, dt=0.01, duration=0.1)
    assert info.value.step == 2 and "the provider failed here" in str(info.value)
