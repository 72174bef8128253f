"""The QP baseline's fast path (compiled tasks and rows, direct daqp, warm-started OSQP)
against its Python path: the same steps, the same study trajectories and metrics, the same errors.

Tolerances. daqp is an exact active-set method and OSQP's answer is re-solved exactly on its
active set (``refine``), so both return the exact minimiser of a QP whose data the two paths
compute with different summation orders (numba loops vs BLAS): they differ by rounding times
the conditioning of ``P = JᵀJ + εI``. Where that conditioning is moderate the trajectories
agree to TOL = 1e-12 rad at every step. Where it is not (``singularity``: the arm passes
within h ~ 1e-6 of a singular configuration, ε = 1e-6, so P's condition number is ~1e6 and
the loop itself amplifies round-off), the bound is the Python path's own sensitivity, as in
``test_compiled_studies.py``: the fast path stays within max(TOL, SENSITIVITY × the departure
of the Python run started 1e-15 rad away), and the case must be ill-conditioned (that
departure beyond 1e-9 rad, or σ_min² ≤ ε along the run). A refinement that fails leaves
OSQP's iterate, accurate to its eps_abs = eps_rel = 1e-9 only; the two paths hand OSQP the same
numbers to rounding and run the same iterations, so their iterates still agree to rounding
(the test counts such steps: none occur in the shipped cases). The fast path is the task QP's
(the law's task list, ``baselines.qp_task_fast``); the Python path evaluates the task objects.
"""

from __future__ import annotations

import math
import re
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from inner_loop import inner_loop

import cgactl.control
from cgactl import robots
from cgactl.baselines.errors import JointLimitError, QPSolveError
from cgactl.baselines.qp import QPController
from cgactl.control import CircleReference, TaskLaw, simulate, use_path
from cgactl.errors import InvalidInputError, NonFiniteError, ShapeError, SimulationError
from cgactl.studies import STUDIES_DIR
from cgactl.studies.cases import run_case
from cgactl.studies.spec import CaseSpec, expand_cases, load_study

CAP = 2.5  # [s] longest simulated run here
DAQP_CAP = 1.0  # [s] the daqp variants of the same cases
TOL = 1e-12  # [rad]
PERTURBATION = 1e-15  # [rad]
SENSITIVITY = 1e3
METRIC_RTOL = 1e-9
FIT_RTOL = 1e-5  # decay-rate fits: a 1e-15 change can move the fit window by one sample
#: Metrics of the configuration's singular values move with the configuration: by at most
#: LIPSCHITZ × (the departure in q) for h and σ_min (unit-scale arms: |∂σ/∂q| ≲ |J|² ~ 1), and
#: max_condition = σ_max/σ_min relatively by LIPSCHITZ × departure / σ_min. Near a singularity
#: (σ_min ~ 1e-6) that is far above rounding.
LIPSCHITZ = 10.0
SINGULAR_METRICS = ("min_h", "min_sigma_min")
#: h = √det(J Jᵀ) computed by two codes differs even at the same configuration: det's
#: rounding (≈ eps for a unit-scale arm) over 2h, so near a singularity (h ~ 1e-6) by ~1e-10.
DET_ROUNDING = 2e-16


def _with_solver(case: CaseSpec, solver: str) -> CaseSpec:
    options = {**dict(case.method.options), "solver": solver}
    return replace(case, method=replace(case.method, options=tuple(options.items())))


def _cases() -> list[Any]:
    params = []
    for file in sorted(STUDIES_DIR.glob("*.toml")):
        study = load_study(file)
        if study.uses_tasks:
            continue
        for solver, cap in (("osqp", CAP), ("daqp", DAQP_CAP)):
            short = replace(
                study, duration=min(study.duration, cap),
                transient=min(study.transient, 0.5 * cap), store_every=1,
            )  # fmt: skip
            for case in expand_cases(short):
                if case.method.kind == "qp" and case.method.option("kinematics") == "cga":
                    params.append(
                        pytest.param(_with_solver(case, solver), id=f"{study.name}/{solver}")
                    )
    return inner_loop(params)


def _q(result: Any) -> np.ndarray:
    keys = sorted(k for k in result.arrays if k.endswith(".q"))
    return np.concatenate([result.arrays[k] for k in keys], axis=1)


def _departure(a: Any, b: Any) -> np.ndarray:
    return np.asarray(np.abs(_q(a) - _q(b)).max(axis=1))


def _same_metric(name: str, a: float, b: float, metrics: dict[str, float], moved: float) -> bool:
    """a and b agree for a run whose configurations departed by ``moved`` [rad] at most."""
    if name.startswith("compute_time"):
        return True  # wall times
    rtol = FIT_RTOL if name.endswith("decay_rate") else METRIC_RTOL
    atol = LIPSCHITZ * moved if name in SINGULAR_METRICS else 1e-14
    if name == "min_h":
        atol += DET_ROUNDING / (2.0 * abs(a))
    if name == "max_condition":
        rtol = max(rtol, LIPSCHITZ * moved / metrics["min_sigma_min"])
    return bool(np.isclose(a, b, rtol=rtol, atol=atol, equal_nan=True)) or a == b


