"""The paper's robots (robots/urdf/paper_arm.urdf, paper_biped.urdf) against eq. 44 / eq. 47.

Reference: Pinocchio (joint placements, frame placements and frame Jacobians). The
reachability tests run a small damped-least-squares CLIK written here (Pinocchio Jacobians
only) on the position + end-effector-direction task:

- approach: from the nominal configuration, clipped Newton steps (≤ 0.01 rad each, so the
  iterates form a quasi-continuous path) onto the reference at t = 0;
- tracking, dt = 1 ms over one period: a feed-forward predictor dq = J⁺ [ẋ_ref dt; 0] followed
  by DLS corrections until the error is below 1e-10.

Along both, the smallest singular values of the 3×6 position Jacobian J_x and of the 5×6 task
Jacobian [J_x; P J_n] (P: the two directions normal to the reference direction) must stay above
the margins below, the joints inside their limits (with 0.1 rad to spare) and under their speed
limits. Measured minima (python -m pytest tests/test_paper_robots.py -s prints them):
arm h = sqrt(det(J_x J_x^T)) = 0.354 (ERRATA quotes ≈ 0.34 for this arm), σ_min(J_x) = 0.379,
σ_5(task) = 0.307; biped legs σ_min(J_x) ≥ 0.81, σ_5(task) ≥ 0.63 (paper units).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
import pytest

from cgactl import robots
from cgactl.robots.entry import ChainSpec, RobotEntry

ARM_MIN_H = 0.30
ARM_MIN_SIGMA_X = 0.30
ARM_MIN_SIGMA_TASK = 0.25
BIPED_MIN_SIGMA_X = 0.6
BIPED_MIN_SIGMA_TASK = 0.5
LIMIT_CLEARANCE = 0.1  # rad


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class RelativeKinematics:
    """Tip point, tip z axis and their Jacobians relative to the chain base, in world coordinates.

    Computed from Pinocchio WORLD frame Jacobians of tip and base (the base moves in the model
    when the chain runs against the tree): the relative spatial velocity is V_tip - V_base.
    """

    def __init__(self, entry: RobotEntry, chain: ChainSpec) -> None:
        self.entry, self.chain = entry, chain
        self.model = entry.model
        self.data = self.model.createData()
        self.base = self.model.getFrameId(chain.base_frame)
        self.tip = self.model.getFrameId(chain.tip_frame)
        self.columns = [
            self.model.joints[self.model.getJointId(j)].idx_v for j in chain.joint_names
        ]

    def __call__(self, q_chain: np.ndarray) -> tuple[np.ndarray, ...]:
        model, data = self.model, self.data
        q = self.entry.configuration({self.chain.name: q_chain})
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        root_b, root_t = data.oMf[self.base], data.oMf[self.tip]
        jb = pin.getFrameJacobian(model, data, self.base, pin.WORLD)[:, self.columns]
        jt = pin.getFrameJacobian(model, data, self.tip, pin.WORLD)[:, self.columns]
        dv = jt - jb
        p = root_t.translation
        to_world = self.chain.base_in_world[:3, :3] @ root_b.rotation.T
        x = to_world @ (p - root_b.translation) + self.chain.base_in_world[:3, 3]
        j_x = to_world @ (dv[:3] - skew(p) @ dv[3:])
        j_w = to_world @ dv[3:]
        n = to_world @ root_t.rotation[:, 2]
        return x, n, j_x, -skew(n) @ j_w, j_w


@dataclass
class TrackingRecord:
    max_error: float = 0.0
    min_h: float = np.inf
    min_sigma_x: float = np.inf
    min_sigma_task: float = np.inf
    max_step: float = 0.0
    max_speed: np.ndarray = field(default_factory=lambda: np.zeros(6))
    q_min: np.ndarray = field(default_factory=lambda: np.full(6, np.inf))
    q_max: np.ndarray = field(default_factory=lambda: np.full(6, -np.inf))
    approach_error: float = np.inf


def track(
    entry: RobotEntry,
    chain_name: str,
    x_ref: Callable[[float], np.ndarray],
    v_ref: Callable[[float], np.ndarray],
    n_ref: np.ndarray,
    period: float,
    dt: float = 1e-3,
    damping: float = 1e-6,
) -> TrackingRecord:
    """Approach x_ref(0) from q_nominal, then track one period (see the module docstring)."""
    chain = entry.chain(chain_name)
    kin = RelativeKinematics(entry, chain)
    helper = np.cross(n_ref, [1.0, 0.0, 0.0] if abs(n_ref[0]) < 0.9 else [0.0, 1.0, 0.0])
    a = helper / np.linalg.norm(helper)
    project = np.vstack([a, np.cross(n_ref, a)])
    rec = TrackingRecord()

    def dls(j: np.ndarray, e: np.ndarray) -> np.ndarray:
        return j.T @ np.linalg.solve(j @ j.T + damping**2 * np.eye(j.shape[0]), e)

    def observe(q: np.ndarray, j_x: np.ndarray, j_task: np.ndarray) -> None:
        rec.min_h = min(rec.min_h, float(np.sqrt(np.linalg.det(j_x @ j_x.T))))
        rec.min_sigma_x = min(rec.min_sigma_x, np.linalg.svd(j_x, compute_uv=False)[-1])
        rec.min_sigma_task = min(rec.min_sigma_task, np.linalg.svd(j_task, compute_uv=False)[-1])
        rec.q_min, rec.q_max = np.minimum(rec.q_min, q), np.maximum(rec.q_max, q)

    def correct(q: np.ndarray, target: np.ndarray, max_step: float, iterations: int):
        for _ in range(iterations + 1):
            x, n, j_x, j_n, _ = kin(q)
            j_task = np.vstack([j_x, project @ j_n])
            observe(q, j_x, j_task)
            error = max(np.linalg.norm(target - x), np.linalg.norm(n_ref - n))
            if error < 1e-10:
                break
            dq = dls(j_task, np.concatenate([target - x, project @ (n_ref - n)]))
            q = q + dq * min(1.0, max_step / np.max(np.abs(dq)))
        return q, error, j_task

    q, rec.approach_error, _ = correct(chain.q_nominal.copy(), x_ref(0.0), 0.01, 3000)
    for k in range(1, round(period / dt) + 1):
        t = k * dt
        q_prev = q
        _, _, j_x, j_n, _ = kin(q)
        j_task = np.vstack([j_x, project @ j_n])
        q = q + dls(j_task, np.concatenate([v_ref(t - dt / 2) * dt, np.zeros(2)]))
        q, error, _ = correct(q, x_ref(t), 0.05, 20)
        rec.max_error = max(rec.max_error, error)
        rec.max_step = max(rec.max_step, float(np.max(np.abs(q - q_prev))))
        rec.max_speed = np.maximum(rec.max_speed, np.abs(q - q_prev) / dt)
    return rec


def assert_tracked(rec: TrackingRecord, chain: ChainSpec, min_sigma_x: float, min_task: float):
    assert rec.approach_error < 1e-10
    assert rec.max_error < 1e-6
    assert rec.min_sigma_x > min_sigma_x
    assert rec.min_sigma_task > min_task
    assert rec.max_step < 0.01  # no jump: the solution branch is continuous at dt = 1 ms
    assert np.all(rec.q_min > chain.lower + LIMIT_CLEARANCE)
    assert np.all(rec.q_max < chain.upper - LIMIT_CLEARANCE)
    assert np.all(rec.max_speed < chain.velocity_limit)


# ---------------------------------------------------------------- paper arm (eq. 44, ERRATA)

E = np.eye(3)
# (direction n, point p) of L1..L6 at q = 0: e12 = +z, e31 = +y, e13 = -y, e23 = +x.
ARM_LINES = [
    (E[2], (0.0, 0.0, 0.0)),
    (E[1], (0.0, 0.0, 0.4)),
    (-E[1], (0.0, 0.0, 1.1)),
    (E[0], (0.35, 0.0, 1.1)),
    (-E[1], (0.7, 0.0, 1.1)),
    (E[2], (0.7, 0.0, 1.1)),
]


@pytest.fixture(scope="module")
def arm() -> RobotEntry:
    return robots.load("paper_arm")


@pytest.fixture(scope="module")
def biped() -> RobotEntry:
    return robots.load("paper_biped")


def test_arm_frames_exist(arm: RobotEntry) -> None:
    for frame in ["base_link", "tool"] + [f"link{i}" for i in range(1, 7)]:
        assert arm.model.existFrame(frame), frame
    assert arm.chain("arm").joint_names == tuple(f"joint{i}" for i in range(1, 7))


def test_arm_joint_lines_are_eq44_at_home(arm: RobotEntry) -> None:
    data = arm.model.createData()
    pin.forwardKinematics(arm.model, data, arm.configuration({"arm": np.zeros(6)}))
    for i, (n, p) in enumerate(ARM_LINES, start=1):
        jid = arm.model.getJointId(f"joint{i}")
        axis = data.oMi[jid].rotation @ np.ravel(data.joints[jid].S)[3:]  # world axis
        origin = data.oMi[jid].translation
        np.testing.assert_allclose(axis, n, atol=1e-12)
        np.testing.assert_allclose(origin, p, atol=1e-12)
        # Plücker (n, p × n) of eq. 44: L_i = n I_e - einf ∧ (p × n)
        np.testing.assert_allclose(np.cross(origin, axis), np.cross(p, n), atol=1e-12)


def test_arm_tool_points_down_at_home(arm: RobotEntry) -> None:
    tool = arm.frame_placement({"arm": np.zeros(6)}, "tool")
    np.testing.assert_allclose(tool[:3, 3], [0.7, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(tool[:3, 2], [0.0, 0.0, -1.0], atol=1e-12)  # L_ref direction


def test_arm_nominal_is_home_and_inside_limits(arm: RobotEntry) -> None:
    chain = arm.chain("arm")
    np.testing.assert_array_equal(chain.q_nominal, np.zeros(6))
    np.testing.assert_array_equal(chain.base_in_world, np.eye(4))
    assert np.all(chain.lower < -1.5) and np.all(chain.upper > 1.5)


def test_relative_kinematics_matches_finite_differences(arm: RobotEntry, biped: RobotEntry):
    """The CLIK helper's Jacobians (used below) against central differences of its own FK."""
    rng = np.random.default_rng(7)
    for entry, chain_name in [(arm, "arm"), (biped, "left_leg"), (biped, "right_leg")]:
        chain = entry.chain(chain_name)
        kin = RelativeKinematics(entry, chain)
        q = chain.q_nominal + rng.uniform(-0.3, 0.3, chain.dof)
        _, _, j_x, j_n, _ = kin(q)
        h = 1e-6
        for k in range(chain.dof):
            dq = np.zeros(chain.dof)
            dq[k] = h
            xp, np_, *_ = kin(q + dq)
            xm, nm, *_ = kin(q - dq)
            np.testing.assert_allclose(j_x[:, k], (xp - xm) / (2 * h), atol=1e-8)
            np.testing.assert_allclose(j_n[:, k], (np_ - nm) / (2 * h), atol=1e-8)


