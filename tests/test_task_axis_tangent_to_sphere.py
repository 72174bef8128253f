"""The ``axis_tangent_to_sphere`` task on the ur5: its residual against the point-line distance
from Pinocchio's frame placement (numpy, 1e-12), its Jacobian and feed-forward against central
finite differences, the Euclidean twin equal to the CGA task (1e-12), the compiled loops equal
to the Python loop (1e-12 rad), closed loops of the task controller and the task QP over both
kinematics that bring the axis onto the ball (below 1e-4 m), a study file with the type, and
its errors (a negative radius, a NaN centre, the axis through the centre)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

from cgactl import robots
from cgactl.baselines.qp_tasks import TaskQPController
from cgactl.baselines.twins import evaluate_twin
from cgactl.control import SetPoint, simulate, use_path
from cgactl.control.tasks import (
    AxisTangentToSphere,
    PostureTask,
    TaskController,
    TaskInput,
    TaskStack,
    ToolSource,
)
from cgactl.errors import DegenerateGeometryError, NonFiniteError, SimulationError

ENTRY = robots.load("ur5")
CHAIN, PIN = ENTRY.cga_chain("arm"), ENTRY.pinocchio_kinematics("arm")
Q0 = np.array(ENTRY.chain("arm").q_nominal)
RNG = np.random.default_rng(23)
LIMITS = {"lower": -2 * np.pi, "upper": 2 * np.pi, "velocity_limit": 3.0}
VELOCITY = np.array([0.02, -0.03, 0.01])


def _ball(q: np.ndarray, **kwargs: Any) -> AxisTangentToSphere:
    """A ball 8 cm beside the tool axis, 0.3 m ahead of the tool point at q (radius 5 cm)."""
    kin = CHAIN.kinematics(q)
    side = np.cross(kin.direction, [0.3, 0.5, 0.8])
    side /= np.linalg.norm(side)
    centre = kin.position + 0.3 * kin.direction + 0.08 * side
    return AxisTangentToSphere(centre=centre, radius=0.05, name="ball", **kwargs)


def _closed_form(task: AxisTangentToSphere, q: np.ndarray, t: float) -> float:
    """|(c(t) − a) × u| − ρ for the tool axis (a, u) from Pinocchio's frame placement."""
    data = PIN.model.createData()
    pin.framesForwardKinematics(PIN.model, data, PIN.map.to_pinocchio(q, None))
    placement = data.oMf[PIN.tip_id]
    R, p = placement.rotation, placement.translation
    a, u = R @ PIN.ee_line_point + p, R @ PIN.ee_direction
    centre = task.target.centre + t * task.target.velocity
    return float(np.linalg.norm(np.cross(centre - a, u))) - task.target.radius


def _cga(task: Any, q: np.ndarray, t: float) -> Any:
    return task.evaluate(TaskInput(q, CHAIN.kinematics(q), None, t, ToolSource(CHAIN)))


def test_residual_jacobian_feedforward_and_twin_at_random_q() -> None:
    task = _ball(Q0, velocity=VELOCITY)
    h = 1e-6
    for _ in range(8):
        q, t = Q0 + RNG.uniform(-0.5, 0.5, Q0.size), float(RNG.uniform(0.0, 2.0))
        value = _cga(task, q, t)
        assert value.residual.shape == (1,) and value.jacobian.shape == (1, 6)
        assert abs(value.residual[0] - _closed_form(task, q, t)) <= 1e-12
        fd = np.array([
            (_cga(task, q + h * e, t).residual[0] - _cga(task, q - h * e, t).residual[0]) / (2 * h)
            for e in np.eye(Q0.size)
        ])  # fmt: skip
        np.testing.assert_allclose(value.jacobian[0], fd, rtol=1e-7, atol=1e-9)
        rate = -(_cga(task, q, t + h).residual[0] - _cga(task, q, t - h).residual[0]) / (2 * h)
        assert value.feedforward[0] == pytest.approx(rate, rel=1e-7, abs=1e-10)
        np.testing.assert_array_equal(value.independent, value.jacobian)
        twin = evaluate_twin(task, TaskInput(q, PIN.kinematics(q), None, t, ToolSource(PIN)))
        for a, b in zip(value[:4], twin[:4], strict=True):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def _stack(**kwargs: Any) -> TaskStack:
    return TaskStack([_ball(Q0, gain=10.0, **kwargs), PostureTask(Q0, gain=0.5, priority=1)])


