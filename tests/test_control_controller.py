"""TrackingController.step: the command and every diagnostic against independent numpy."""

from __future__ import annotations

import numpy as np
import pytest
from test_control_fixtures import paper_arm_poe

from cgactl.control import CircleReference, DampedPinv, TaskLaw, TrackingController, simulate
from cgactl.errors import NonFiniteError, ShapeError

ARM = paper_arm_poe()
Q = np.array([0.2, 0.5, -0.4, 0.3, 0.6, 0.1])


def test_step_outputs_and_diagnostics() -> None:
    ctl = TrackingController(ARM, TaskLaw(k1=1.0, k2=2.0), name="cga")
    ref = CircleReference().sample(0.4)
    out = ctl.step(0.4, Q, ref)
    kin = ARM.kinematics(Q)
    assert ctl.dof == 6 and ctl.name == "cga"
    np.testing.assert_allclose(out.position, kin.position, atol=1e-15)
    np.testing.assert_allclose(out.direction, kin.direction, atol=1e-15)
    np.testing.assert_allclose(out.e_p, kin.position - ref.position, atol=1e-15)
    np.testing.assert_allclose(out.e_o, kin.direction - ref.direction, atol=1e-15)
    assert out.manipulability == pytest.approx(np.sqrt(np.linalg.det(kin.J_x @ kin.J_x.T)), 1e-12)
    # the stacked 6×6 [J_x; J_n] has one structural zero singular value; σ_min is the next one
    s = np.linalg.svd(np.vstack([kin.J_x, kin.J_n]), compute_uv=False)
    assert s[-1] < 1e-12
    assert out.sigma_min == pytest.approx(s[-2], rel=1e-10)
    assert out.condition == pytest.approx(s[0] / s[-2], rel=1e-10)
    assert out.V_p == pytest.approx(0.5 * out.e_p @ out.e_p, rel=1e-15)
    assert out.compute_time > 0.0
    np.testing.assert_allclose(kin.J_x @ out.qdot, ref.velocity - out.e_p, atol=1e-12)


def test_h_measured_on_the_task_rows() -> None:
    law = TaskLaw(pinv=DampedPinv(alpha0=0.1, h_s=100.0), h_measure="task")
    out = TrackingController(ARM, law).step(0.0, Q, CircleReference().sample(0.0))
    J_ind = out.info.task.J_independent
    assert out.h == pytest.approx(np.sqrt(np.linalg.det(J_ind @ J_ind.T)), rel=1e-12)
    assert out.alpha == pytest.approx(0.1 * (1 - out.h / 100.0), rel=1e-12)
    kin = ARM.kinematics(Q)
    assert out.manipulability == pytest.approx(np.sqrt(np.linalg.det(kin.J_x @ kin.J_x.T)), 1e-12)


def test_bad_state_is_rejected() -> None:
    ctl = TrackingController(ARM, TaskLaw())
    ref = CircleReference().sample(0.0)
    with pytest.raises(NonFiniteError, match="q"):
        ctl.step(0.0, [0, 0, np.nan, 0, 0, 0], ref)
    with pytest.raises(ShapeError):
        ctl.step(0.0, np.zeros(5), ref)


def test_pinocchio_and_cga_controllers_give_the_same_arm_trajectory() -> None:
    """10 s of the eq. 46 circle at dt = 1 ms from q = 0 (a 0.45 m initial error)."""
    from cgactl import robots

    entry = robots.load("paper_arm")
    # the CGA controller as the studies run it: CGA kinematics and errors evaluated in the
    # algebra (eqs. 29, 38); the baseline: Pinocchio kinematics, numpy errors
    providers = {
        "cga": (entry.cga_chain("arm"), "cga"),
        "pinocchio": (entry.pinocchio_kinematics("arm"), "numpy"),
    }
    runs = {}
    for name, (kin, path) in providers.items():
        ctl = TrackingController(kin, TaskLaw(k1=1.0, k2=2.0, error_path=path), name=name)
        runs[name] = simulate(ctl, CircleReference(), np.zeros(6), dt=1e-3, duration=10.0)
    assert runs["pinocchio"].controller == "pinocchio"
    assert np.abs(runs["cga"].q - runs["pinocchio"].q).max() <= 1e-9
    assert runs["cga"].position_error[0] > 0.1  # a real transient, not a trivial run
    assert runs["cga"].position_error[-1] < 1e-3


def test_complex_q_is_rejected_not_truncated() -> None:
    from cgactl.errors import InvalidInputError

    ctl = TrackingController(ARM, TaskLaw())
    with pytest.raises(InvalidInputError, match="real numbers"):
        ctl.check_q(np.zeros(ctl.dof) + 0.1j)