def test_arm_tracks_eq46_circle_with_tool_down(arm: RobotEntry) -> None:
    rec = track(
        arm,
        "arm",
        lambda t: np.array([0.75, 0.45 * np.cos(2 * t), 0.75 + 0.45 * np.sin(2 * t)]),
        lambda t: np.array([0.0, -0.9 * np.sin(2 * t), 0.9 * np.cos(2 * t)]),
        np.array([0.0, 0.0, -1.0]),
        period=np.pi,
    )
    print(
        f"\npaper_arm circle: min h = {rec.min_h:.4f}, min sigma(J_x) = {rec.min_sigma_x:.4f}, "
        f"min sigma_5(task) = {rec.min_sigma_task:.4f}, max error = {rec.max_error:.2e}, "
        f"max |qdot| = {np.round(rec.max_speed, 3)}"
    )
    assert rec.min_h > ARM_MIN_H
    assert_tracked(rec, arm.chain("arm"), ARM_MIN_SIGMA_X, ARM_MIN_SIGMA_TASK)


# ---------------------------------------------------------------- paper biped (eq. 47)

LEG_JOINTS = ("ankle_roll", "ankle_pitch", "knee", "hip_yaw", "hip_roll", "hip_pitch")
# Directions of L1..L6 in eq. 47: e32 = -x, e12 = +z, e21 = -z, e13 = -y, e32 = -x, e12 = +z.
LEG_DIRECTIONS = [-E[0], E[2], -E[2], -E[1], -E[0], E[2]]
FOOT_Z = {"left": 0.7, "right": 1.5}
X_FOOT = 0.3238
# Joint points at q = 0 (straight legs): ankle 0.4 above the sole, knee 2.6, hip 4.8.
LEG_HEIGHTS = [0.4, 0.4, 2.6, 4.8, 4.8, 4.8]


