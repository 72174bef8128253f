"""Tests of baselines.qp against independent references (SVD least squares, scipy BVLS, KKT)."""

from __future__ import annotations

import numpy as np
import osqp
import pytest
from scipy.optimize import lsq_linear

from cgactl.baselines.errors import JointLimitError, QPSolveError
from cgactl.baselines.qp import QPDifferentialIK, velocity_bounds
from cgactl.errors import InvalidInputError, NonFiniteError, ShapeError, UnknownNameError

EPS = 1e-6
N = 6
SOLVERS = ["osqp", "daqp", "proxqp"]


def conditioned_jacobian(rng: np.random.Generator, m: int = 6, n: int = N) -> np.ndarray:
    """Random m×n Jacobian with singular values in [0.5, 2] (cond(JᵀJ) ≤ 16)."""
    U, _ = np.linalg.qr(rng.standard_normal((m, m)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    k = min(m, n)
    S = np.zeros((m, n))
    S[np.arange(k), np.arange(k)] = rng.uniform(0.5, 2.0, k)
    return U @ S @ V.T


def svd_reference(J: np.ndarray, v: np.ndarray, eps: float = EPS) -> np.ndarray:
    """(JᵀJ + εI)⁻¹Jᵀv computed by SVD least squares on the stacked system [J; √ε I]."""
    n = J.shape[1]
    A = np.vstack([J, np.sqrt(eps) * np.eye(n)])
    b = np.concatenate([v, np.zeros(n)])
    return np.linalg.lstsq(A, b, rcond=None)[0]


def bvls_reference(J: np.ndarray, v: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
    """Exact bounded least squares (scipy's BVLS active-set method) on [J; √ε I]."""
    n = J.shape[1]
    A = np.vstack([J, np.sqrt(EPS) * np.eye(n)])
    b = np.concatenate([v, np.zeros(n)])
    return lsq_linear(A, b, bounds=(lb, ub), method="bvls", tol=1e-15).x


def kkt_residual(J, v, lb, ub, x, tol=1e-9):
    """Max violation of the KKT conditions of the box QP at x (0 for an exact minimiser)."""
    g = (J.T @ J + EPS * np.eye(J.shape[1])) @ x - J.T @ v
    at_lb = np.isclose(x, lb, rtol=0.0, atol=tol)
    at_ub = np.isclose(x, ub, rtol=0.0, atol=tol) & ~at_lb
    free = ~(at_lb | at_ub)
    residual = [np.max(np.abs(g[free]), initial=0.0)]
    residual.append(np.max(-g[at_lb], initial=0.0))  # lower-active: gradient ≥ 0
    residual.append(np.max(g[at_ub], initial=0.0))  # upper-active: gradient ≤ 0
    residual.append(np.max(np.maximum(lb - x, x - ub), initial=0.0))
    return max(residual), int(np.sum(~free))


def active_problem(seed: int):
    """A task whose unconstrained solution leaves a tight box: several bounds active."""
    rng = np.random.default_rng(seed)
    J = conditioned_jacobian(rng)
    x_free = np.concatenate(
        [rng.choice([-1.0, 1.0], 3) * rng.uniform(1.2, 2.0, 3), rng.uniform(-0.3, 0.3, 3)]
    )
    v = J @ x_free
    lb = -np.full(N, 0.8) + rng.uniform(-0.1, 0.1, N)
    ub = np.full(N, 0.8) + rng.uniform(-0.1, 0.1, N)
    return J, v, lb, ub


@pytest.mark.parametrize("seed", range(5))
def test_unconstrained_matches_damped_least_squares(seed):
    rng = np.random.default_rng(seed)
    J = conditioned_jacobian(rng)
    v = rng.standard_normal(6)
    reference = svd_reference(J, v)
    q = np.zeros(N)
    for solver, tol in [("osqp", 1e-9), ("daqp", 1e-12), ("proxqp", 1e-9)]:
        qdot = QPDifferentialIK(N, solver=solver).solve(J, v, q, -10.0, 10.0, 1e3, 0.01)
        assert np.max(np.abs(qdot - reference)) <= tol, solver


def test_unconstrained_redundant_task_matches_reference():
    """A 3×6 position task: rank-deficient JᵀJ, only ε makes the problem strictly convex."""
    rng = np.random.default_rng(11)
    J = conditioned_jacobian(rng, m=3)
    v = rng.standard_normal(3)
    reference = svd_reference(J, v)
    for solver in ["osqp", "daqp"]:
        qdot = QPDifferentialIK(N, solver=solver).solve(J, v, np.zeros(N), -9.0, 9.0, 1e3, 0.01)
        assert np.max(np.abs(qdot - reference)) <= 1e-9, solver


# proxqp handles the box by a proximal method: its q̇ is ~1e-9 off even at eps_abs = 1e-12
ACTIVE_TOLERANCE = {"osqp": 1e-12, "daqp": 1e-12, "proxqp": 1e-8}


@pytest.mark.parametrize("seed", range(5))
def test_active_bounds_kkt_and_solvers_agree(seed):
    J, v, lb, ub = active_problem(seed)
    reference = bvls_reference(J, v, lb, ub)
    solutions = {}
    for solver in SOLVERS:
        tol = ACTIVE_TOLERANCE[solver]
        ik = QPDifferentialIK(N, solver=solver)
        solutions[solver] = ik.solve_bounded(J, v, lb, ub)
        residual, n_active = kkt_residual(J, v, lb, ub, solutions[solver], tol=tol)
        assert 1 <= n_active < N
        assert residual <= 10 * tol, solver
        assert np.max(np.abs(solutions[solver] - reference)) <= tol, solver
    for a in SOLVERS:
        for b in SOLVERS:
            assert np.max(np.abs(solutions[a] - solutions[b])) <= 1e-8, (a, b)


@pytest.mark.parametrize("solver", SOLVERS)
def test_bounds_respected_exactly(solver):
    J, v, lb, ub = active_problem(7)
    ik = QPDifferentialIK(N, solver=solver)
    qdot = ik.solve_bounded(J, v, lb, ub)
    assert np.all(qdot >= lb)
    assert np.all(qdot <= ub)
    # what the clipping removed is the solver's own tolerance, not a wrong answer
    assert ik.last_bound_violation <= 1e-9


def test_position_limits_become_velocity_bounds():
    """Near the upper limit the step q + dt q̇ lands on the limit, not beyond."""
    dt = 0.01
    lower, upper = -np.ones(N), np.ones(N)
    q = np.array([0.999, -0.9995, 0.0, 0.5, -0.5, 0.0])
    J = np.eye(N)
    v = np.array([10.0, -10.0, 0.1, 0.0, 0.0, -50.0])  # wants to run through limits 0 and 1
    vlim = np.full(N, 5.0)
    for solver in ["osqp", "daqp"]:
        qdot = QPDifferentialIK(N, solver=solver).solve(J, v, q, lower, upper, vlim, dt)
        assert qdot[0] == pytest.approx((1.0 - 0.999) / dt, abs=1e-12)
        assert qdot[1] == pytest.approx((-1.0 + 0.9995) / dt, abs=1e-12)
        assert qdot[5] == pytest.approx(-5.0, abs=1e-12)  # velocity limit
        assert qdot[2] == pytest.approx(0.1 / (1.0 + EPS), abs=1e-12)  # free joint: v/(1+ε)
        assert np.all(q + dt * qdot <= upper + 1e-15)
        assert np.all(q + dt * qdot >= lower - 1e-15)


def test_velocity_bounds_closed_form():
    q = np.array([0.2, -0.3])
    lb, ub = velocity_bounds(
        q, np.array([-1.0, -0.31]), np.array([0.25, 1.0]), np.array([2.0, 3.0]), 0.1
    )
    np.testing.assert_allclose(lb, [-2.0, -0.1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(ub, [0.5, 3.0], rtol=0, atol=1e-15)


def test_start_outside_limits_names_the_joints():
    names = [f"j{i}" for i in range(N)]
    ik = QPDifferentialIK(N, joint_names=names)
    q = np.zeros(N)
    q[2], q[4] = 1.5, -2.0
    with pytest.raises(JointLimitError) as info:
        ik.solve(np.eye(N), np.zeros(N), q, -1.0, 1.0, 1.0, 0.01)
    assert info.value.joints == ["j2", "j4"]
    assert "j2" in str(info.value) and "inside the limits" in str(info.value)
    # round-off beyond a limit (inside limit_tolerance) is accepted and pushed back inside
    q_edge = np.full(N, 1.0 + 1e-12)
    qdot = ik.solve(np.eye(N), np.ones(N), q_edge, -1.0, 1.0, 1.0, 0.01)
    assert np.all(qdot <= 0.0)


def test_bad_inputs_raise_specific_errors():
    ik = QPDifferentialIK(N)
    J, v, q = np.eye(N), np.zeros(N), np.zeros(N)
    for bad in ("J", "v", "q"):
        args = {"J": J.copy(), "v": v.copy(), "q": q.copy()}
        args[bad].flat[1] = np.nan
        with pytest.raises(NonFiniteError) as info:
            ik.solve(args["J"], args["v"], args["q"], -1.0, 1.0, 1.0, 0.01)
        assert info.value.name == bad
    J_inf = J.copy()
    J_inf[0, 0] = np.inf
    with pytest.raises(NonFiniteError):
        ik.solve(J_inf, v, q, -1.0, 1.0, 1.0, 0.01)
    with pytest.raises(ShapeError):
        ik.solve(np.eye(5), v, q, -1.0, 1.0, 1.0, 0.01)
    with pytest.raises(ShapeError):
        ik.solve(J, np.zeros(5), q, -1.0, 1.0, 1.0, 0.01)
    with pytest.raises(ShapeError):
        ik.solve(J, v, np.zeros(5), -1.0, 1.0, 1.0, 0.01)
    with pytest.raises(InvalidInputError):
        ik.solve(J, v, q, -1.0, 1.0, 1.0, 0.0)
    with pytest.raises(InvalidInputError):
        ik.solve(J, v, q, -1.0, 1.0, -1.0, 0.01)


def test_unknown_solver_lists_choices():
    with pytest.raises(UnknownNameError) as info:
        QPDifferentialIK(N, solver="gurobi-free")
    assert {"osqp", "daqp", "proxqp"} <= set(info.value.valid)
    assert info.value.kind == "QP solver"


def test_empty_box_raises_qp_solve_error_with_problem():
    J, v = np.eye(N), np.ones(N)
    lb, ub = np.zeros(N), np.ones(N)
    lb[3], ub[3] = 1.0, 0.5
    for solver in ["osqp", "daqp", "proxqp"]:
        with pytest.raises(QPSolveError) as info:
            QPDifferentialIK(N, solver=solver).solve_bounded(J, v, lb, ub)
        assert info.value.solver == solver
        assert info.value.status not in ("", "solved")
        assert info.value.problem["lb"][3] == 1.0 and info.value.problem["ub"][3] == 0.5
        np.testing.assert_array_equal(info.value.problem["P"], (1.0 + EPS) * np.eye(N))


def test_osqp_iteration_limit_raises_with_status():
    J, v, lb, ub = active_problem(3)
    ik = QPDifferentialIK(N, max_iter=1)
    with pytest.raises(QPSolveError) as info:
        ik.solve_bounded(J, v, lb, ub)
    assert info.value.status == "maximum iterations reached"
    assert info.value.problem["iterations"] == 1


def test_osqp_set_up_once_over_100_steps(monkeypatch):
    calls = {"setup": 0}
    original_setup = osqp.OSQP.setup

    def counting_setup(self, *args, **kwargs):
        calls["setup"] += 1
        return original_setup(self, *args, **kwargs)

    monkeypatch.setattr(osqp.OSQP, "setup", counting_setup)
    rng = np.random.default_rng(5)
    ik = QPDifferentialIK(N)
    lower, upper, vlim, dt = -np.pi, np.pi, np.full(N, 1.0), 0.01
    q = rng.uniform(-1.0, 1.0, N)
    worst = 0.0
    for _ in range(100):
        J = conditioned_jacobian(rng)
        v = rng.standard_normal(6)
        qdot = ik.solve(J, v, q, lower, upper, vlim, dt)
        lb, ub = velocity_bounds(q, np.full(N, lower), np.full(N, upper), vlim, dt)
        worst = max(worst, float(np.max(np.abs(qdot - bvls_reference(J, v, lb, ub)))))
        q = q + dt * qdot
    assert calls["setup"] == 1
    assert ik.setup_count == 1
    assert ik.warm_start_count == 99
    assert worst <= 1e-9


def _closed_loop_problems(steps: int) -> list[tuple[np.ndarray, ...]]:
    """Consecutive box QPs of a closed loop (slowly changing J, v and box)."""
    rng = np.random.default_rng(11)
    J, v = conditioned_jacobian(rng), rng.standard_normal(6)
    problems = []
    for k in range(steps):
        J = J + 0.01 * rng.standard_normal(J.shape)
        v = v + 0.05 * rng.standard_normal(6)
        lb = np.full(N, -0.4) + 0.1 * np.sin(0.1 * k)
        problems.append((J, v, lb, lb + 0.8))
    return problems


def test_warm_started_osqp_matches_a_cold_qpsolvers_solve_and_daqp():
    """The persistent, warm-started OSQP (compiled solver object or the public wrapper) gives
    the q̇ of a cold qpsolvers OSQP solve to its tolerance, and daqp's exact one to 1e-9."""
    import qpsolvers

    persistent, wrapper = QPDifferentialIK(N), QPDifferentialIK(N)
    daqp_ik = QPDifferentialIK(N, solver="daqp")
    worst_cold = worst_daqp = worst_wrapper = 0.0
    for J, v, lb, ub in _closed_loop_problems(60):
        warm = persistent.solve_bounded(J, v, lb, ub)
        if wrapper._osqp is not None:
            wrapper._fast = None  # the public update/warm_start/solve path
        through_wrapper = wrapper.solve_bounded(J, v, lb, ub)
        P, p = J.T @ J + 1e-6 * np.eye(N), -(J.T @ v)
        cold = qpsolvers.solve_qp(P, p, lb=lb, ub=ub, solver="osqp", eps_abs=1e-10,
                                  eps_rel=1e-10, polishing=True)  # fmt: skip
        worst_cold = max(worst_cold, float(np.abs(warm - cold).max()))
        worst_daqp = max(
            worst_daqp, float(np.abs(warm - daqp_ik.solve_bounded(J, v, lb, ub)).max())
        )
        worst_wrapper = max(worst_wrapper, float(np.abs(warm - through_wrapper).max()))
    assert persistent.setup_count == 1 and persistent.warm_start_count == 59
    assert worst_wrapper == 0.0  # the same numbers reach OSQP either way
    assert worst_cold <= 1e-6
    assert worst_daqp <= 1e-9


# ------------------------------------------------------------------------- QPController
def _paper_arm():
    from test_control_fixtures import paper_arm_poe  # independent numpy POE provider

    return paper_arm_poe()


Q0 = np.array([0.1, 0.3, -0.4, 0.2, 0.5, 0.1])


@pytest.mark.parametrize("combination, tol", [("stacked", 1e-12), ("position", 1e-9)])
@pytest.mark.parametrize("solver", ["osqp", "daqp"])
def test_controller_equals_dls_controller_when_no_limit_is_active(combination, tol, solver):
    """With ε = α and inactive bounds the QP is eq. 43's DLS: (JᵀJ+εI)⁻¹Jᵀ = Jᵀ(JJᵀ+εI)⁻¹."""
    from cgactl.baselines.qp import QPController
    from cgactl.control import CircleReference, DampedPinv, TaskLaw, TrackingController

    arm = _paper_arm()
    # h_s = 1e12 makes the adaptive damping α = 1e-6 (1 − h/h_s) equal to 1e-6 to ~1e-18
    law = TaskLaw(k1=5.0, k2=5.0, combination=combination, pinv=DampedPinv(1e-6, 1e12))
    dls = TrackingController(arm, law, name="dls")
    qp = QPController(arm, law, -np.pi, np.pi, 100.0, 1e-3, solver=solver, regularization=1e-6)
    reference = CircleReference()
    for t in (0.0, 0.3, 0.7):
        sample = reference.sample(t)
        a, b = dls.step(t, Q0, sample), qp.step(t, Q0, sample)
        assert np.max(np.abs(a.qdot - b.qdot)) <= tol
        # the QP's e_p is its position task's (eq. 29 on this provider's kinematics), the DLS
        # controller's the law's own: the same formula in another association, to one ulp
        np.testing.assert_allclose(a.e_p, b.e_p, rtol=0, atol=1e-15)
        assert b.alpha == 0.0  # no adaptive damping; the constant ε is the solver's
        assert b.h == pytest.approx(a.h, rel=1e-14)
        assert b.sigma_min == pytest.approx(a.sigma_min, rel=1e-12)
    assert qp.name == "qp" and qp.dof == 6


def test_controller_closed_loop_respects_position_and_velocity_limits():
    from cgactl.baselines.qp import QPController
    from cgactl.control import CircleReference, TaskLaw, simulate

    arm = _paper_arm()
    lower = np.full(6, -np.pi)
    upper = np.full(6, np.pi)
    lower[1] = Q0[1] - 0.05  # joint j2 (which runs 0.23 rad down when free) must stop at 0.25
    dt, vlim = 1e-3, 1.0
    qp = QPController(arm, TaskLaw(k1=5.0, k2=5.0), lower, upper, vlim, dt)
    result = simulate(qp, CircleReference(), Q0, dt=dt, duration=0.5)
    assert np.max(np.abs(result.qdot)) <= vlim
    assert np.max(np.abs(result.qdot)) == pytest.approx(vlim, abs=1e-12)  # the limit binds
    assert np.all(result.q[:, 1] >= lower[1] - 1e-15)
    assert np.min(result.q[:, 1]) == pytest.approx(lower[1], abs=1e-12)  # and j2 reaches it
    assert qp.qp.setup_count == 1


def test_controller_rejects_priority_law_and_starts_outside_limits():
    from cgactl.baselines.qp import QPController
    from cgactl.control import CircleReference, TaskLaw

    arm = _paper_arm()
    with pytest.raises(InvalidInputError, match="priority"):
        QPController(arm, TaskLaw(combination="priority"), -np.pi, np.pi, 1.0, 1e-3)
    qp = QPController(arm, TaskLaw(), -0.2, 0.2, 1.0, 1e-3)
    with pytest.raises(JointLimitError) as info:
        qp.step(0.0, Q0, CircleReference().sample(0.0))
    assert info.value.joints == ["j2", "j3", "j5"]


def test_controller_over_cga_and_pinocchio_providers_agree_on_ur5():
    """The same QP law over the CGA chain and over Pinocchio gives the same q̇ (ur5 arm)."""
    from cgactl import robots
    from cgactl.baselines.qp import QPController
    from cgactl.control import SetPoint, TaskLaw

    entry = robots.load("ur5")
    spec = entry.chain("arm")
    providers = [entry.cga_chain("arm"), entry.pinocchio_kinematics("arm")]
    q = np.array(spec.q_nominal) + 0.1
    kin = providers[1].kinematics(q)
    target = SetPoint(kin.position + np.array([0.05, -0.03, 0.02]), kin.direction)
    vlim = np.full(6, 0.3)  # low enough that some joints saturate
    qdots = []
    for provider in providers:
        qp = QPController(provider, TaskLaw(k1=5.0, k2=5.0), spec.lower, spec.upper, vlim, 0.01)
        qdots.append(qp.step(0.0, q, target.sample(0.0)).qdot)
    assert np.max(np.abs(qdots[0] - qdots[1])) <= 1e-9
    assert np.any(np.abs(qdots[0]) == 0.3)
    assert np.all(np.abs(qdots[0]) <= 0.3)


def test_direct_daqp_matches_daqp_through_qpsolvers():
    import qpsolvers

    ik = QPDifferentialIK(N, solver="daqp")
    for J, v, lb, ub in _closed_loop_problems(20):
        P, p = J.T @ J + 1e-6 * np.eye(N), -(J.T @ v)
        through = qpsolvers.solve_qp(P, p, lb=lb, ub=ub, solver="daqp")
        np.testing.assert_allclose(ik.solve_bounded(J, v, lb, ub), through, rtol=0, atol=1e-12)
