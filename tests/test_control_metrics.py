"""Metrics on synthetic runs whose answers are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cgactl.control import SimulationResult, fit_decay_rate, metrics
from cgactl.control.metrics import chatter_index, convergence_time
from cgactl.errors import InvalidInputError

DT = 1e-3
T = np.arange(5001) * DT  # 5 s


def synthetic(
    e_p: np.ndarray, qdot: np.ndarray, *, angle: np.ndarray | None = None, **extra
) -> SimulationResult:
    n = T.size
    angle = np.zeros(n) if angle is None else angle
    direction = np.stack([np.sin(angle), np.zeros(n), np.cos(angle)], axis=1)
    fields = dict(
        controller="test", integrator="zoh", dt=DT, joint_names=("a", "b"), t=T,
        q=np.cumsum(qdot, axis=0) * DT, qdot=qdot, pose=np.tile(np.eye(4), (n, 1, 1)),
        position=e_p.copy(), direction=direction, ref_position=np.zeros((n, 3)),
        ref_velocity=np.zeros((n, 3)), ref_direction=np.tile([0.0, 0.0, 1.0], (n, 1)),
        e_p=e_p, e_o=direction - [0.0, 0.0, 1.0], V_p=0.5 * np.sum(e_p**2, axis=1),
        V_o=np.zeros(n), alpha=np.zeros(n), h=np.ones(n), manipulability=np.ones(n),
        sigma_min=np.ones(n), condition=np.ones(n), compute_time=np.full(n, 1e-4),
    )  # fmt: skip
    fields.update(extra)
    return SimulationResult(**fields)


def test_exponential_error_metrics() -> None:
    e = 0.2 * np.exp(-3.0 * T)[:, None] * np.array([0.6, 0.0, 0.8])
    qdot = np.stack([np.full(T.size, 0.5), np.zeros(T.size)], axis=1)
    run = synthetic(e, qdot, angle=0.1 * np.exp(-2.0 * T))
    m = metrics(run, transient=1.0, tolerance=1e-3)
    assert m["decay_rate"] == pytest.approx(3.0, rel=1e-9)
    assert m["orientation_decay_rate"] == pytest.approx(2.0, rel=1e-9)
    assert m["position_max"] == pytest.approx(0.2, rel=1e-12)
    assert m["position_max_ss"] == pytest.approx(0.2 * np.exp(-3.0), rel=1e-9)
    assert m["position_rms"] == pytest.approx(np.sqrt(np.mean((0.2 * np.exp(-3 * T)) ** 2)))
    assert m["orientation_max"] == pytest.approx(0.1, rel=1e-12)
    # 0.2 e^{-3t} = 1e-3  ->  t = ln(200)/3, to within one sample
    assert m["convergence_time"] == pytest.approx(math.log(200) / 3, abs=DT)
    assert m["control_effort"] == pytest.approx(0.25 * 5.0, rel=1e-12)  # ∫ 0.5² dt
    assert m["peak_qdot"] == 0.5 and m["peak_qddot"] == 0.0
    assert m["compute_time_median"] == pytest.approx(1e-4) and m["damping_share"] == 0.0
    assert m["limit_violation_steps"] == 0.0 and m["peak_qdot_near_singularity"] == 0.0


def test_decay_fit_ignores_the_steady_floor() -> None:
    err = 0.3 * np.exp(-1.5 * T) + 1e-5 * (1 + np.sin(20 * T))
    assert fit_decay_rate(T, err) == pytest.approx(1.5, rel=5e-3)
    assert math.isnan(fit_decay_rate(T, np.full(T.size, 1e-3)))  # nothing to fit


def test_a_growing_error_gives_a_negative_rate() -> None:
    # the printed eq. 34 predicts this at k1 < 1; the fit must be able to show instability
    assert fit_decay_rate(T, 1e-3 * np.exp(0.5 * T)) == pytest.approx(-0.5, rel=1e-9)


def test_convergence_never_reached_is_inf() -> None:
    err = 0.01 + 0 * T
    assert convergence_time(T, err, 1e-3) == math.inf
    assert convergence_time(T, 1e-6 + 0 * T, 1e-3) == 0.0


def test_chatter_index_separates_slow_and_fast_signals() -> None:
    slow = np.stack([np.sin(2 * np.pi * 1.0 * T)] * 2, axis=1)
    fast = np.stack([np.sin(2 * np.pi * 60.0 * T)] * 2, axis=1)
    assert chatter_index(slow, DT, 10.0) < 1e-3
    assert chatter_index(fast, DT, 10.0) > 0.999
    mixed = slow + fast  # equal amplitudes -> equal energies
    assert chatter_index(mixed, DT, 10.0) == pytest.approx(0.5, abs=1e-3)


def test_singularity_and_limit_metrics() -> None:
    n = T.size
    qdot = np.zeros((n, 2))
    qdot[100:200, 1] = 4.0
    alpha = np.zeros(n)
    alpha[100:200] = 1e-3
    h = np.ones(n)
    h[150] = 1e-4
    margin = np.full((n, 2), 0.1)
    margin[300:310, 0] = -0.05
    run = synthetic(
        np.zeros((n, 3)), qdot, alpha=alpha, h=h, limit_margin=margin,
        condition=1 / np.maximum(h, 1e-6), sigma_min=h,
    )  # fmt: skip
    m = metrics(run)
    assert m["damping_share"] == pytest.approx(100 / n)
    # near a singularity = h below 0.1 (default), whatever the damping did: one step here
    assert m["near_singularity_share"] == pytest.approx(1 / n)
    assert m["peak_qdot_near_singularity"] == 4.0
    undamped = metrics(synthetic(np.zeros((n, 3)), qdot, alpha=np.zeros(n), h=h))
    assert undamped["damping_share"] == 0.0 and undamped["peak_qdot_near_singularity"] == 4.0
    with pytest.raises(InvalidInputError):
        metrics(run, near_singularity_h=0.0)
    assert m["min_h"] == 1e-4 and m["min_sigma_min"] == 1e-4 and m["max_condition"] == 1e4
    assert m["limit_violation_steps"] == 10.0
    assert m["worst_limit_violation"] == pytest.approx(0.05)
    assert metrics(run, near_singularity_h=1e-3)["peak_qdot_near_singularity"] == 4.0
    assert m["peak_qddot"] == pytest.approx(4.0 / DT)
