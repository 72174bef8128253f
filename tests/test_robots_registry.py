"""cgactl.robots.load / robots.names / RobotEntry against the URDF files and Pinocchio.

Independent references: joint limits parsed from the URDF XML, frame placements and Jacobians
computed by Pinocchio directly.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from cgactl import robots
from cgactl.errors import FrameNotFoundError, NonFiniteError, ShapeError, UnknownNameError
from cgactl.robots.entry import RobotEntry

NAMES = ["panda", "paper_arm", "paper_biped", "talos_legs", "ur5"]
# panda: its second finger joint mimics the first (one configuration entry for both)
NQ = {"panda": 8, "paper_arm": 6, "paper_biped": 12, "talos_legs": 12, "ur5": 6}
UR5_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
PAPER_LEG = ("ankle_roll", "ankle_pitch", "knee", "hip_yaw", "hip_roll", "hip_pitch")
# robot -> chain -> (base frame, tip frame, joint names base -> tip)
CHAINS = {
    "paper_arm": {"arm": ("base_link", "tool", tuple(f"joint{i}" for i in range(1, 7)))},
    "ur5": {"arm": ("base_link", "tool0", UR5_JOINTS)},
    "panda": {"arm": ("panda_link0", "panda_hand", tuple(f"panda_joint{i}" for i in range(1, 8)))},
    "paper_biped": {
        f"{s}_leg": (f"{s}_sole", "pelvis_centre", tuple(f"{s}_{j}" for j in PAPER_LEG))
        for s in ("left", "right")
    },
    "talos_legs": {
        f"{s}_leg": (
            f"{s}_sole_link",
            "base_link",
            tuple(f"leg_{s}_{i}_joint" for i in range(6, 0, -1)),  # ankle roll ... hip yaw
        )
        for s in ("left", "right")
    },
}
MESH_SUFFIXES = (".stl", ".dae", ".obj", ".ply")


def urdf_limits(path: Path) -> dict[str, tuple[float, float, float]]:
    """joint name -> (lower, upper, velocity) from the URDF's <limit> tags."""
    limits = {}
    for joint in ET.parse(path).getroot().iter("joint"):
        tag = joint.find("limit")
        if tag is not None and joint.get("type") in ("revolute", "prismatic"):
            limits[joint.get("name")] = (
                float(tag.get("lower")),
                float(tag.get("upper")),
                float(tag.get("velocity")),
            )
    return limits


@pytest.fixture(scope="module", params=NAMES)
def entry(request: pytest.FixtureRequest) -> RobotEntry:
    return robots.load(request.param)


def test_names() -> None:
    assert robots.names() == NAMES


def test_unknown_robot_lists_valid_names() -> None:
    with pytest.raises(UnknownNameError) as info:
        robots.load("paper_arn")
    assert info.value.kind == "robot"
    assert info.value.name == "paper_arn"
    assert info.value.valid == NAMES
    assert isinstance(info.value, KeyError)
    for name in NAMES:
        assert name in str(info.value)


def test_load_is_cached(entry: RobotEntry) -> None:
    assert robots.load(entry.name) is entry


def test_models_and_meshes_load(entry: RobotEntry) -> None:
    assert entry.model.nq == NQ[entry.name]
    assert entry.q_default.shape == (entry.model.nq,)
    assert entry.urdf_path.is_file()
    assert entry.visual_model.ngeoms > 0
    for geom in entry.visual_model.geometryObjects:
        if geom.meshPath.lower().endswith(MESH_SUFFIXES):
            assert Path(geom.meshPath).is_file(), geom.meshPath
    assert entry.up_axis == ("y" if entry.name == "paper_biped" else "z")


def test_chain_frames_and_joint_order(entry: RobotEntry) -> None:
    assert set(entry.chains) == set(CHAINS[entry.name])
    for name, (base, tip, joints) in CHAINS[entry.name].items():
        chain = entry.chain(name)
        assert (chain.name, chain.base_frame, chain.tip_frame) == (name, base, tip)
        assert chain.joint_names == joints
        assert entry.model.existFrame(base) and entry.model.existFrame(tip)
    assert entry.root_chain in entry.chains