@pytest.mark.parametrize("case", _cases())
def test_fast_and_python_paths_agree(case: CaseSpec, monkeypatch: pytest.MonkeyPatch) -> None:
    fast = run_case(case, lambda fraction: None)
    with use_path("python"):
        python = run_case(case, lambda fraction: None)
    assert fast.info["path"] == ["compiled-step"] and python.info["path"] == ["python"]
    departure = _departure(fast, python)
    moved = float(departure.max())
    bad = {k: (v, fast.metrics[k]) for k, v in python.metrics.items()
           if not _same_metric(k, v, fast.metrics[k], python.metrics, moved)}  # fmt: skip
    if moved <= TOL:
        assert not bad, bad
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
    # the exception is for ill-conditioned cases only: the Python run itself amplifies a 1e-15
    # start (its own departure), or P = JᵀJ + εI is near singular (σ_min² ≤ ε: cond(P) ≳ 1e6)
    sigma = next(v for k, v in python.arrays.items() if k.endswith("sigma_min"))
    near_singular = float(np.min(sigma)) ** 2 <= float(case.method.option("regularization"))
    assert own.max() > math.sqrt(TOL) * 1e-3 or near_singular, "not an ill-conditioned case"


# ---------------------------------------------------------------------- single steps


def _ur5(solver: str, **options: Any) -> tuple[QPController, CircleReference, np.ndarray]:
    entry = robots.load("ur5")
    spec = entry.chain("arm")
    chain = entry.cga_chain("arm")
    q0 = np.array(spec.q_nominal, dtype=np.float64)
    kin = chain.kinematics(q0)
    reference = CircleReference(
        centre=kin.position - np.array([0.05, 0.0, 0.0]), radius=0.05, omega=np.pi,
        plane="xy", direction=kin.direction,
    )  # fmt: skip
    upper = np.array(spec.upper, dtype=np.float64)
    upper[2] = q0[2] + 0.1  # active along the circle (the elbow rises 0.2 rad)
    law = TaskLaw(k1=5.0, k2=5.0, **options)
    controller = QPController(chain, law, spec.lower, upper, np.minimum(spec.velocity_limit, 1.0),
                              0.01, solver=solver, regularization=1e-6)  # fmt: skip
    return controller, reference, q0


FIELDS = ("pose", "position", "direction", "e_p", "e_o", "V_p", "V_o", "alpha", "h",
          "manipulability", "sigma_min")  # fmt: skip
TASK_FIELDS = ("J", "v", "J_x", "v_p", "J_o", "v_o", "e_p", "e_o", "J_independent")


@pytest.mark.parametrize("solver", ["daqp", "osqp"])
@pytest.mark.parametrize(
    "options",
    [{}, {"orientation_mode": "line"}, {"combination": "position"},
     {"combination": "orientation", "orientation_mode": "line"}, {"h_measure": "task"}],
    ids=["stacked", "line", "position", "orientation-line", "h-task"],
)  # fmt: skip
def test_fast_step_equals_python_step(solver: str, options: dict[str, str]) -> None:
    """Every output of a step within 1e-12; q̇ within the round-off of the QP's data carried
    through P⁻¹: cond(P) · machine epsilon · (1 + |q̇|) (cond(P) ~ 1/ε = 1e6 where the task
    leaves directions free: the position-only and orientation-only tasks of a 6-dof arm)."""
    fast, reference, q = _ur5(solver, **options)
    slow, _, _ = _ur5(solver, **options)
    assert fast._fast is not None
    for k in range(150):
        sample = reference.sample(0.01 * k)
        a = fast.step(0.01 * k, q, sample)
        with use_path("python"):
            b = slow.step(0.01 * k, q, sample)
        J = b.info.task.J
        P = J.T @ J + slow.qp.regularization * np.eye(J.shape[1])
        scale = np.linalg.cond(P) * np.finfo(float).eps * (1.0 + np.abs(b.qdot).max())
        assert np.abs(a.qdot - b.qdot).max() <= max(1e-12, scale)
        for name in FIELDS:
            assert np.allclose(getattr(a, name), getattr(b, name), rtol=1e-12, atol=1e-12), name
        # σ_min/σ_max, not its inverse: a rank-deficient task's condition is 1/rounding
        assert math.isclose(1 / a.condition, 1 / b.condition, rel_tol=1e-9, abs_tol=1e-12)
        for name in TASK_FIELDS:
            x, y = getattr(a.info.task, name), getattr(b.info.task, name)
            assert x.shape == y.shape and np.allclose(x, y, rtol=0, atol=1e-12), name
        qdot, kin, info = fast.velocity(q, sample)
        assert np.abs(qdot - b.qdot).max() <= max(1e-12, scale) and info.h == a.h
        reference_kin = slow.kinematics.kinematics(q)  # the chain's own (Python) call
        for name in ("pose", "position", "line", "J_x", "J_L", "J_w"):
            assert np.allclose(getattr(kin, name), getattr(reference_kin, name), atol=1e-14)
        q = q + 0.01 * b.qdot
    if solver == "osqp":
        assert fast.qp.warm_start_count == 2 * slow.qp.warm_start_count + 1 == 299
        assert fast.qp.setup_count == slow.qp.setup_count == 1


