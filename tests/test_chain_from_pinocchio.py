"""SerialChain.from_pinocchio on URDFs written here: every supported joint type with fixed joints
in between, chains along and against the tree, the q mapping, and the errors."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cgactl.baselines.pinocchio_kinematics import PinocchioKinematics
from cgactl.chain.serial_chain import SerialChain
from cgactl.errors import (
    FrameNotFoundError,
    FreeFlyerRootError,
    InvalidInputError,
    ShapeError,
    UnsupportedJointError,
)

# (name, type, axis, parent, child, origin xyz, origin rpy)
JOINTS = [
    ("j_rz", "revolute", "0 0 1", "base", "l1", "0 0 0.1", "0.1 0.2 0.3"),
    ("f_a", "fixed", None, "l1", "l1b", "0.05 0.02 0.3", "0.3 -0.2 0.1"),
    ("j_run", "revolute", "0.3 -0.5 0.81", "l1b", "l2", "0.1 0 0.2", "0 0.4 0"),
    ("j_px", "prismatic", "1 0 0", "l2", "l3", "0 0.2 0", "0.5 0 0"),
    ("j_pun", "prismatic", "0.2 0.7 -0.3", "l3", "l4", "0 0 0.15", "0 0 0.7"),
    ("f_b", "fixed", None, "l4", "l4b", "0.1 0.1 0", "0.2 0.2 0.2"),
    ("j_cy", "continuous", "0 1 0", "l4b", "l5", "0 0 0.25", "0 0 0"),
    ("j_cun", "continuous", "1 1 0", "l5", "l6", "0.1 0 0.1", "-0.3 0 0.2"),
    ("f_tip", "fixed", None, "l6", "tip", "0 0.05 0.12", "0 0.1 0"),
    ("j_side", "revolute", "0 1 0", "l2", "side", "0.2 0 0", "0 0 0.5"),
]
EXPECTED_TYPES = {
    "j_rz": "JointModelRZ",
    "j_run": "JointModelRevoluteUnaligned",
    "j_px": "JointModelPX",
    "j_pun": "JointModelPrismaticUnaligned",
    "j_cy": "JointModelRUBY",
    "j_cun": "JointModelRevoluteUnboundedUnaligned",
    "j_side": "JointModelRY",
}


def urdf_text(joints: list[tuple]) -> str:
    links = {"base"} | {j[3] for j in joints} | {j[4] for j in joints}
    parts = ['<?xml version="1.0"?>\n<robot name="synthetic">']
    parts += [f'<link name="{name}"/>' for name in sorted(links)]
    for name, kind, axis, parent, child, xyz, rpy in joints:
        body = f'<parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/>'
        if axis is not None:
            body += f'<axis xyz="{axis}"/>'
        if kind in ("revolute", "prismatic"):
            body += '<limit lower="-1.5" upper="1.2" effort="1" velocity="1"/>'
        parts.append(f'<joint name="{name}" type="{kind}">{body}</joint>')
    parts.append("</robot>")
    return "\n".join(parts)


def write_model(tmp_path, joints, root_joint=None):
    path = tmp_path / "robot.urdf"
    path.write_text(urdf_text(joints))
    if root_joint is None:
        return pin.buildModelFromUrdf(str(path))
    return pin.buildModelFromUrdf(str(path), root_joint)


@pytest.fixture
def model(tmp_path):
    return write_model(tmp_path, JOINTS)


def sample(chain: SerialChain, count: int, seed: int = 0) -> np.ndarray:
    lo = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    hi = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
    return np.random.default_rng(seed).uniform(lo, hi, size=(count, chain.dof))


def test_urdf_produces_every_supported_joint_type(model):
    types = {model.names[j]: model.joints[j].shortname() for j in range(1, model.njoints)}
    assert types == EXPECTED_TYPES


@pytest.mark.parametrize(
    ("tip", "base", "names"),
    [
        ("tip", None, ["j_rz", "j_run", "j_px", "j_pun", "j_cy", "j_cun"]),
        ("base", "tip", ["j_cun", "j_cy", "j_pun", "j_px", "j_run", "j_rz"]),  # against the tree
        ("side", "tip", ["j_cun", "j_cy", "j_pun", "j_px", "j_side"]),  # up, then down
        ("l4b", "l1", ["j_run", "j_px", "j_pun"]),
    ],
)
def test_chain_matches_pinocchio(model, tip, base, names):
    chain = SerialChain.from_pinocchio(model, tip, base)
    reference = PinocchioKinematics(model, tip, base)
    assert list(chain.joint_names) == names == list(reference.joint_names)
    data = model.createData()
    configurations = sample(chain, 300)
    batch = chain.kinematics(configurations)
    for i, q in enumerate(configurations):
        ref = reference.kinematics(q)
        np.testing.assert_allclose(batch.pose[i], ref.pose, atol=1e-12)
        np.testing.assert_allclose(batch.J_x[i], ref.J_x, atol=1e-11)
        np.testing.assert_allclose(batch.J_L[i], ref.J_L, atol=1e-11)
        np.testing.assert_allclose(batch.J_w[i], ref.J_w, atol=1e-11)
        # the pose straight from Pinocchio's frame placements
        pin.framesForwardKinematics(model, data, chain.to_pinocchio_q(q))
        b_id = 0 if base is None else model.getFrameId(base)
        rel = data.oMf[b_id].inverse() * data.oMf[model.getFrameId(tip)]
        np.testing.assert_allclose(batch.pose[i], rel.homogeneous, atol=1e-12)


def test_custom_end_effector_point_and_line(model):
    point, n = np.array([0.1, -0.2, 0.3]), np.array([0.6, 0.0, 0.8])
    line = np.r_[n, np.cross([0.0, 0.5, 0.1], n)]
    chain = SerialChain.from_pinocchio(model, "tip", "l1", ee_point=point, ee_line=line)
    reference = PinocchioKinematics(model, "tip", "l1", ee_point=point, ee_line=line)
    for q in sample(chain, 50, seed=3):
        a, b = chain.kinematics(q), reference.kinematics(q)
        for field in ("position", "line", "J_x", "J_L", "J_w"):
            np.testing.assert_allclose(getattr(a, field), getattr(b, field), atol=1e-11)


def test_pinocchio_q_mapping(model):
    chain = SerialChain.from_pinocchio(model, "tip")
    q = np.array([0.3, -0.4, 0.2, -0.1, 2.9, -2.5])
    q_pin = chain.to_pinocchio_q(q)
    assert q_pin.shape == (model.nq,)
    j_cy = model.joints[model.getJointId("j_cy")]
    np.testing.assert_allclose(q_pin[j_cy.idx_q : j_cy.idx_q + 2], [np.cos(2.9), np.sin(2.9)])
    np.testing.assert_allclose(chain.from_pinocchio_q(q_pin), q, atol=1e-15)
    # joints off the chain come from q_full, else from the neutral configuration
    side = model.joints[model.getJointId("j_side")].idx_q
    assert chain.to_pinocchio_q(q)[side] == 0.0
    q_full = pin.neutral(model)
    q_full[side] = 0.7
    assert chain.to_pinocchio_q(q, q_full)[side] == 0.7
    with pytest.raises(ShapeError):
        chain.from_pinocchio_q(np.zeros(model.nq + 1))
    with pytest.raises(ShapeError):
        chain.to_pinocchio_q(q, np.zeros(3))
    with pytest.raises(ShapeError):
        chain.to_pinocchio_q(q[:3])


def test_limits_come_from_the_urdf(model):
    chain = SerialChain.from_pinocchio(model, "tip")
    np.testing.assert_array_equal(chain.lower[:4], -1.5)
    np.testing.assert_array_equal(chain.upper[:4], 1.2)
    assert np.all(np.isinf(chain.lower[4:])) and np.all(np.isinf(chain.upper[4:]))


def test_floating_joint_inside_a_chain_is_refused_with_advice(tmp_path):
    joints = [
        *JOINTS[:3],
        ("j_bad", "floating", "0 0 1", "l2", "l3", "0 0 0.1", "0 0 0"),
        *JOINTS[4:9],
    ]
    model = write_model(tmp_path, joints)
    with pytest.raises(FreeFlyerRootError) as info:
        SerialChain.from_pinocchio(model, "tip")
    assert info.value.joint == "j_bad" and info.value.joint_type == "JointModelFreeFlyer"
    assert "use base = 'l3'" in str(info.value) and "lock the root joint" in str(info.value)
    SerialChain.from_pinocchio(model, "l2")  # the joints before it are fine
    SerialChain.from_pinocchio(model, "tip", "l3")  # and so are the ones after it


def test_planar_urdf_joint_is_three_screws(tmp_path):
    joints = [
        *JOINTS[:3],
        ("j_pl", "planar", "0 0 1", "l2", "l3", "0 0 0.1", "0 0 0"),
        *JOINTS[4:9],
    ]
    model = write_model(tmp_path, joints)
    chain = SerialChain.from_pinocchio(model, "tip")
    assert chain.joint_names[2:5] == ("j_pl:0", "j_pl:1", "j_pl:2")
    reference = PinocchioKinematics(model, "tip")
    for q in sample(chain, 20):
        a, b = chain.kinematics(q), reference.kinematics(q)
        np.testing.assert_allclose(a.pose, b.pose, atol=1e-12)
        np.testing.assert_allclose(a.J_x, b.J_x, atol=1e-11)


def test_spherical_joint_is_three_screws():
    # plain URDF has no spherical joint type: build the model directly (RZ, ball, RY, tip frame)
    model = pin.Model()
    offset = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.2]))
    a = model.addJoint(0, pin.JointModelRZ(), offset, "hip")
    ball = model.addJoint(a, pin.JointModelSpherical(), offset, "ball")
    b = model.addJoint(ball, pin.JointModelRY(), offset, "knee")
    model.addFrame(pin.Frame("foot", b, 0, offset, pin.FrameType.OP_FRAME))
    chain = SerialChain.from_pinocchio(model, "foot")
    assert chain.joint_names == ("hip", "ball:0", "ball:1", "ball:2", "knee")
    q = np.array([0.3, 0.2, -0.4, 0.5, -0.6])
    reference = PinocchioKinematics(model, "foot")
    np.testing.assert_allclose(chain.pose(q), reference.kinematics(q).pose, atol=1e-12)


def test_free_flyer_root(tmp_path):
    model = write_model(tmp_path, JOINTS, pin.JointModelFreeFlyer())
    with pytest.raises(UnsupportedJointError) as info:
        SerialChain.from_pinocchio(model, "tip")
    assert info.value.joint_type == "JointModelFreeFlyer"
    assert "use base = 'base' (the root body) or lock the root joint" in str(info.value)
    chain = SerialChain.from_pinocchio(model, "tip", "base")  # floating base not on the path
    reference = PinocchioKinematics(model, "tip", "base")
    q = sample(chain, 1)[0]
    np.testing.assert_allclose(chain.pose(q), reference.kinematics(q).pose, atol=1e-12)


def test_unknown_frames_list_valid_names(model):
    with pytest.raises(FrameNotFoundError) as info:
        SerialChain.from_pinocchio(model, "no_such_frame")
    assert info.value.frame == "no_such_frame"
    assert {"tip", "base", "l4b", "j_cun"} <= set(info.value.valid)
    assert "tip" in str(info.value)
    with pytest.raises(FrameNotFoundError):
        SerialChain.from_pinocchio(model, "tip", "nowhere")
    with pytest.raises(FrameNotFoundError):
        PinocchioKinematics(model, "nowhere")


def test_frames_without_joints_between(model):
    with pytest.raises(InvalidInputError, match="no joint between"):
        SerialChain.from_pinocchio(model, "l1b", "l1")
