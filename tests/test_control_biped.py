"""Section 7.2 on robots.load("paper_biped"): both legs track the three pelvis references
(paper units) with the paper's K₁, the closure error is reported, and the Pinocchio-kinematics
controller gives the same joint trajectories as the CGA one."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import robots
from cgactl.control import (
    BipedHipReference,
    Leg,
    SetPoint,
    TaskLaw,
    TrackingController,
    biped_metrics,
    in_base_frame,
    simulate,
    simulate_biped,
)
from cgactl.control.biped import rotation_angle
from cgactl.errors import InvalidInputError

ENTRY = robots.load("paper_biped")
GAINS = [1.9, 1.9, 1.9, 3.2, 3.2, 3.2]  # section 7.2.1: stacked [position; orientation]
REFERENCES = {
    "vertical": BipedHipReference.vertical(),
    "lateral": BipedHipReference.lateral(),
    "elliptical": BipedHipReference.elliptical(),
}
DURATION = 5.0


def _start(name: str, reference) -> dict[str, np.ndarray]:
    """Each leg's configuration with the pelvis on the reference at t = 0 (set-point run)."""
    q0 = {}
    for leg, spec in ENTRY.chains.items():
        ctl = TrackingController(ENTRY.cga_chain(leg), TaskLaw(k1=5.0, k2=5.0))
        s = reference.sample(0.0)
        target = in_base_frame(SetPoint(s.position, s.direction), spec.base_in_world)
        run = simulate(ctl, target, spec.q_nominal, dt=1e-2, duration=10.0)
        assert run.position_error[-1] < 1e-12, f"{name}: {leg} cannot reach the start"
        q0[leg] = run.q[-1]
    return q0


def _legs(method: str, q0: dict[str, np.ndarray]) -> list[Leg]:
    legs = []
    for leg, spec in ENTRY.chains.items():
        kin = ENTRY.cga_chain(leg) if method == "cga" else ENTRY.pinocchio_kinematics(leg)
        path = "cga" if method == "cga" else "numpy"  # errors in the algebra for the CGA run
        law = TaskLaw.with_stacked_gains(GAINS, error_path=path)
        ctl = TrackingController(kin, law, name=method)
        legs.append(Leg(leg, ctl, q0[leg], spec.base_in_world, spec.lower, spec.upper))
    return legs


@pytest.fixture(scope="module")
def cga_runs():
    runs = {}
    for name, ref in REFERENCES.items():
        q0 = _start(name, ref)
        runs[name] = (q0, simulate_biped(_legs("cga", q0), ref, dt=1e-3, duration=DURATION))
    return runs


@pytest.mark.parametrize("name", list(REFERENCES))
def test_each_reference_is_tracked_and_closure_is_reported(cga_runs, name: str) -> None:
    _, result = cga_runs[name]
    m = biped_metrics(result)
    assert m["position_max"] <= 1e-3  # paper units, whole 5 s run
    assert m["orientation_max"] <= 1e-3
    for key in ("closure_position_max", "closure_angle_max", "closure_angle_rms"):
        assert key in m and np.isfinite(m[key])
    # the legs share the pelvis point, so its closure is at the tracking-error level
    assert m["closure_position_max"] <= 2 * m["position_max"]
    # world pelvis from each leg = base_in_world · chain pose; check one sample by hand
    for leg in ENTRY.chains:
        run = result.legs[leg]
        world = ENTRY.chain(leg).base_in_world @ run.pose[100]
        np.testing.assert_allclose(result.pelvis_in_world[leg][100], world, atol=1e-14)
        np.testing.assert_allclose(
            world[:3, 3] - REFERENCES[name].sample(run.t[100]).position,
            ENTRY.chain(leg).base_in_world[:3, :3] @ run.e_p[100],
            atol=1e-14,
        )
    a, b = (result.pelvis_in_world[leg] for leg in ENTRY.chains)
    np.testing.assert_allclose(
        result.closure_position, np.linalg.norm(a[:, :3, 3] - b[:, :3, 3], axis=1), atol=1e-15
    )


@pytest.mark.parametrize("name", list(REFERENCES))
def test_pinocchio_controller_gives_the_same_joint_trajectory(cga_runs, name: str) -> None:
    q0, cga = cga_runs[name]
    pin_result = simulate_biped(_legs("pinocchio", q0), REFERENCES[name], duration=DURATION)
    for leg in ENTRY.chains:
        assert pin_result.legs[leg].controller == "pinocchio"
        assert np.abs(pin_result.legs[leg].q - cga.legs[leg].q).max() <= 1e-9


def test_rotation_angle_closed_form() -> None:
    for angle in (0.0, 1e-8, 0.3, 2.0, np.pi - 1e-6):
        axis = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
        assert rotation_angle(R) == pytest.approx(angle, abs=1e-12)


def test_two_distinct_legs_are_required() -> None:
    q0 = {leg: spec.q_nominal for leg, spec in ENTRY.chains.items()}
    legs = _legs("cga", q0)
    with pytest.raises(InvalidInputError, match="two legs"):
        simulate_biped(legs[:1], REFERENCES["vertical"], duration=0.1)
    with pytest.raises(InvalidInputError, match="distinct"):
        simulate_biped([legs[0], legs[0]], REFERENCES["vertical"], duration=0.1)