@pytest.mark.parametrize("solver", ["daqp", "osqp"])
def test_fast_simulate_equals_python_simulate(solver: str) -> None:
    """The whole loop, with the elbow's upper bound active. The last joint (the tool's roll
    about its own axis) is in the null space of the point and direction rows: its column of J
    is round-off, so its q̇ is round-off / ε and the paths agree there only to the sum over the
    steps of dt · machine epsilon / ε (and so does the pose's rotation about that axis); every
    other joint, the tool point and direction and the diagnostics to 1e-12."""
    controller, reference, q0 = _ur5(solver)
    fast = simulate(controller, reference, q0, dt=0.01, duration=1.0)
    eps = controller.qp.regularization
    controller, reference, q0 = _ur5(solver)
    with use_path("python"):
        python = simulate(controller, reference, q0, dt=0.01, duration=1.0)
    assert (fast.path, python.path) == ("compiled-step", "python")
    assert np.abs(fast.q[:, :5] - python.q[:, :5]).max() <= TOL
    roll = np.arange(fast.q.shape[0]) * 0.01 * np.finfo(float).eps / eps
    assert (np.abs(fast.q[:, 5] - python.q[:, 5]) <= TOL + roll).all()
    assert np.allclose(fast.pose[:, :3, 3], python.pose[:, :3, 3], rtol=0, atol=TOL)
    same = ("position", "direction", "ref_position", "ref_velocity", "ref_direction", "e_p",
            "e_o", "V_p", "V_o", "alpha", "h", "manipulability", "sigma_min")  # fmt: skip
    for name in same:
        a, b = getattr(fast, name), getattr(python, name)
        assert a.shape == b.shape and np.allclose(a, b, rtol=1e-12, atol=1e-12), name
    assert np.max(python.q[:, 2]) <= controller.upper[2] + 1e-12  # the bound was active
    assert np.isclose(np.max(python.q[:, 2]), controller.upper[2], atol=1e-9)


def test_rk4_runs_the_python_loop_on_fast_steps() -> None:
    controller, reference, q0 = _ur5("daqp")
    fast = simulate(controller, reference, q0, dt=0.01, duration=0.5, integrator="rk4")
    controller, reference, q0 = _ur5("daqp")
    with use_path("python"):
        python = simulate(controller, reference, q0, dt=0.01, duration=0.5, integrator="rk4")
    assert fast.path == python.path == "python"
    assert np.abs(fast.q[:, :5] - python.q[:, :5]).max() <= TOL


# ---------------------------------------------------------------------- errors, both paths


@pytest.mark.parametrize("path", ["auto", "python"])
def test_errors_are_the_same_on_both_paths(path: str) -> None:
    controller, reference, q0 = _ur5("daqp")
    sample = reference.sample(0.0)
    with use_path(path):
        with pytest.raises(NonFiniteError, match="q"):
            controller.step(0.0, np.array([np.nan, *q0[1:]]), sample)
        with pytest.raises(ShapeError, match="q"):
            controller.step(0.0, q0[:5], sample)
        with pytest.raises(InvalidInputError, match="ReferenceSample"):
            controller.step(0.0, q0, "not a sample")  # type: ignore[arg-type]
        assert np.allclose(
            controller.step(0.0, list(q0), sample).qdot,
            controller.step(0.0, q0, sample).qdot,
            atol=1e-15,
        )  # a list goes through check_q, then the same step
        outside = q0.copy()
        outside[2] = controller.upper[2] + 0.1
        name = re.escape(controller.kinematics.joint_names[2])
        with pytest.raises(JointLimitError, match=name):
            controller.step(0.0, outside, sample)
        with pytest.raises(SimulationError, match="step 0") as info:
            simulate(controller, reference, np.array([np.nan, *q0[1:]]), dt=0.01, duration=0.1)
        assert isinstance(info.value.__cause__, NonFiniteError)
        with pytest.raises(SimulationError, match="step 0") as info:
            simulate(controller, reference, outside, dt=0.01, duration=0.1)
        assert isinstance(info.value.__cause__, JointLimitError)


@pytest.mark.parametrize("path", ["auto", "python"])
def test_qp_failure_raises_with_the_solver_status(path: str) -> None:
    controller, reference, q0 = _ur5("osqp", combination="stacked")
    controller.qp.max_iter = 1
    controller.qp.eps_abs = controller.qp.eps_rel = 1e-14
    with use_path(path), pytest.raises(QPSolveError, match="maximum iterations") as info:
        controller.step(0.0, q0, reference.sample(0.0))
    assert info.value.solver == "osqp" and "maximum iterations" in info.value.status
    controller, reference, q0 = _ur5("osqp")
    controller.qp.max_iter = 1
    failing = pytest.raises(SimulationError, match=r"step 0 .*maximum iterations")
    with use_path(path), failing as sim:
        simulate(controller, reference, q0, dt=0.01, duration=0.1)
    assert isinstance(sim.value.__cause__, QPSolveError)