def test_limits_match_urdf_in_chain_order(entry: RobotEntry) -> None:
    limits = urdf_limits(entry.urdf_path)
    for chain in entry.chains.values():
        expected = np.array([limits[j] for j in chain.joint_names])
        for array in (chain.lower, chain.upper, chain.velocity_limit, chain.q_nominal):
            assert array.shape == (chain.dof,)
            assert not array.flags.writeable  # cached entries are shared
        np.testing.assert_allclose(chain.lower, expected[:, 0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(chain.upper, expected[:, 1], rtol=0, atol=1e-12)
        np.testing.assert_allclose(chain.velocity_limit, expected[:, 2], rtol=0, atol=1e-12)
        assert np.all(chain.lower < chain.q_nominal) and np.all(chain.q_nominal < chain.upper)


def test_configuration_round_trips(entry: RobotEntry) -> None:
    rng = np.random.default_rng(3)
    for name, chain in entry.chains.items():
        q_chain = rng.uniform(chain.lower, chain.upper)
        q = entry.configuration({name: q_chain})
        assert q.shape == (entry.model.nq,)
        for angle, joint in zip(q_chain, chain.joint_names, strict=True):
            assert q[entry.model.joints[entry.model.getJointId(joint)].idx_q] == angle
        np.testing.assert_array_equal(entry.chain_configuration(q, name), q_chain)
        untouched = np.ones(entry.model.nq, dtype=bool)
        untouched[list(chain.idx_q)] = False
        np.testing.assert_array_equal(q[untouched], entry.q_default[untouched])
        for other, spec in entry.chains.items():
            if other != name:
                np.testing.assert_array_equal(entry.chain_configuration(q, other), spec.q_nominal)
    np.testing.assert_array_equal(entry.configuration({}), entry.q_default)


def test_configuration_rejects_bad_input(entry: RobotEntry) -> None:
    name, chain = next(iter(entry.chains.items()))
    with pytest.raises(ShapeError):
        entry.configuration({name: np.zeros(chain.dof + 1)})
    bad = np.array(chain.q_nominal)
    bad[1] = np.nan
    with pytest.raises(NonFiniteError) as info:
        entry.configuration({name: bad})
    assert info.value.index == 1
    with pytest.raises(UnknownNameError) as unknown:
        entry.configuration({"tentacle": np.zeros(3)})
    assert unknown.value.valid == sorted(entry.chains)


def test_base_stays_put_in_world(entry: RobotEntry) -> None:
    """root_in_world · (root → base at q) = base_in_world for every q (the base is fixed)."""
    rng = np.random.default_rng(11)
    for name, chain in entry.chains.items():
        q_chain = rng.uniform(chain.lower, chain.upper)
        q = entry.configuration({name: q_chain})
        data = entry.model.createData()
        pin.framesForwardKinematics(entry.model, data, q)
        root_to_base = data.oMf[entry.model.getFrameId(chain.base_frame)].homogeneous
        world_root = entry.root_in_world({name: q_chain}, name)
        np.testing.assert_allclose(world_root @ root_to_base, chain.base_in_world, atol=1e-12)


@pytest.mark.parametrize("name", ["paper_biped", "talos_legs"])
def test_legs_agree_on_the_pelvis_at_nominal(name: str) -> None:
    entry = robots.load(name)
    left, right = (entry.root_in_world({}, f"{side}_leg") for side in ("left", "right"))
    np.testing.assert_allclose(left, right, atol=1e-12)


def test_talos_soles_flat_on_the_ground_with_bent_knees() -> None:
    talos = robots.load("talos_legs")
    for side in ("left", "right"):
        chain = talos.chain(f"{side}_leg")
        np.testing.assert_allclose(chain.base_in_world[2, 3], 0.0, atol=1e-12)
        np.testing.assert_allclose(chain.base_in_world[:3, :3], np.eye(3), atol=1e-12)
        assert chain.q_nominal[chain.joint_names.index(f"leg_{side}_4_joint")] > 0.5  # knee
    pelvis = talos.root_in_world({})
    np.testing.assert_allclose(pelvis[:3, :3], np.eye(3), atol=1e-12)
    assert 0.9 < pelvis[2, 3] < 1.1  # half-sitting pelvis height [m]


@pytest.mark.parametrize("name", ["ur5", "panda", "paper_arm"])
def test_arm_nominal_is_away_from_singularities(name: str) -> None:
    entry = robots.load(name)
    chain = entry.chain("arm")
    data = entry.model.createData()
    q = entry.configuration({"arm": chain.q_nominal})
    pin.computeJointJacobians(entry.model, data, q)
    pin.updateFramePlacements(entry.model, data)
    frame = entry.model.getFrameId(chain.tip_frame)
    jac = pin.getFrameJacobian(entry.model, data, frame, pin.LOCAL_WORLD_ALIGNED)[
        :, list(chain.idx_v)
    ]
    sigma = np.linalg.svd(jac, compute_uv=False)
    assert sigma[-1] > 0.2, sigma
    assert np.all(chain.q_nominal > chain.lower + 0.1) and np.all(
        chain.q_nominal < chain.upper - 0.1
    )


def test_unknown_frame_and_chain_names() -> None:
    arm = robots.load("paper_arm")
    with pytest.raises(FrameNotFoundError) as info:
        arm.frame_placement({}, "tool1")
    assert "tool" in info.value.valid
    for method in (arm.chain, arm.cga_chain, arm.pinocchio_kinematics):
        with pytest.raises(UnknownNameError) as unknown:
            method("leg")
        assert unknown.value.valid == ["arm"]


def _relative_pose(entry: RobotEntry, chain_name: str, q_chain: np.ndarray) -> np.ndarray:
    """Pinocchio base → tip placement at chain coordinates q_chain."""
    chain = entry.chain(chain_name)
    data = entry.model.createData()
    pin.framesForwardKinematics(entry.model, data, entry.configuration({chain_name: q_chain}))
    base = data.oMf[entry.model.getFrameId(chain.base_frame)]
    tip = data.oMf[entry.model.getFrameId(chain.tip_frame)]
    return np.array((base.inverse() * tip).homogeneous)


def _fd_position_jacobian(entry: RobotEntry, chain_name: str, q_chain: np.ndarray) -> np.ndarray:
    h = 1e-6
    columns = []
    for k in range(q_chain.size):
        dq = np.zeros(q_chain.size)
        dq[k] = h
        plus = _relative_pose(entry, chain_name, q_chain + dq)[:3, 3]
        minus = _relative_pose(entry, chain_name, q_chain - dq)[:3, 3]
        columns.append((plus - minus) / (2 * h))
    return np.array(columns).T


def test_cga_chain_matches_pinocchio_in_chain_coordinates(entry: RobotEntry) -> None:
    """cga_chain(chain) uses the same joints, order and coordinates (URDF angles) as the spec."""
    rng = np.random.default_rng(5)
    for name, spec in entry.chains.items():
        chain = entry.cga_chain(name)
        assert chain.dof == spec.dof
        assert tuple(chain.joint_names) == spec.joint_names
        q = rng.uniform(np.maximum(spec.lower, -2.0), np.minimum(spec.upper, 2.0))
        kin = chain.kinematics(q)
        np.testing.assert_allclose(kin.pose, _relative_pose(entry, name, q), atol=1e-12)
        np.testing.assert_allclose(kin.J_x, _fd_position_jacobian(entry, name, q), atol=1e-8)


def test_pinocchio_kinematics_agrees_with_cga_chain(entry: RobotEntry) -> None:
    rng = np.random.default_rng(6)
    for name, spec in entry.chains.items():
        provider = entry.pinocchio_kinematics(name)
        assert provider.dof == spec.dof
        assert tuple(provider.joint_names) == spec.joint_names
        q = rng.uniform(np.maximum(spec.lower, -2.0), np.minimum(spec.upper, 2.0))
        ref = entry.cga_chain(name).kinematics(q)
        got = provider.kinematics(q)
        np.testing.assert_allclose(got.pose, _relative_pose(entry, name, q), atol=1e-12)
        for field_name in ("position", "line", "J_x", "J_L", "J_w"):
            np.testing.assert_allclose(
                getattr(got, field_name), getattr(ref, field_name), atol=1e-10, err_msg=field_name
            )