def test_biped_frames_and_chain_order(biped: RobotEntry) -> None:
    for frame in ["pelvis", "pelvis_centre", "left_sole", "right_sole"]:
        assert biped.model.existFrame(frame), frame
    assert biped.up_axis == "y"
    for side in ("left", "right"):
        chain = biped.chain(f"{side}_leg")
        assert (chain.base_frame, chain.tip_frame) == (f"{side}_sole", "pelvis_centre")
        assert chain.joint_names == tuple(f"{side}_{j}" for j in LEG_JOINTS)


@pytest.mark.parametrize("side", ["left", "right"])
def test_biped_chain_lines_are_eq47_at_zero(biped: RobotEntry, side: str) -> None:
    """Foot → pelvis: +q_i moves the pelvis right-handed about L_i of eq. 47 (world coords)."""
    chain = biped.chain(f"{side}_leg")
    q0 = np.zeros(6)
    *_, j_w = RelativeKinematics(biped, chain)(q0)
    world_from_root = biped.root_in_world({chain.name: q0}, chain.name)
    data = biped.model.createData()
    pin.forwardKinematics(biped.model, data, biped.configuration({chain.name: q0}))
    for k, name in enumerate(chain.joint_names):
        n = LEG_DIRECTIONS[k]
        p = np.array([X_FOOT, LEG_HEIGHTS[k], FOOT_Z[side]])
        np.testing.assert_allclose(j_w[:, k], n, atol=1e-12)
        jid = biped.model.getJointId(name)
        origin = world_from_root[:3, :3] @ data.oMi[jid].translation + world_from_root[:3, 3]
        np.testing.assert_allclose(origin, p, atol=1e-12)
        # The URDF axis is -L_i because the tree runs pelvis -> foot.
        local_axis = np.ravel(data.joints[jid].S)[3:]
        axis = world_from_root[:3, :3] @ data.oMi[jid].rotation @ local_axis
        np.testing.assert_allclose(axis, -n, atol=1e-12)


