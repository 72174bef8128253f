"""The task QP's fast path (compiled tasks, rows and level QPs around the same warm-started OSQP
problems) against its Python path, over cgactl's SerialChain (compiled CGA tasks) and over
Pinocchio (its task_feed hook: Pinocchio's fill and the compiled Euclidean twins): the same
study trajectories and metrics, the same steps (along a closed loop and at random
configurations), the same errors (NaN q, a wrong shape, an infeasible QP, a diverging run).

Tolerances. Both paths hand OSQP the same QPs up to the summation order of their data (numba
loops vs BLAS; the tasks themselves are evaluated operation for operation alike) and OSQP's
answer is re-solved exactly on its active set, so the paths differ by rounding carried through
the KKT system of each level: at most cond(P)·machine epsilon relatively, with ``P = JᵀJ + εI``
(ε = 1e-6). The study trajectories agree to TOL = 1e-12 rad at every step; should a case not,
the bound is the Python path's own sensitivity (as in ``test_qp_fast.py``): the fast path stays
within max(TOL, SENSITIVITY × the departure of the Python run started 1e-15 rad away). Metrics
are compared as in ``test_compiled_task_studies.py`` (``max_condition`` only where σ_min is above
rounding).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from inner_loop import inner_loop
from task_fixtures import robot
from test_compiled_pinocchio_tasks import _slider as pinocchio_slider
from test_compiled_studies import CAP, TOL, _departure, _same_metric
from test_compiled_task_studies import _rank_deficient

import cgactl.control
from cgactl import SerialChain
from cgactl.baselines.errors import QPSolveError
from cgactl.baselines.qp_tasks import TaskQPController
from cgactl.control import CircleReference, ControlOutput, SetPoint, simulate, use_path
from cgactl.control.tasks import (
    DirectionTask,
    InsideSphere,
    OutsideSphere,
    PositionTask,
    PostureTask,
    TaskStack,
)
from cgactl.errors import NonFiniteError, ShapeError, SimulationError
from cgactl.studies import STUDIES_DIR
from cgactl.studies.cases import run_case
from cgactl.studies.spec import CaseSpec, expand_cases, load_study

PERTURBATION = 1e-15  # [rad]
SENSITIVITY = 1e3
UR5 = robot("ur5")
#: the kinematics the fast path runs over: cgactl's chain (compiled CGA tasks) and Pinocchio
#: (its task_feed hook: Pinocchio's fill and the compiled Euclidean twins)
PROVIDERS: dict[str, Any] = {"cga": UR5.chain, "pinocchio": UR5.pinocchio}


def _cases() -> list[Any]:
    params = []
    for file in sorted(STUDIES_DIR.glob("*.toml")):
        study = load_study(file)
        if not study.uses_tasks:
            continue
        short = replace(study, duration=min(study.duration, CAP),
                        transient=min(study.transient, 0.5 * CAP), store_every=1)  # fmt: skip
        for case in expand_cases(short):
            if case.method.kind == "qp":
                params.append(pytest.param(case, id=f"{study.name}/{case.method.name}"))
    return inner_loop(params)


def test_the_cases_cover_both_kinematics() -> None:
    kinds = {p.values[0].method.option("kinematics") for p in _cases()}
    assert kinds == {"cga", "pinocchio"}
    assert "ur5_keep_out/qp_pinocchio" in [p.id for p in _cases()]


@pytest.mark.parametrize("case", _cases())
def test_fast_and_python_paths_agree(case: CaseSpec, monkeypatch: pytest.MonkeyPatch) -> None:
    fast = run_case(case, lambda fraction: None)
    with use_path("python"):
        python = run_case(case, lambda fraction: None)
    assert fast.info["path"] == ["compiled-step"] and python.info["path"] == ["python"]
    noisy = {"max_condition"} if _rank_deficient(python) else set()
    bad = {k: (v, fast.metrics[k]) for k, v in python.metrics.items()
           if k not in noisy and not _same_metric(k, v, fast.metrics[k], python)}  # fmt: skip
    assert not bad, bad
    departure = _departure(fast, python)
    if departure.max() <= TOL:
        residuals = [k for k in python.arrays if ".residual" in k or k.endswith("nullspace_dim")]
        for key in residuals:
            np.testing.assert_allclose(fast.arrays[key], python.arrays[key], rtol=0, atol=TOL,
                                       err_msg=key)  # fmt: skip
        return
    original = cgactl.control.simulate

    def nudged(controller: Any, reference: Any, q0: Any, **kwargs: Any) -> Any:
        return original(controller, reference, np.asarray(q0) + PERTURBATION, **kwargs)

    monkeypatch.setattr(cgactl.control, "simulate", nudged)
    with use_path("python"):
        perturbed = run_case(case, lambda fraction: None)
    own = _departure(perturbed, python)
    bound = np.maximum(TOL, SENSITIVITY * own)
    worst = int(np.argmax(departure / bound))
    assert departure[worst] <= bound[worst], (
        f"step {worst}: fast departs by {departure[worst]:.3g} rad, the Python path from "
        f"itself by {own[worst]:.3g} rad"
    )


# ---------------------------------------------------------------------- single steps


def _keep_out(
    kinematics: str = "cga", **options: Any
) -> tuple[TaskQPController, CircleReference, np.ndarray]:
    """ur5 (``kinematics`` a key of PROVIDERS) on a circle whose start lies past a sphere 3 cm
    ahead of the tool and outside a workspace ball (both inequalities active within 0.4 s),
    posture at priority 1."""
    chain, q0 = UR5.chain, np.array(UR5.q[0])
    kin = chain.kinematics(q0)
    circle = CircleReference(centre=kin.position, radius=0.15, omega=2.0, plane="yz",
                             direction=kin.direction)  # fmt: skip
    stack = TaskStack([
        PositionTask(name="position", gain=1.0), DirectionTask(name="orientation", gain=2.0),
        OutsideSphere(centre=kin.position + np.array([0.0, 0.06, 0.01]), radius=0.03, rate=5.0,
                      name="keep_out"),
        InsideSphere(centre=kin.position + np.array([0.0, 0.0, 0.05]), radius=0.08, rate=20.0,
                     name="ball"),
        PostureTask(q0, gain=0.5, priority=1, name="posture"),
    ])  # fmt: skip
    limits = {"lower": -2 * np.pi, "upper": 2 * np.pi, "velocity_limit": 3.0, **options}
    return TaskQPController(PROVIDERS[kinematics], stack, dt=1e-3, **limits), circle, q0


OUTPUT_FIELDS = ("pose", "position", "direction", "e_p", "e_o", "V_p", "V_o", "alpha", "h",
                 "manipulability", "sigma_min", "nullspace_dim")  # fmt: skip
TASK_FIELDS = ("J", "v", "J_x", "v_p", "J_o", "v_o", "e_p", "e_o", "J_independent")


def _same_step(a: ControlOutput, b: ControlOutput) -> float:
    """Assert every output and task value of two steps alike (1e-12); return |Δq̇| over its
    conditioning bound cond(P) · machine epsilon · (1 + |q̇|), P = JᵀJ + εI of the first level
    (its direction rows leave the tool's roll free: cond(P) ~ 1/ε = 1e6)."""
    J = b.info.task.J[:6]  # the first level (position, direction): the worst conditioned
    P = J.T @ J + 1e-6 * np.eye(J.shape[1])
    scale = np.linalg.cond(P) * np.finfo(float).eps * (1.0 + np.abs(b.qdot).max())
    for name in OUTPUT_FIELDS:
        assert np.allclose(getattr(a, name), getattr(b, name), rtol=1e-12, atol=1e-12), name
    assert math.isclose(a.condition, b.condition, rel_tol=1e-9)
    for name in TASK_FIELDS:
        x, y = getattr(a.info.task, name), getattr(b.info.task, name)
        assert x.shape == y.shape and np.allclose(x, y, rtol=0, atol=1e-12), name
    for va, vb in zip(a.info.values, b.info.values, strict=True):
        for x, y in zip(va, vb, strict=True):
            assert (x is None) == (y is None)
            if x is not None:
                assert x.shape == y.shape and np.allclose(x, y, rtol=0, atol=1e-12)
    assert a.residuals.keys() == b.residuals.keys()
    return float(np.abs(a.qdot - b.qdot).max()) / max(1e-12, scale)


@pytest.mark.parametrize("kinematics", PROVIDERS)
def test_fast_step_equals_python_step(kinematics: str) -> None:
    """Every output of a step, every task's value and the corrections of the exact step alike
    along a closed loop; q̇ within its conditioning bound (:func:`_same_step`)."""
    fast, reference, q = _keep_out(kinematics)
    slow, _, _ = _keep_out(kinematics)
    assert fast._fast is not None and fast.fast_path_reason == ""
    worst = 0.0
    for k in range(400):
        t = 0.001 * k
        sample = reference.sample(t)
        a = fast.step(t, q, sample)
        with use_path("python"):
            b = slow.step(t, q, sample)
        worst = max(worst, _same_step(a, b))
        q = q + 0.001 * b.qdot
    assert worst <= 1.0, worst
    assert fast.corrections == slow.corrections  # the exact step's corrections alike
    assert [qp.warm_start_count for qp in fast.qps] == [qp.warm_start_count for qp in slow.qps]


@pytest.mark.parametrize("kinematics", PROVIDERS)
def test_steps_at_random_configurations(kinematics: str) -> None:
    """Single steps at random configurations up to 0.2 rad from the start (obstacles active or
    violated, some QPs infeasible at the speed limit) equal the Python step's, or raise the
    same QPSolveError. q̇ is within its conditioning bound (:func:`_same_step`) where the exact
    step made no correction; where it corrected, its Newton iterations may pass through an
    OSQP iterate (a refinement whose KKT sign test, tolerance 1e-9, flips on rounding, on
    either path alike) or stop one correction apart (the last one aims at c = 1e-13 above
    the damper, within rounding of the c ≥ 0 test), and q̇ is within SENSITIVITY × that
    bound."""
    fast, reference, q0 = _keep_out(kinematics)
    slow, _, _ = _keep_out(kinematics)
    rng = np.random.default_rng(5)
    plain, corrected, failed = [0.0], [0.0], 0
    for k in range(60):
        q = q0 + rng.uniform(-0.2, 0.2, q0.size)
        t = 0.05 * k
        sample = reference.sample(t)
        before = (fast.corrections, slow.corrections)
        try:
            b = slow.python_step(t, q, sample)
        except QPSolveError as exc:
            with pytest.raises(QPSolveError) as info:
                fast.step(t, q, sample)
            assert (info.value.status, str(info.value)) == (exc.status, str(exc))
            failed += 1
            continue
        ratio = _same_step(fast.step(t, q, sample), b)
        (corrected if (fast.corrections, slow.corrections) != before else plain).append(ratio)
    assert max(plain) <= 1.0 and max(corrected) <= SENSITIVITY, (max(plain), max(corrected))
    assert len(plain) > 10 and len(corrected) > 10 and 0 < failed < 10


@pytest.mark.parametrize("kinematics", PROVIDERS)
def test_rk4_and_other_solvers_run_the_python_loop(kinematics: str) -> None:
    controller, reference, q0 = _keep_out(kinematics)
    run = simulate(controller, reference, q0, dt=1e-3, duration=0.01, integrator="rk4")
    assert run.path == "python" and "rk4" in run.path_reason
    controller, reference, q0 = _keep_out(kinematics, solver="proxqp")
    assert controller._fast is None and "proxqp" in controller.fast_path_reason
    run = simulate(controller, reference, q0, dt=1e-3, duration=0.01)
    assert run.path == "python" and "proxqp" in run.path_reason


def test_a_stack_or_provider_without_a_compiled_form_runs_the_python_loop() -> None:
    class Mine(PositionTask):
        """A subclass: no compiled form, no compiled twin (its Python twin is PositionTask's)."""

    class Plain:
        """A provider with the kinematics contract only (no task_feed hook)."""

        def __init__(self) -> None:
            self.dof, self.joint_names = UR5.chain.dof, UR5.chain.joint_names
            self.kinematics = UR5.pinocchio.kinematics

    q0 = np.array(UR5.q[0])
    reference = SetPoint(UR5.chain.kinematics(q0).position)
    limits = {"lower": -2 * np.pi, "upper": 2 * np.pi, "velocity_limit": 3.0, "dt": 1e-3}
    for provider, want in (
        (UR5.pinocchio, "(Mine) has no compiled form"),
        (Plain(), "Plain is not a SerialChain and has no task_feed hook"),
    ):
        controller = TaskQPController(provider, TaskStack([Mine()]), **limits)  # type: ignore[arg-type]
        assert controller._fast is None and want in controller.fast_path_reason
        run = simulate(controller, reference, q0, dt=1e-3, duration=0.01)
        assert run.path == "python" and want in run.path_reason


# ---------------------------------------------------------------------- errors, both paths


@pytest.mark.parametrize("kinematics", PROVIDERS)
@pytest.mark.parametrize("path", ["auto", "python"])
def test_bad_input_gives_the_same_errors(path: str, kinematics: str) -> None:
    controller, reference, q0 = _keep_out(kinematics)
    sample = reference.sample(0.0)
    bad = np.array([np.nan, *q0[1:]])
    with use_path(path):
        with pytest.raises(NonFiniteError, match="q"):
            controller.step(0.0, bad, sample)
        with pytest.raises(NonFiniteError, match="q"):
            controller.velocity(bad, sample)
        with pytest.raises(ShapeError, match="q"):
            controller.step(0.0, q0[:5], sample)
        with pytest.raises(SimulationError, match="step 0") as info:
            simulate(controller, reference, bad, dt=1e-3, duration=0.01)
        assert isinstance(info.value.__cause__, NonFiniteError)


def _infeasible(path: str, kinematics: str) -> tuple[QPSolveError, SimulationError]:
    """No joint may move while the tool starts inside the obstacle: J q̇ ≥ −γ h > 0 with q̇ = 0."""
    controller, reference, q0 = _keep_out(kinematics, velocity_limit=0.0)
    centre = controller.kinematics.kinematics(q0).position + np.array([0.0, 0.0, 0.01])
    obstacle = OutsideSphere(centre=centre, radius=0.04, rate=5.0, name="keep_out")
    stack = TaskStack([PositionTask(name="position", gain=1.0), obstacle])
    limits = {"lower": -2 * np.pi, "upper": 2 * np.pi, "velocity_limit": 0.0}
    with use_path(path):
        controller = TaskQPController(PROVIDERS[kinematics], stack, dt=1e-3, **limits)
        with pytest.raises(QPSolveError) as step:
            controller.step(0.0, q0, reference.sample(0.0))
        controller = TaskQPController(PROVIDERS[kinematics], stack, dt=1e-3, **limits)
        with pytest.raises(SimulationError, match="step 0") as run:
            simulate(controller, reference, q0, dt=1e-3, duration=0.01)
    return step.value, run.value


@pytest.mark.parametrize("kinematics", PROVIDERS)
def test_a_qp_failure_raises_the_same_error_with_the_solver_status(kinematics: str) -> None:
    fast_step, fast_run = _infeasible("auto", kinematics)
    python_step, python_run = _infeasible("python", kinematics)
    assert fast_step.solver == python_step.solver == "osqp"
    assert fast_step.status == python_step.status and "infeasible" in fast_step.status
    assert str(fast_step) == str(python_step)
    assert str(fast_run) == str(python_run)
    assert isinstance(fast_run.__cause__, QPSolveError)
    for key in ("P", "q", "G", "l", "u"):
        assert np.allclose(fast_step.problem[key], python_step.problem[key], atol=1e-12), key


def _slider(kinematics: str) -> Any:
    """Three prismatic joints along x, y, z: Pinocchio's model, as a provider or a chain."""
    provider = pinocchio_slider()
    return SerialChain.from_pinocchio(provider.model, "tip") if kinematics == "cga" else provider


@pytest.mark.parametrize("kinematics", PROVIDERS)
def test_a_diverging_run_names_the_same_step_on_both_paths(kinematics: str) -> None:
    """k·dt = 3 with no limits: the error is multiplied by −2 every step until it overflows."""
    reference = SetPoint(np.zeros(3))
    errors, paths = [], []
    for path in ("auto", "python"):
        for task in (PostureTask([0.1, -0.2, 0.3], gain=300.0),
                     PositionTask([0.1, -0.2, 0.3], gain=300.0)):  # fmt: skip
            controller = TaskQPController(_slider(kinematics), TaskStack([task]), lower=-np.inf,
                                          upper=np.inf, velocity_limit=np.inf, dt=0.01)  # fmt: skip
            with use_path(path):
                paths.append(simulate(controller, reference, np.zeros(3), dt=0.01,
                                      duration=0.05).path)  # fmt: skip
                with pytest.raises(SimulationError) as info:
                    simulate(controller, reference, np.zeros(3), dt=0.01, duration=30.0)
            errors.append(info.value)
    assert paths == ["compiled-step"] * 2 + ["python"] * 2
    for a, b in zip(errors[:2], errors[2:], strict=True):
        assert str(a) == str(b) and a.step == b.step > 10, (str(a), str(b))
