"""baselines.ik_pinocchio: the CLIK loop on Pinocchio reaches Pinocchio-verified targets inside
the limits, and its error and Jacobian agree with the CGA chain's."""

from __future__ import annotations

import numpy as np
import pytest
from ik_fixtures import assert_reaches, pinocchio_pose, uniform

from cgactl.baselines.ik_pinocchio import PinocchioIK
from cgactl.errors import InvalidInputError
from cgactl.ik import pose_error
from cgactl.studies.ik_benchmark.chains import BASE_FRAME, TIP_FRAME, load_chain


@pytest.mark.parametrize("name", ["ur5", "pr2_left_arm"])
def test_solutions_reach_the_target(name):
    chain = load_chain(name)
    solver = PinocchioIK(chain.model, TIP_FRAME, BASE_FRAME, chain.lower, chain.upper)
    rng = np.random.default_rng(5)
    for q_target in uniform(chain, rng, 10):
        target = pinocchio_pose(chain, q_target)
        result = solver.solve(target, chain.mid, uniform(chain, rng, 20))
        assert result.converged
        assert_reaches(chain, target, result.q)


def test_error_and_jacobian_agree_with_the_cga_chain():
    chain = load_chain("tiago_arm")  # base frame away from the root
    solver = PinocchioIK(chain.model, TIP_FRAME, BASE_FRAME, chain.lower, chain.upper)
    rng = np.random.default_rng(6)
    target = pinocchio_pose(chain, uniform(chain, rng, 1)[0])
    q = uniform(chain, rng, 1)[0]
    e, J = solver.evaluate(target, q)
    kin = chain.chain.kinematics(q)
    pos, rot = pose_error(target, kin.pose)
    np.testing.assert_allclose(e, np.concatenate([pos, rot]), atol=1e-12)
    np.testing.assert_allclose(J, np.concatenate([kin.J_x, kin.J_w]), atol=1e-12)


def test_a_moving_base_frame_is_refused():
    chain = load_chain("ur5")
    with pytest.raises(InvalidInputError, match="lock the joints above it"):
        PinocchioIK(chain.model, TIP_FRAME, "wrist_1_link", chain.lower, chain.upper)


def test_the_python_loop_on_pinocchio_retraces_the_compiled_cga_iteration():
    """Same iteration, independent kinematics and code: the same number of steps and the same
    solution (to rounding) from the same start."""
    from cgactl.ik import CgaIK

    chain = load_chain("panda")
    cga = CgaIK(chain.chain, lower=chain.lower, upper=chain.upper)
    clik = PinocchioIK(chain.model, TIP_FRAME, BASE_FRAME, chain.lower, chain.upper)
    rng = np.random.default_rng(13)
    matched = 0
    for q_target in uniform(chain, rng, 20):
        target = pinocchio_pose(chain, q_target)
        start = np.clip(q_target + 0.3 * rng.normal(size=chain.dof), chain.lower, chain.upper)
        a = cga.solve(target, start)
        b = clik.solve(target, start, np.empty((0, chain.dof)))
        assert a.converged == b.converged
        if a.converged:
            matched += 1
            assert a.iterations == b.iterations
            np.testing.assert_allclose(a.q, b.q, atol=1e-9)
    assert matched >= 15
