"""cgactl.ik: the compiled IK solver, judged by Pinocchio's forward kinematics (an independent
reference) on real arm chains, and its pose-error metric against pinocchio.log3."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from ik_fixtures import assert_reaches, pinocchio_pose, uniform

from cgactl.errors import InvalidInputError, NonFiniteError, ShapeError
from cgactl.ik import CgaIK, pose_error, wrap_angles
from cgactl.studies.ik_benchmark.chains import load_chain

CHAINS = ["ur5", "panda", "kinova", "so100", "pr2_left_arm"]


@pytest.mark.parametrize("name", CHAINS)
def test_solutions_reach_the_target_by_pinocchio_within_limits(name):
    chain = load_chain(name)
    solver = CgaIK(chain.chain, lower=chain.lower, upper=chain.upper)
    rng = np.random.default_rng(7)
    for q_target in uniform(chain, rng, 40):
        target = pinocchio_pose(chain, q_target)
        result = solver.solve(target, chain.mid, uniform(chain, rng, 200))
        assert result.converged
        assert_reaches(chain, target, result.q)


def test_a_solve_is_reproducible_bit_for_bit_and_uses_restarts_in_order():
    chain = load_chain("panda")
    solver = CgaIK(chain.chain, lower=chain.lower, upper=chain.upper, iterations=3)
    rng = np.random.default_rng(3)
    target = pinocchio_pose(chain, uniform(chain, rng, 1)[0])
    restarts = uniform(chain, rng, 100)
    first = solver.solve(target, chain.mid, restarts)
    second = solver.solve(target, chain.mid, restarts)
    assert first.q.tobytes() == second.q.tobytes()
    assert (first.iterations, first.restarts) == (second.iterations, second.restarts)
    assert first.restarts > 0  # three iterations rarely suffice from the mid-range seed
    # restarting from the row that succeeded reproduces the final attempt exactly
    if first.converged:
        again = solver.solve(target, restarts[first.restarts - 1], None)
        assert again.q.tobytes() == first.q.tobytes()


def test_a_seed_at_the_solution_returns_at_once():
    chain = load_chain("ur5")
    q = np.array([0.3, -1.2, 1.5, -1.9, -1.5, 0.4])
    result = CgaIK(chain.chain).solve(pinocchio_pose(chain, q), q)
    assert result.converged and result.iterations == 0 and result.restarts == 0
    assert np.array_equal(result.q, q)


def test_pose_error_matches_pinocchio_log3_including_near_pi():
    rng = np.random.default_rng(1)
    target = np.eye(4)
    for k in range(300):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = [1e-9, 1e-4, 0.5, 2.0, 2.5, np.pi - 1e-6, np.pi - 1e-3][k % 7]
        pose = np.eye(4)
        pose[:3, :3] = pin.exp3(-angle * axis)  # R_t Rᵀ = exp(angle axis)
        pose[:3, 3] = rng.normal(size=3)
        pos, rot = pose_error(target, pose)
        np.testing.assert_allclose(pos, -pose[:3, 3], atol=1e-15)
        np.testing.assert_allclose(rot, pin.log3(pose[:3, :3].T), atol=2e-9)
        np.testing.assert_allclose(rot, angle * axis, atol=2e-9)


def test_continuous_joints_are_wrapped():
    q = np.array([3.5, -7.0, 1.0])
    out = wrap_angles(q, np.array([True, True, False]))
    np.testing.assert_allclose(out, [3.5 - 2 * np.pi, -7.0 + 2 * np.pi, 1.0], atol=1e-15)


def test_bad_input_is_refused_with_the_reason():
    chain = load_chain("ur5")
    solver = CgaIK(chain.chain)
    with pytest.raises(ShapeError, match="target"):
        solver.solve(np.eye(3), chain.mid)
    with pytest.raises(ShapeError, match="seed"):
        solver.solve(np.eye(4), chain.mid[:3])
    with pytest.raises(ShapeError, match="restarts"):
        solver.solve(np.eye(4), chain.mid, np.zeros((2, 3)))
    with pytest.raises(NonFiniteError, match="seed"):
        solver.solve(np.eye(4), np.full(chain.dof, np.nan))
    target = np.eye(4)
    target[1, 3] = np.inf
    with pytest.raises(NonFiniteError, match="target"):  # a ready array: the kernel finds it
        solver.solve(target, chain.mid)
    rows = np.zeros((3, chain.dof))
    rows[2, 4] = -np.inf
    with pytest.raises(NonFiniteError, match="restarts"):
        solver.solve(np.eye(4), chain.mid, rows)
    with pytest.raises(InvalidInputError, match="iterations"):
        CgaIK(chain.chain, iterations=0)
    with pytest.raises(InvalidInputError, match="tolerance"):
        CgaIK(chain.chain, tolerance=-1.0)
    with pytest.raises(InvalidInputError, match="SerialChain"):
        CgaIK("ur5")  # type: ignore[arg-type]
