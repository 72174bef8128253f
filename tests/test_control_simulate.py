"""Closed-loop runs on the paper arm (robots.load("paper_arm"), CGA chain): the paper's
claims of sections 6/7.1 (ERRATA-corrected), the ZOH/RK4 conventions, singular and
unreachable references, and non-finite references/states."""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pytest
from test_control_fixtures import paper_arm_poe

from cgactl import robots
from cgactl.control import (
    CallableReference,
    CircleReference,
    DampedPinv,
    PlainPinv,
    SetPoint,
    TaskLaw,
    TrackingController,
    metrics,
    simulate,
)
from cgactl.control.task_errors import position_command_cga, printed_eq31_command
from cgactl.errors import InvalidInputError, ShapeError, SimulationError

ENTRY = robots.load("paper_arm")
CHAIN = ENTRY.cga_chain("arm")
CIRCLE = CircleReference()
DOWN = np.array([0.0, 0.0, -1.0])


def solve_ik(position, direction=DOWN, q_start=None) -> np.ndarray:
    """Configuration reaching (position, direction) by a converged set-point run."""
    ctl = TrackingController(CHAIN, TaskLaw(k1=5.0, k2=5.0))
    q = np.zeros(6) if q_start is None else q_start
    run = simulate(ctl, SetPoint(position, direction), q, dt=1e-2, duration=10.0)
    assert run.position_error[-1] < 1e-12 and run.orientation_angle[-1] < 1e-12
    return run.q[-1]


@cache
def _on_circle() -> np.ndarray:
    return solve_ik(CIRCLE.sample(0.0).position)


@cache
def _at_centre() -> np.ndarray:
    return solve_ik(CIRCLE.centre, q_start=_on_circle())


def q_on_circle() -> np.ndarray:
    """The arm on the circle's first sample, pointing down (solved once, when a test first
    asks: at import it would compile the loop on every pytest-xdist worker before any test)."""
    return _on_circle().copy()


def q_at_centre() -> np.ndarray:
    """The arm at the circle's centre, pointing down, reached from :func:`q_on_circle`."""
    return _at_centre().copy()


def test_cga_chain_is_the_independent_poe_arm() -> None:
    """The URDF-built CGA chain and the numpy POE arm of the ERRATA geometry agree."""
    poe = paper_arm_poe()
    for q in (q_on_circle(), q_at_centre(), np.array([0.3, -0.2, 0.5, 0.7, -0.4, 1.0])):
        a, b = CHAIN.kinematics(q), poe.kinematics(q)
        for field in ("position", "line", "J_x", "J_L"):
            np.testing.assert_allclose(getattr(a, field), getattr(b, field), atol=1e-12)


@pytest.mark.parametrize("k1", [0.5, 1.0, 10.0])
def test_position_error_decays_at_k1_not_one_minus_k1(k1: float) -> None:
    """ERRATA eq. 34: the closed loop is ε̇ = −k₁ε; the printed (1 − k₁)ε is wrong.

    Start at the circle's centre (0.45 m error) so the transient dwarfs the ZOH tracking floor.
    """
    ctl = TrackingController(CHAIN, TaskLaw(k1=k1, k2=2.0))
    run = simulate(ctl, CIRCLE, q_at_centre(), dt=1e-3, duration=min(10.0, 30.0 / k1))
    rate = metrics(run)["decay_rate"]
    assert abs(rate - k1) <= 0.01 * k1
    # eq. 34, ε̇ = (1 − k₁)ε, predicts the decay rate k₁ − 1: −0.5 (divergence) at k₁ = 0.5,
    # 0 (no decay) at k₁ = 1, 9 at k₁ = 10. The measured rate is one whole unit above it.
    printed = k1 - 1.0
    assert abs(rate - printed) > 0.99
    if k1 < 1.0:
        assert printed < 0.0 < rate  # eq. 34 says unstable; the loop converges


def test_steady_state_error_at_k1_10() -> None:
    ctl = TrackingController(CHAIN, TaskLaw(k1=10.0, k2=2.0))
    run = simulate(ctl, CIRCLE, q_on_circle(), dt=1e-3, duration=10.0)
    m = metrics(run, transient=1.0)
    assert m["position_max_ss"] < 2e-4  # 0.2 mm at dt = 1 ms
    assert m["min_h"] > 0.3 and m["damping_share"] == 0.0  # no damping on the circle


