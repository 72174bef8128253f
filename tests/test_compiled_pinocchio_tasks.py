"""The compiled task-list step over Pinocchio (cgactl.control.compiled.task_feed with the
compiled Euclidean twins of baselines.twins): every shipped task-list study's
``pinocchio`` case through it (path "compiled-step") and through the Python loop, with the same
joint trajectories (≤ 1e-12 rad at every step), residuals and metrics (durations capped as in
test_compiled_task_studies.py, whose rank-deficiency rule for the condition number is used);
every compiled twin, through the generated dispatch and the packed feed, against the task's
CGA form on the ur5's CGA chain (an independent algebra) at random configurations; the
fall-back with its reason; and the same errors on both paths (NaN q, a wrong shape, a
degenerate task, a diverging run)."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from inner_loop import inner_loop
from test_compiled_studies import CAP, TOL, _departure, _same_metric
from test_compiled_task_studies import _rank_deficient

from cgactl import robots
from cgactl.baselines.pinocchio_kinematics import PinocchioKinematics
from cgactl.chain.kernels import packed_size
from cgactl.control import CircleReference, PlainPinv, SetPoint, simulate, use_path
from cgactl.control.compiled import layout as lay
from cgactl.control.tasks import (
    AbovePlane,
    AxisInPlane,
    AxisOnLine,
    AxisTangentToSphere,
    AxisThroughPoint,
    DirectionTask,
    InsideSphere,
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
    TaskInput,
    TaskStack,
    ToolSource,
)
from cgactl.errors import CgaError, ShapeError, SimulationError
from cgactl.studies import STUDIES_DIR
from cgactl.studies.cases import run_case
from cgactl.studies.spec import CaseSpec, expand_cases, load_study

TWIN_TOL = 1e-12  # [task units] compiled twin vs the CGA form (as tests/test_control_tasks.py)
RANK_CUT_TOL = 1e-10  # [rad/s, m, rad] commands of a list with a rank cut (see its test)
RNG = np.random.default_rng(12)


def _cases() -> list[Any]:
    params = []
    for file in sorted(STUDIES_DIR.glob("*.toml")):
        study = load_study(file)
        if not study.uses_tasks:
            continue
        short = replace(study, duration=min(study.duration, CAP),
                        transient=min(study.transient, 0.5 * CAP), store_every=1)  # fmt: skip
        for case in expand_cases(short):
            if case.method.kind == "pinocchio":
                params.append(pytest.param(case, id=f"{study.name}/{case.name}"))
    return inner_loop(params)


def test_every_task_study_has_a_pinocchio_case() -> None:
    assert len(_cases()) >= 5


@pytest.mark.parametrize("case", _cases())
def test_compiled_step_and_python_agree_on_the_studies(case: CaseSpec) -> None:
    compiled = run_case(case, lambda fraction: None)
    with use_path("python"):
        python = run_case(case, lambda fraction: None)
    assert compiled.info["path"] == ["compiled-step"] and python.info["path"] == ["python"]
    departure = _departure(compiled, python)
    assert departure.max() <= TOL, f"compiled-step departs by {departure.max():.3g} rad"
    residuals = [k for k in python.arrays if ".residual" in k or k.endswith(".nullspace_dim")]
    assert residuals
    for key in residuals:
        np.testing.assert_allclose(compiled.arrays[key], python.arrays[key], rtol=0, atol=TOL,
                                   err_msg=key)  # fmt: skip
    noisy = {"max_condition"} if _rank_deficient(python) else set()
    bad = {
        k: (v, compiled.metrics[k])
        for k, v in python.metrics.items()
        if k not in noisy and not _same_metric(k, v, compiled.metrics[k], python)
    }
    assert not bad, bad


# ------------------------------------------------------------------ the twins one by one
def _ur5() -> tuple[PinocchioKinematics, np.ndarray]:
    entry = robots.load("ur5")
    return entry.pinocchio_kinematics("arm"), np.array(entry.chain("arm").q_nominal)


def _every_task(kin: PinocchioKinematics, q0: np.ndarray) -> list[Any]:
    """One task of every shipped type near the tool at q0 (moving targets where they can)."""
    start = kin.kinematics(q0)
    x, n = start.position, start.direction
    v = np.array([0.01, -0.02, 0.03])
    side = np.cross(n, [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    rot = pin.utils.rpyToMatrix(0.2, -0.3, 0.4) @ start.pose[:3, :3]
    return [
        PositionTask(), PositionTask(x + 0.05, velocity=v, name="p2"), DirectionTask(),
        DirectionTask([0.0, 0.6, -0.8], name="d2"), LineTask(), PoseTask(x, rotation=rot),
        PoseTask(name="pose_ref", rotation=rot.T), PostureTask(q0 + 0.1),
        PointOnPlane(normal=[0.0, 0.6, 0.8], offset=0.3, velocity=v),
        AbovePlane(normal=[1.0, 0.0, 0.0], offset=0.1, velocity=v, rate=5.0),
        PointOnSphere(centre=x + 0.1, radius=0.2, velocity=v),
        OutsideSphere(centre=x - 0.1, radius=0.05, velocity=v, rate=5.0),
        InsideSphere(centre=x + 0.05, radius=0.3, velocity=v, rate=5.0),
        PointOnLine(point=x + 0.1 * side, direction=[0.0, 0.0, 1.0], velocity=v),
        PointOnCircle(centre=x + 0.05, normal=[1.0, 0.0, 0.0], radius=0.2, velocity=v),
        AxisThroughPoint(point=x + 0.3 * n + 0.05 * side, velocity=v),
        AxisOnLine(point=x + 0.04 * side, direction=-n, velocity=v),
        AxisInPlane(normal=[0.0, 0.0, 1.0], offset=float(x[2]) + 0.01, velocity=v),
        AxisTangentToSphere(centre=x + 0.3 * n - 0.07 * side, radius=0.04, velocity=v),
    ]  # fmt: skip


def _names(tasks: list[Any]) -> list[Any]:
    """Give every task a unique name (a stack needs them)."""
    for i, task in enumerate(tasks):
        task.name = f"{task.type}_{i}"
    return tasks


def test_every_compiled_twin_equals_the_cga_form() -> None:
    kin, q0 = _ur5()
    chain = robots.load("ur5").cga_chain("arm")
    tasks = _names(_every_task(kin, q0))
    reference = CircleReference(centre=kin.kinematics(q0).position, radius=0.1, omega=2.0,
                                plane="yz", direction=[0.0, 0.0, -1.0])  # fmt: skip
    n, dof = len(tasks), kin.dof
    m = max(max(t.dim for t in tasks), dof)
    buffer = np.zeros(packed_size(dof))
    values = np.full(2 * n * m + 2 * n * m * dof + 2 * n * m, np.nan)
    ref = np.zeros(lay.REF_SIZE)
    fill = kin.task_feed(tasks, m, buffer, values, ref)
    assert callable(fill)
    a, b = n * m, n * m * dof
    res, ff = values[:a].reshape(n, m), values[a : 2 * a].reshape(n, m)
    jac = values[2 * a : 2 * a + b].reshape(n, m, dof)
    ind = values[2 * a + b : 2 * a + 2 * b].reshape(n, m, dof)
    bas = values[2 * a + 2 * b :].reshape(n, 2, m)
    for trial in range(12):
        q = q0 + RNG.uniform(-0.6, 0.6, dof)
        t = 0.37 * trial
        sample = reference.sample(t)
        ref[lay.R_POS : lay.R_POS + 3], ref[lay.R_VEL : lay.R_VEL + 3] = (
            sample.position,
            sample.velocity,
        )
        ref[lay.R_DIR : lay.R_DIR + 3], ref[lay.R_RATE : lay.R_RATE + 3] = (
            sample.direction, sample.direction_rate)  # fmt: skip
        fill(q, t)
        state = TaskInput(q, chain.kinematics(q), sample, t, ToolSource(chain))
        for i, task in enumerate(tasks):
            want = task.evaluate(state)
            d, r = task.dim, want.independent.shape[0]
            got = {"residual": res[i, :d], "jacobian": jac[i, :d], "feedforward": ff[i, :d],
                   "independent": ind[i, :r]}  # fmt: skip
            for name, value in got.items():
                np.testing.assert_allclose(value, getattr(want, name), rtol=0, atol=TWIN_TOL,
                                           err_msg=f"{task.type} {name}")  # fmt: skip
            if want.basis is not None:
                np.testing.assert_allclose(bas[i, :2, :d], want.basis, rtol=0, atol=TWIN_TOL)


def test_a_task_without_a_compiled_twin_falls_back_and_says_why() -> None:
    kin, q0 = _ur5()

    class Mine(PositionTask):
        """A subclass: no compiled twin (its Python twin is PositionTask's)."""

    controller = TaskController(kin, TaskStack([Mine(kin.kinematics(q0).position)]))
    run = simulate(controller, SetPoint(np.zeros(3)), q0, dt=0.01, duration=0.05)
    assert run.path == "python"
    assert "task 'position' (Mine) has no compiled form" in run.path_reason
    controller = TaskController(kin, TaskStack([PositionTask()]))
    assert simulate(controller, SetPoint(np.zeros(3)), q0, dt=0.01, duration=0.05).path == (
        "compiled-step"
    )
    with use_path("python"):
        run = simulate(controller, SetPoint(np.zeros(3)), q0, dt=0.01, duration=0.05)
    assert run.path == "python" and "'python'" in run.path_reason


@pytest.mark.parametrize("integrator", ["zoh", "rk4"])
def test_a_three_level_list_agrees_with_rk4_and_zoh(integrator: str) -> None:
    kin, q0 = _ur5()
    x = kin.kinematics(q0).position
    stack = TaskStack([PointOnPlane(normal=[0, 0, 1.0], offset=float(x[2]), gain=5.0),
                       PositionTask(priority=1, gain=2.0), PostureTask(q0, priority=2)],
                      monitors=[OutsideSphere(centre=x + 0.1, radius=0.04, rate=5.0)])  # fmt: skip
    ref = CircleReference(centre=x - [0.05, 0.0, 0.0], radius=0.05, omega=np.pi, plane="xy",
                          direction=[0.0, 0.0, -1.0])  # fmt: skip
    controller = TaskController(kin, stack, name="pinocchio")
    args = {"dt": 1e-2, "duration": 1.0, "integrator": integrator}
    fast = simulate(controller, ref, q0, **args)  # type: ignore[arg-type]
    with use_path("python"):
        slow = simulate(controller, ref, q0, **args)  # type: ignore[arg-type]
    assert (fast.path, slow.path) == ("compiled-step", "python")
    np.testing.assert_allclose(fast.q, slow.q, rtol=0, atol=TOL)
    # the pen's row n·J_x lies in the span of the trace task's J_x (σ ~1e-17 in the second
    # level, cut by rtol): the commands differ by up to ~4e-12 rad/s at dt = 10 ms, rounding
    # amplified by that cut, while the trajectories agree to TOL
    for name in ("qdot", "pose", "e_p", "e_o", "V_p", "alpha", "h", "sigma_min",
                 "nullspace_dim"):  # fmt: skip
        np.testing.assert_allclose(getattr(fast, name), getattr(slow, name), rtol=0,
                                   atol=RANK_CUT_TOL, err_msg=name)  # fmt: skip
    for name, value in slow.residuals.items():
        np.testing.assert_allclose(fast.residuals[name], value, rtol=0, atol=TOL, err_msg=name)


# ------------------------------------------------------------------ bad input
def _both(fn: Any) -> list[CgaError]:
    """``fn()``'s exception on the compiled-step path and on the Python path."""
    errors = []
    for path in ("auto", "python"):
        with use_path(path), pytest.raises(CgaError) as info:
            fn()
        errors.append(info.value)
    return errors


def _slider() -> PinocchioKinematics:
    """Three prismatic joints along x, y, z in Pinocchio."""
    model = pin.Model()
    parent = 0
    for name, joint in (("x", pin.JointModelPX()), ("y", pin.JointModelPY()),
                        ("z", pin.JointModelPZ())):  # fmt: skip
        parent = model.addJoint(parent, joint, pin.SE3.Identity(), name)
    model.addFrame(pin.Frame("tip", parent, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    return PinocchioKinematics(model, "tip")


def test_bad_input_gives_the_same_errors_on_both_paths() -> None:
    kin, q0 = _ur5()
    start = kin.kinematics(q0)
    reference = SetPoint(start.position, start.direction)
    posture = PostureTask(q0, priority=1)
    controller = TaskController(kin, TaskStack([PositionTask(), posture]))
    nan_q = q0.copy()
    nan_q[1] = np.nan
    a, b = _both(lambda: simulate(controller, reference, nan_q, dt=0.01, duration=0.1))
    assert type(a) is type(b) is SimulationError
    assert str(a) == str(b) and "step 0" in str(a) and "index 1" in str(a)
    a, b = _both(lambda: simulate(controller, reference, np.zeros(5), duration=0.1))
    assert type(a) is type(b) is ShapeError and str(a) == str(b)
    slider = _slider()
    cases = [  # degenerate geometry at step 0 (the tool point at the sphere's centre), a
        # diverging run (k·dt = 3: the error is multiplied by −2 every step)
        (kin, q0, [PointOnSphere(centre=start.position, radius=0.1), posture]),
        (slider, np.zeros(3), [PostureTask([0.1, -0.2, 0.3], gain=300.0)]),
        (slider, np.zeros(3), [PositionTask([0.1, -0.2, 0.3], gain=300.0)]),
    ]
    for provider, q, tasks in cases:
        ctrl = TaskController(provider, TaskStack(tasks, pinv=PlainPinv()))
        if tasks[0].gain[0] == 300.0:
            with use_path("auto"):
                run = simulate(ctrl, reference, q, dt=0.01, duration=0.05)
            assert run.path == "compiled-step"
        for integrator in ("zoh", "rk4"):
            a, b = _both(lambda c=ctrl, q=q, i=integrator: simulate(
                c, reference, q, dt=0.01, duration=30.0, integrator=i))  # fmt: skip
            assert type(a) is type(b) is SimulationError
            assert str(a) == str(b) and a.step == b.step, (str(a), str(b))
            assert a.step > 100 if tasks[0].gain[0] == 300.0 else a.step == 0