@pytest.mark.parametrize("kinematics", [CHAIN, PIN], ids=["cga", "pinocchio"])
def test_compiled_loops_equal_the_python_loop_and_reach_the_ball(kinematics: Any) -> None:
    reference = SetPoint(CHAIN.kinematics(Q0).position)
    args = {"dt": 1e-2, "duration": 1.5}
    for make in (
        lambda: TaskController(kinematics, _stack(velocity=VELOCITY)),
        lambda: TaskQPController(kinematics, _stack(velocity=VELOCITY), dt=1e-2, **LIMITS),
    ):
        fast = simulate(make(), reference, Q0, **args)
        with use_path("python"):
            slow = simulate(make(), reference, Q0, **args)
        assert fast.path in ("compiled", "compiled-step") and fast.path_reason == ""
        assert slow.path == "python"
        np.testing.assert_allclose(fast.q, slow.q, rtol=0, atol=1e-12)
        residual = fast.residuals["ball"][:, 0]
        assert residual[0] == pytest.approx(0.03, abs=1e-12)  # 8 cm from the axis, ρ = 5 cm
        assert abs(residual[-1]) < 1e-4
        # check the converged geometry independently: Pinocchio's frame placement
        assert abs(_closed_form(_ball(Q0, velocity=VELOCITY), fast.q[-1], 1.5)) < 1e-4


STUDY = """
name = "ball"
conventions = "step k sees the targets at t_k (ZOH)"
robot = "ur5"
dt = 0.01
duration = 1.5
transient = 1.0
store_every = 1
replay = false
metrics = ["residual_max_ss"]

[[tasks]]
name = "ball"
type = "axis_tangent_to_sphere"
centre = "tip"
tip_offset = [0.08, 0.0, -0.3]
radius = {radius}
gain = 10.0

[[methods]]
name = "cga"
kind = "cga"

[[methods]]
name = "pinocchio"
kind = "pinocchio"

[[methods]]
name = "qp"
kind = "qp"
"""


def test_a_study_file_with_the_type_validates_and_runs(tmp_path: Path) -> None:
    from cgactl.studies.cases import run_case
    from cgactl.studies.errors import StudySpecError
    from cgactl.studies.spec import expand_cases, load_study

    path = tmp_path / "ball.toml"
    path.write_text(STUDY.format(radius=0.05))
    cases = expand_cases(load_study(path))
    assert [c.method.kind for c in cases] == ["cga", "pinocchio", "qp"]
    for case in cases:
        result = run_case(case, lambda fraction: None)
        residual = result.arrays["arm.residual:ball"]
        assert residual[0, 0] == pytest.approx(0.03, abs=1e-9), case.name  # tool points down
        assert result.metrics["residual_max_ss"] < 1e-4, case.name
        assert result.info["tasks"][0]["entity"] == "sphere"
    path.write_text(STUDY.format(radius=-0.05))
    with pytest.raises(StudySpecError, match="radius must be > 0") as info:
        load_study(path)
    assert info.value.key == "tasks[0].radius"


def test_bad_input_and_the_axis_through_the_centre_give_specific_errors() -> None:
    with pytest.raises(DegenerateGeometryError, match="radius must be > 0"):
        AxisTangentToSphere(centre=[0.1, 0.0, 0.3], radius=-0.05)
    with pytest.raises(NonFiniteError, match="centre"):
        AxisTangentToSphere(centre=[np.nan, 0.0, 0.3], radius=0.05)
    kin = CHAIN.kinematics(Q0)
    through = AxisTangentToSphere(centre=kin.position + 0.3 * kin.direction, radius=0.05)
    with pytest.raises(DegenerateGeometryError, match="passes through the sphere's centre"):
        _cga(through, Q0, 0.0)
    with pytest.raises(DegenerateGeometryError, match="passes through the sphere's centre"):
        evaluate_twin(through, TaskInput(Q0, PIN.kinematics(Q0), None, 0.0, ToolSource(PIN)))
    reference = SetPoint(kin.position)
    for provider in (CHAIN, PIN):
        for path in ("auto", "python"):
            with use_path(path), pytest.raises(SimulationError) as info:
                simulate(TaskController(provider, TaskStack([through])), reference, Q0,
                         dt=1e-2, duration=0.1)  # fmt: skip
            assert info.value.step == 0
            assert "passes through the sphere's centre" in str(info.value), (provider, path)