def test_orientation_decays_at_k2_in_direction_mode() -> None:
    tilt = 0.1
    n0 = np.array([np.sin(tilt), 0.0, -np.cos(tilt)])
    q0 = solve_ik(CIRCLE.sample(0.0).position, n0, q_on_circle())
    ctl = TrackingController(CHAIN, TaskLaw(k1=1.0, k2=2.0, orientation_mode="direction"))
    run = simulate(ctl, CIRCLE, q0, dt=1e-3, duration=4.0)
    assert run.orientation_angle[0] == pytest.approx(tilt, abs=1e-12)
    rate = metrics(run)["orientation_decay_rate"]
    assert abs(rate - 2.0) <= 0.02 * 2.0


def _antipodal_run(offset: float) -> np.ndarray:
    kin = CHAIN.kinematics(q_on_circle())
    c, s = np.cos(offset), np.sin(offset)
    n_ref = -np.array([c * kin.direction[0] + s, kin.direction[1], c * kin.direction[2]])
    n_ref /= np.linalg.norm(n_ref)
    ctl = TrackingController(CHAIN, TaskLaw(k1=1.0, k2=2.0))
    return simulate(ctl, SetPoint(kin.position, n_ref), q_on_circle(), dt=1e-2, duration=12.0)


def test_antipodal_start_is_an_equilibrium() -> None:
    """ERRATA eq. 41/42: tool exactly opposite the reference gives u = 0 forever ..."""
    run = _antipodal_run(0.0)
    assert np.abs(run.q - q_on_circle()).max() < 1e-12
    assert np.abs(run.orientation_angle - np.pi).max() < 1e-9
    # ... while a start 1 mrad away escapes and converges (almost-global convergence)
    near = _antipodal_run(1e-3)
    assert near.orientation_angle[0] == pytest.approx(np.pi - 1e-3, abs=1e-6)
    assert near.orientation_angle[-1] < 1e-3


def test_printed_eq31_gives_zero_command_along_the_run() -> None:
    ctl = TrackingController(CHAIN, TaskLaw(k1=1.0))
    run = simulate(ctl, CIRCLE, q_at_centre(), dt=1e-2, duration=2.0)
    for k in range(0, run.t.size, 40):
        J_pinv = np.linalg.pinv(CHAIN.kinematics(run.q[k]).J_x)
        args = (run.position[k], run.ref_position[k], run.ref_velocity[k], 1.0)
        u_printed = -J_pinv @ printed_eq31_command(*args)[:3]
        u_corrected = J_pinv @ position_command_cga(*args)
        np.testing.assert_array_equal(u_printed, np.zeros(6))
        np.testing.assert_allclose(u_corrected, np.linalg.pinv(run_jx(run, k)) @ (
            run.ref_velocity[k] - run.e_p[k]), atol=1e-12)  # fmt: skip
        assert np.linalg.norm(u_corrected) > 1e-3


def run_jx(run, k: int) -> np.ndarray:
    return CHAIN.kinematics(run.q[k]).J_x


def test_zoh_and_rk4_conventions() -> None:
    """ZOH: q_{k+1} = q_k + dt q̇_k, rate −ln(1 − k dt)/dt; RK4: the continuous rate k."""
    target = CHAIN.kinematics(q_on_circle()).position + np.array([0.0, -0.05, 0.05])
    ref = SetPoint(target)
    ctl = TrackingController(CHAIN, TaskLaw(k1=10.0, k2=2.0, combination="position"))
    zoh = simulate(ctl, ref, q_on_circle(), dt=0.02, duration=1.5)
    rk4 = simulate(ctl, ref, q_on_circle(), dt=0.02, duration=1.5, integrator="rk4")
    np.testing.assert_array_equal(zoh.t, np.arange(76) * 0.02)
    np.testing.assert_allclose(zoh.q[1:], zoh.q[:-1] + 0.02 * zoh.qdot[:-1], atol=1e-15)
    rate_zoh = metrics(zoh)["decay_rate"]
    rate_rk4 = metrics(rk4)["decay_rate"]
    assert rate_zoh == pytest.approx(-np.log(1 - 10 * 0.02) / 0.02, rel=2e-3)  # 11.16
    assert rate_rk4 == pytest.approx(10.0, rel=2e-3)


