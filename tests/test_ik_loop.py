"""cgactl.baselines.ik_loop: the damped step against the closed-form least-squares solution of the
augmented system, and limit pinning."""

from __future__ import annotations

import numpy as np

from cgactl.baselines.ik_loop import pinned_damped_step


def test_free_step_is_the_augmented_least_squares_solution():
    rng = np.random.default_rng(0)
    J, e = rng.normal(size=(6, 7)), rng.normal(size=6)
    lam = 1e-2
    dq = pinned_damped_step(J, e, lam, np.zeros(7), np.full(7, -1.0), np.full(7, 1.0), 1e9)
    augmented = np.vstack([J, np.sqrt(lam) * np.eye(7)])
    reference = np.linalg.lstsq(augmented, np.concatenate([e, np.zeros(7)]), rcond=None)[0]
    np.testing.assert_allclose(dq, reference, atol=1e-12)


def test_a_joint_on_its_limit_pushed_outwards_is_held_and_the_rest_re_solved():
    rng = np.random.default_rng(1)
    J, e = rng.normal(size=(6, 7)), rng.normal(size=6)
    free = pinned_damped_step(J, e, 1e-3, np.zeros(7), np.full(7, -1.0), np.full(7, 1.0), 1e9)
    j = int(np.argmax(np.abs(free)))
    q = np.zeros(7)
    lower, upper = np.full(7, -1.0), np.full(7, 1.0)
    (lower if free[j] < 0 else upper)[j] = 0.0  # joint j sits on the limit it would cross
    dq = pinned_damped_step(J, e, 1e-3, q, lower, upper, 1e9)
    assert dq[j] == 0.0
    others = np.delete(np.arange(7), j)
    Jf = J[:, others]
    reference = np.linalg.solve(Jf.T @ Jf + 1e-3 * np.eye(6), Jf.T @ e)
    np.testing.assert_allclose(dq[others], reference, atol=1e-12)


def test_the_step_is_scaled_to_the_step_limit():
    rng = np.random.default_rng(2)
    J, e = rng.normal(size=(6, 6)), 10.0 * rng.normal(size=6)
    dq = pinned_damped_step(J, e, 1e-6, np.zeros(6), np.full(6, -9.0), np.full(6, 9.0), 0.25)
    assert abs(np.abs(dq).max() - 0.25) < 1e-15
