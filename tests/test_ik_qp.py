"""baselines.ik_qp: iterated QP IK; its steps stay inside the joint limits (bounds of the QP)."""

from __future__ import annotations

import numpy as np
from ik_fixtures import assert_reaches, pinocchio_pose, uniform

from cgactl.baselines.ik_qp import QPIK
from cgactl.studies.ik_benchmark.chains import BASE_FRAME, TIP_FRAME, load_chain


def test_solutions_reach_the_target():
    chain = load_chain("panda")
    solver = QPIK(chain.model, TIP_FRAME, BASE_FRAME, chain.lower, chain.upper)
    rng = np.random.default_rng(8)
    for q_target in uniform(chain, rng, 10):
        target = pinocchio_pose(chain, q_target)
        result = solver.solve(target, chain.mid, uniform(chain, rng, 20))
        assert result.converged
        assert_reaches(chain, target, result.q)


def test_a_step_respects_the_limits_and_matches_the_unconstrained_step_inside_them():
    chain = load_chain("panda")
    solver = QPIK(chain.model, TIP_FRAME, BASE_FRAME, chain.lower, chain.upper)
    rng = np.random.default_rng(9)
    q = chain.lower + 1e-3  # close to every lower limit
    J, e = rng.normal(size=(6, chain.dof)), rng.normal(size=6)
    dq = solver.step(J, e, 1e-2, q)
    assert np.all(q + dq >= chain.lower - 1e-12) and np.all(q + dq <= chain.upper + 1e-12)
    mid = chain.mid
    small = 1e-3 * e
    dq = solver.step(J, small, 1e-2, mid)
    reference = np.linalg.solve(J.T @ J + 1e-2 * np.eye(chain.dof), J.T @ small)
    np.testing.assert_allclose(dq, reference, atol=1e-9)