def _stretch(t: float):
    """Tool pointing down, moving out along +x past full reach (1.4 m from the shoulder's
    axis at the wrist) and back, then holding at r = 1.2 m."""
    if t < 4.0:
        r = 1.2 + 0.25 * np.sin(np.pi * t / 4) ** 2
        rd = 0.25 * (np.pi / 4) * np.sin(np.pi * t / 2)
    else:
        r, rd = 1.2, 0.0
    return [r, 0.0, 0.3], [rd, 0.0, 0.0], DOWN, [0.0, 0.0, 0.0]


def test_singularity_crossing_dls_vs_plain() -> None:
    ref = CallableReference(_stretch)
    q0 = solve_ik(ref.sample(0.0).position, q_start=np.array([0, 0.3, -0.5, 0, 0.5, 0]))
    runs = {}
    for name, pinv in (("dls", DampedPinv(alpha0=0.02, h_s=0.1)), ("plain", PlainPinv())):
        law = TaskLaw(k1=2.0, k2=2.0, pinv=pinv, h_measure="task")
        runs[name] = simulate(TrackingController(CHAIN, law), ref, q0, dt=1e-3, duration=8.0)
    m_dls, m_plain = metrics(runs["dls"]), metrics(runs["plain"])
    assert m_plain["min_h"] < 1e-2  # the plain inverse drives the arm into the singularity
    assert m_plain["peak_qdot"] >= 10 * m_dls["peak_qdot"]
    assert m_dls["damping_share"] > 0.05 and m_dls["peak_qdot_near_singularity"] > 0
    dls = runs["dls"]
    assert dls.position_error[dls.t > 7.0].max() < 1e-3  # tracking recovered
    assert dls.orientation_angle[-1] < 1e-3


def test_unreachable_reference_keeps_qdot_bounded() -> None:
    """A set point 0.5 m beyond reach: DLS stretches the arm towards it and comes to rest; the
    plain inverse keeps chattering at the singular boundary with huge joint speeds."""
    ref = SetPoint([1.9, 0.0, 0.3])
    runs = {}
    for name, pinv in (("dls", DampedPinv(alpha0=0.02, h_s=0.1)), ("plain", PlainPinv())):
        law = TaskLaw(k1=2.0, k2=2.0, pinv=pinv, h_measure="task")
        runs[name] = simulate(TrackingController(CHAIN, law), ref, q_on_circle(), duration=5.0)
    m, m_plain = metrics(runs["dls"]), metrics(runs["plain"])
    assert m["peak_qdot"] < 20.0 and m["peak_qdot"] * 100 < m_plain["peak_qdot"]
    assert np.abs(runs["dls"].qdot[-1]).max() < 1e-3  # at rest, stretched towards the target
    assert 0.45 < m["position_final"] < 0.5 and m["convergence_time"] == np.inf
    assert m["damping_share"] > 0.5 and m["min_h"] < 1e-3
    assert m["chatter_index"] < 0.05 < 0.5 < m_plain["chatter_index"]


def test_non_finite_reference_stops_the_run_at_its_step() -> None:
    def bad(t: float):
        x = CIRCLE.sample(t)
        pos = x.position if t < 0.0125 else x.position * np.nan
        return pos, x.velocity, x.direction, x.direction_rate

    ctl = TrackingController(CHAIN, TaskLaw())
    with pytest.raises(SimulationError, match="step 13") as info:
        simulate(ctl, CallableReference(bad), q_on_circle(), dt=1e-3, duration=1.0)
    assert info.value.step == 13 and info.value.t == pytest.approx(0.013)
    assert "reference sample" in info.value.reason