@pytest.mark.parametrize("side", ["left", "right"])
def test_biped_nominal_stance(biped: RobotEntry, side: str) -> None:
    chain = biped.chain(f"{side}_leg")
    np.testing.assert_allclose(chain.base_in_world[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(chain.base_in_world[:3, 3], [X_FOOT, 0.0, FOOT_Z[side]], atol=1e-12)
    x, n, *_ = RelativeKinematics(biped, chain)(chain.q_nominal)
    np.testing.assert_allclose(x, [0.3238, 4.2, 1.1], atol=1e-12)
    np.testing.assert_allclose(n, [0.0, 0.0, 1.0], atol=1e-12)
    pelvis = biped.root_in_world({}, chain.name) @ biped.frame_placement({}, "pelvis_centre")
    np.testing.assert_allclose(pelvis[:3, :3], np.eye(3), atol=1e-12)
    knee = chain.q_nominal[2]
    assert chain.lower[2] + 0.5 < knee < chain.upper[2] - 0.5  # bent, clear of straight (0)


BIPED_REFERENCES = {
    "vertical": (
        lambda t: np.array([0.3238, 4.2 - 0.3 * np.sin(0.5 * np.pi * t), 1.1]),
        lambda t: np.array([0.0, -0.15 * np.pi * np.cos(0.5 * np.pi * t), 0.0]),
        4.0,
    ),
    "lateral": (
        lambda t: np.array([0.32, 4.0, 1.1 - 0.4 * np.sin(2 * t)]),
        lambda t: np.array([0.0, 0.0, -0.8 * np.cos(2 * t)]),
        np.pi,
    ),
    "elliptical": (
        lambda t: np.array([0.32, 4.0 - 0.2 * np.cos(2 * t), 1.1 - 0.2 * np.sin(2 * t)]),
        lambda t: np.array([0.0, 0.4 * np.sin(2 * t), -0.4 * np.cos(2 * t)]),
        np.pi,
    ),
}


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("reference", list(BIPED_REFERENCES))
def test_biped_leg_tracks_section_7_2_reference(biped: RobotEntry, side: str, reference: str):
    x_ref, v_ref, period = BIPED_REFERENCES[reference]
    rec = track(biped, f"{side}_leg", x_ref, v_ref, np.array([0.0, 0.0, 1.0]), period)
    print(
        f"\npaper_biped {side} {reference}: min sigma(J_x) = {rec.min_sigma_x:.4f}, "
        f"min sigma_5(task) = {rec.min_sigma_task:.4f}, max error = {rec.max_error:.2e}, "
        f"knee range = [{rec.q_min[2]:.3f}, {rec.q_max[2]:.3f}]"
    )
    assert_tracked(rec, biped.chain(f"{side}_leg"), BIPED_MIN_SIGMA_X, BIPED_MIN_SIGMA_TASK)


def test_tracking_check_fails_for_an_unreachable_circle(arm: RobotEntry) -> None:
    """The reachability check can fail: a circle 1 m further out is beyond the arm's reach."""
    rec = track(
        arm,
        "arm",
        lambda t: np.array([1.75, 0.45 * np.cos(2 * t), 0.75 + 0.45 * np.sin(2 * t)]),
        lambda t: np.array([0.0, -0.9 * np.sin(2 * t), 0.9 * np.cos(2 * t)]),
        np.array([0.0, 0.0, -1.0]),
        period=0.05,
    )
    assert rec.approach_error > 0.1


def test_cga_chains_carry_the_paper_lines() -> None:
    """cgactl.SerialChain built from the URDFs has eq. 44 / eq. 47 lines at q = 0 (base frame)."""
    arm = robots.load("paper_arm").cga_chain("arm")
    lines = arm.joint_lines(np.zeros(6))
    for k, (n, p) in enumerate(ARM_LINES):
        np.testing.assert_allclose(lines[k], np.concatenate([n, np.cross(p, n)]), atol=1e-12)
    biped = robots.load("paper_biped")
    for side in ("left", "right"):
        lines = biped.cga_chain(f"{side}_leg").joint_lines(np.zeros(6))
        for k, n in enumerate(LEG_DIRECTIONS):
            p = np.array([0.0, LEG_HEIGHTS[k], 0.0])  # above the sole, in sole coordinates
            np.testing.assert_allclose(lines[k], np.concatenate([n, np.cross(p, n)]), atol=1e-12)
