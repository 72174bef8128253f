"""baselines.ik_nlp: the motor residual is zero exactly at the target pose and equals the pose
error to first order (casadi evaluation against cgactl.ik.pose_error); ipopt solutions reach
Pinocchio-verified targets inside the limits."""

from __future__ import annotations

import casadi
import numpy as np
import pinocchio as pin
from ik_fixtures import assert_reaches, pinocchio_pose, uniform

from cgactl.baselines.ik_nlp import NlpIK, motor_residual
from cgactl.chain.kernels import motor_from_pose
from cgactl.studies.ik_benchmark.chains import load_chain


def test_residual_is_zero_at_the_target_and_the_pose_error_to_first_order():
    chain = load_chain("xarm7")
    q, p, r = motor_residual(chain.chain)
    f = casadi.Function("r", [q, p], [r])
    rng = np.random.default_rng(11)
    q0 = uniform(chain, rng, 1)[0]
    target = pinocchio_pose(chain, q0)
    motor = np.array(motor_from_pose(target))
    assert np.abs(np.array(f(q0, motor))).max() < 1e-14
    dq = 1e-6 * rng.normal(size=chain.dof)
    residual = np.array(f(q0 + dq, motor)).ravel()
    moved = pinocchio_pose(chain, q0 + dq)
    # E = M̃_t M is the motor of target⁻¹ · pose: rotation R_tᵀ R, translation R_tᵀ (p - p_t);
    # its grade-2 part ×2 is -(log(R_tᵀ R), R_tᵀ (p - p_t)) to first order, up to the sign
    # of the motor
    R_t = target[:3, :3]
    expected = -np.concatenate(
        [pin.log3(R_t.T @ moved[:3, :3]), R_t.T @ (moved[:3, 3] - target[:3, 3])]
    )
    assert np.linalg.norm(expected) > 1e-7
    mismatch = min(np.abs(residual - expected).max(), np.abs(residual + expected).max())
    assert mismatch < 1e-11


def test_solutions_reach_the_target():
    chain = load_chain("z1")
    solver = NlpIK(chain.chain, chain.lower, chain.upper)
    rng = np.random.default_rng(12)
    solved = 0
    for q_target in uniform(chain, rng, 8):
        target = pinocchio_pose(chain, q_target)
        result = solver.solve(target, chain.mid, uniform(chain, rng, 3))
        if result.converged:
            solved += 1
            assert_reaches(chain, target, result.q)
    assert solved >= 6


def test_the_compiled_nlp_takes_the_interpreters_steps():
    """casadi's jit runs the same arithmetic in C: the same iterations and the same solution
    bits as the interpreter (without a C compiler, the interpreter runs and says so)."""
    from cgactl.baselines.ik_nlp import c_compiler

    chain = load_chain("ur5")
    interpreted = NlpIK(chain.chain, chain.lower, chain.upper, iterations=30)
    compiled = NlpIK(chain.chain, chain.lower, chain.upper, iterations=30, jit=True)
    assert not interpreted.compiled
    assert compiled.compiled == (c_compiler() is not None)
    rng = np.random.default_rng(14)
    for q_target in uniform(chain, rng, 4):
        target = pinocchio_pose(chain, q_target)
        starts = uniform(chain, rng, 2)
        a = interpreted.solve(target, chain.mid, starts)
        b = compiled.solve(target, chain.mid, starts)
        assert (a.converged, a.iterations, a.restarts) == (b.converged, b.iterations, b.restarts)
        np.testing.assert_array_equal(a.q, b.q)


def test_the_jit_option_is_zero_or_one():
    import pytest

    from cgactl.errors import InvalidInputError
    from cgactl.studies.ik_benchmark.methods import METHODS

    entry = METHODS.get("nlp")
    with pytest.raises(InvalidInputError, match="'jit' must be 0 or 1"):
        entry.build(load_chain("ur5"), entry.resolved({"jit": 2}))


def test_a_chains_nlp_is_built_once_and_reused_without_carrying_state(monkeypatch):
    """Solvers of one chain and settings share one built NLP (casadi's jit costs seconds per
    build); another iteration limit or chain builds its own. A solver on the shared NLP, used
    between the calls of another, gives the same bits as one on an NLP built afresh."""
    from cgactl.baselines import ik_nlp

    chain = load_chain("ur5")
    first = NlpIK(chain.chain, chain.lower, chain.upper, iterations=30)
    again = NlpIK(chain.chain, chain.lower, chain.upper, iterations=30)
    assert again.nlp is first.nlp
    assert NlpIK(chain.chain, chain.lower, chain.upper, iterations=31).nlp is not first.nlp
    other = load_chain("panda")
    assert NlpIK(other.chain, other.lower, other.upper, iterations=30).nlp is not first.nlp
    monkeypatch.setattr(ik_nlp, "_BUILT", {})
    fresh = NlpIK(chain.chain, chain.lower, chain.upper, iterations=30)
    assert fresh.nlp is not first.nlp
    rng = np.random.default_rng(15)
    for q_target in uniform(chain, rng, 4):
        target = pinocchio_pose(chain, q_target)
        starts = uniform(chain, rng, 2)
        a = first.solve(target, chain.mid, starts)
        between = again.solve(pinocchio_pose(chain, uniform(chain, rng, 1)[0]), chain.mid, starts)
        b = fresh.solve(target, chain.mid, starts)
        assert between.iterations > 0
        assert (a.converged, a.iterations, a.restarts) == (b.converged, b.iterations, b.restarts)
        np.testing.assert_array_equal(a.q, b.q)