def test_non_finite_state_stops_the_run_at_its_step() -> None:
    with pytest.raises(SimulationError, match="step 0"):
        simulate(TrackingController(CHAIN, TaskLaw()), CIRCLE, [np.nan] + [0.0] * 5, duration=1)

    class Exploding:
        dof, joint_names = 6, CHAIN.joint_names
        calls = 0

        def kinematics(self, q):
            self.calls += 1
            kin = CHAIN.kinematics(q)
            if self.calls > 7:
                return dataclasses.replace(kin, J_x=np.full_like(kin.J_x, np.nan))
            return kin

    with pytest.raises(SimulationError, match="step 7"):
        simulate(TrackingController(Exploding(), TaskLaw()), CIRCLE, q_on_circle(), duration=1)


def test_limits_margins_and_dataframe() -> None:
    ctl = TrackingController(CHAIN, TaskLaw())
    run = simulate(
        ctl, CIRCLE, q_on_circle(), dt=1e-2, duration=2.0, lower=ENTRY.chain("arm").lower,
        upper=[2.9, 1.8, 0.2, 2.9, 2.0, 2.9],
    )  # fmt: skip
    upper = np.array([2.9, 1.8, 0.2, 2.9, 2.0, 2.9])
    expected = np.minimum(run.q - ENTRY.chain("arm").lower, upper - run.q)
    np.testing.assert_allclose(run.limit_margin, expected, atol=0)
    m = metrics(run)
    violated = (expected.min(axis=1) < 0).sum()
    assert m["limit_violation_steps"] == violated > 0
    assert m["worst_limit_violation"] == pytest.approx(-expected.min())
    df = run.to_dataframe()
    assert len(df) == 201 and "q[joint3]" in df.columns and "position_error" in df.columns


def test_cga_error_path_run_equals_numpy_path_run() -> None:
    runs = [
        simulate(
            TrackingController(CHAIN, TaskLaw(k1=1.0, k2=2.0, error_path=path)),
            CIRCLE,
            q_at_centre(),
            dt=1e-3,
            duration=1.0,
        )
        for path in ("numpy", "cga")
    ]
    for other in runs[1:]:
        np.testing.assert_allclose(runs[0].q, other.q, atol=1e-12)
        np.testing.assert_allclose(runs[0].e_p, other.e_p, atol=1e-12)
        np.testing.assert_allclose(runs[0].V_p, other.V_p, atol=1e-12)


@pytest.mark.parametrize(
    ("combination", "mode"), [("priority", "direction"), ("stacked", "line"), ("priority", "line")]
)
def test_other_combinations_track_the_circle(combination: str, mode: str) -> None:
    # equal gains: in line mode the moment rows m = x × n also carry the position error, and
    # k₂ ≠ k₁ makes them pull against the position rows (a transient tilt of the tool)
    law = TaskLaw(k1=10.0, k2=10.0, combination=combination, orientation_mode=mode)
    run = simulate(TrackingController(CHAIN, law), CIRCLE, q_at_centre(), dt=1e-3, duration=3.0)
    m = metrics(run, transient=2.0)
    assert m["position_max_ss"] < 2e-4 and m["orientation_max_ss"] < 1e-3
    if combination == "priority":  # position is solved exactly first: the rate is k₁
        assert m["decay_rate"] == pytest.approx(10.0, rel=0.01)


def test_bad_limits_reference_and_complex_q_are_cga_errors() -> None:
    ctl = TrackingController(CHAIN, TaskLaw())
    q0 = np.zeros(CHAIN.dof)
    with pytest.raises(ShapeError, match="lower"):
        simulate(ctl, CIRCLE, q0, duration=0.01, lower=[0.0, 0.0])
    with pytest.raises(InvalidInputError, match=r"lower limit 1\.0 > upper limit -1\.0"):
        simulate(ctl, CIRCLE, q0, duration=0.01, lower=1.0, upper=-1.0)
    with pytest.raises(InvalidInputError, match="real"):
        simulate(ctl, CIRCLE, q0 + 1j, duration=0.01)
    with pytest.raises(InvalidInputError, match="ReferenceSample"):
        ctl.step(0.0, q0, 3)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="q must be real numbers"):
        CHAIN.pose(q0 + 1j)
    # a scalar limit still broadcasts to every joint
    run = simulate(ctl, CIRCLE, q0, dt=1e-2, duration=0.02, lower=-10.0, upper=10.0)
    np.testing.assert_allclose(run.limit_margin, np.minimum(run.q + 10.0, 10.0 - run.q), atol=0)
