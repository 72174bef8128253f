"""Every joint type Pinocchio models, as CGA chains: helical screws, multi-dof joints as sequences
of screws, mimic joints as coupled coordinates, and the URDF extension types.

References: Pinocchio's frame placements (pose), its frame Jacobians through the exact velocity
map E (``PinocchioKinematics``), central finite differences of Pinocchio's placements in chain
coordinates (independent of E and of the chain), ``pin.difference`` (for E itself) and
``cgactl.motors.screw_motor`` (the library's screw motor, for the compiled helical kernel).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from cgactl.baselines.pinocchio_kinematics import PinocchioKinematics
from cgactl.chain.coupled import CoupledChain
from cgactl.chain.from_pinocchio import chain_path
from cgactl.chain.joint_types import euler_xyz_to_quaternion, quaternion_to_euler_xyz
from cgactl.chain.serial_chain import SerialChain
from cgactl.errors import (
    FrameNotFoundError,
    FreeFlyerRootError,
    ModelLoadError,
    UnsupportedJointError,
)
from cgactl.motors import motor_to_matrix, screw_motor
from cgactl.urdf import load_urdf

RNG = np.random.default_rng(7)


def placement(xyz, rpy=(0.0, 0.0, 0.0)) -> pin.SE3:
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz, dtype=float))


def unit(v) -> np.ndarray:
    v = np.array(v, dtype=float)
    return v / np.linalg.norm(v)


def composite() -> pin.JointModelComposite:
    joint = pin.JointModelComposite()
    joint.addJoint(pin.JointModelRX(), pin.SE3.Identity())
    joint.addJoint(pin.JointModelSpherical(), placement([0.0, 0.05, 0.1], [0.2, 0.0, -0.1]))
    joint.addJoint(pin.JointModelPY(), placement([0.1, 0.0, 0.0]))
    return joint


JOINT_MODELS = {
    "rx": lambda: pin.JointModelRX(),
    "run": lambda: pin.JointModelRevoluteUnaligned(unit([0.3, -0.5, 0.81])),
    "ruby": lambda: pin.JointModelRUBY(),
    "pz": lambda: pin.JointModelPZ(),
    "pun": lambda: pin.JointModelPrismaticUnaligned(unit([0.2, 0.7, -0.3])),
    "hx": lambda: pin.JointModelHX(0.05),
    "hy": lambda: pin.JointModelHY(-0.02),
    "hz": lambda: pin.JointModelHZ(0.3),
    "hun": lambda: pin.JointModelHelicalUnaligned(np.array([0.6, 0.0, 0.8]), 0.04),
    "sph": lambda: pin.JointModelSpherical(),
    "zyx": lambda: pin.JointModelSphericalZYX(),
    "uni": lambda: pin.JointModelUniversal(np.array([0.0, 0.6, 0.8]), np.array([1.0, 0.0, 0.0])),
    "planar": lambda: pin.JointModelPlanar(),
    "trans": lambda: pin.JointModelTranslation(),
    "comp": composite,
}


def model_with(kinds: list[str]) -> pin.Model:
    """A serial model of the given joint kinds (unaligned placements), a side branch and a tip."""
    model = pin.Model()
    parent = 0
    for k, kind in enumerate(kinds):
        offset = placement(RNG.uniform(-0.2, 0.3, 3), RNG.uniform(-0.5, 0.5, 3))
        parent = model.addJoint(parent, JOINT_MODELS[kind](), offset, f"{kind}{k}")
        model.appendBodyToJoint(parent, pin.Inertia.Random(), pin.SE3.Identity())
        model.addFrame(pin.Frame(f"body{k}", parent, 0, pin.SE3.Identity(), pin.FrameType.BODY))
    model.addFrame(
        pin.Frame(
            "tip", parent, 0, placement([0.05, 0.1, 0.12], [0, 0.1, 0]), pin.FrameType.OP_FRAME
        )
    )
    side = model.addJoint(1, pin.JointModelRY(), placement([0.2, 0.0, 0.0]), "side")
    model.addFrame(
        pin.Frame("side_tip", side, 0, placement([0.0, 0.1, 0.0]), pin.FrameType.OP_FRAME)
    )
    return model


def samples(chain, count: int) -> np.ndarray:
    lo = np.where(np.isfinite(chain.lower), chain.lower, -1.2)
    hi = np.where(np.isfinite(chain.upper), chain.upper, 1.2)
    lo, hi = np.maximum(lo, -1.2), np.minimum(hi, 1.2)  # Euler middle angles inside ±π/2
    return RNG.uniform(lo, hi, size=(count, chain.dof))


PIN_TYPES = {"body": pin.FrameType.BODY, "op": pin.FrameType.OP_FRAME, None: None}


def relative_placement(model, data, chain, q, tip: str, base: str | None, tip_type=None):
    pin.framesForwardKinematics(model, data, chain.to_pinocchio_q(q))
    b = 0 if base is None else model.getFrameId(base)
    kind = PIN_TYPES[tip_type]
    t = model.getFrameId(tip) if kind is None else model.getFrameId(tip, kind)
    return data.oMf[b].inverse() * data.oMf[t]


def check_against_pinocchio(model, tip, base=None, count=40, **frames):
    chain = SerialChain.from_pinocchio(model, tip, base, **frames)
    reference = PinocchioKinematics(model, tip, base, **frames)
    assert chain.joint_names == reference.joint_names
    data = model.createData()
    configurations = samples(chain, count)
    batch = chain.kinematics(configurations)
    worst = dict.fromkeys(("pose", "J", "fd"), 0.0)
    for i, q in enumerate(configurations):
        ref = reference.kinematics(q)
        tip_type = frames.get("tip_type")
        direct = relative_placement(model, data, chain, q, tip, base, tip_type).homogeneous
        worst["pose"] = max(
            worst["pose"],
            np.abs(batch.pose[i] - direct).max(),
            np.abs(batch.pose[i] - ref.pose).max(),
        )
        for field in ("J_x", "J_L", "J_w"):
            worst["J"] = max(
                worst["J"], np.abs(getattr(batch, field)[i] - getattr(ref, field)).max()
            )
        eps = 1e-6
        columns = []
        for k in range(chain.dof):
            step = np.zeros(chain.dof)
            step[k] = eps
            plus = relative_placement(model, data, chain, q + step, tip, base, tip_type)
            minus = relative_placement(model, data, chain, q - step, tip, base, tip_type)
            columns.append((plus.translation - minus.translation) / (2 * eps))
        worst["fd"] = max(worst["fd"], np.abs(np.array(columns).T - batch.J_x[i]).max())
    assert worst["pose"] <= 1e-12, worst
    assert worst["J"] <= 1e-11, worst
    assert worst["fd"] <= 1e-8, worst
    return chain


@pytest.mark.parametrize("kind", sorted(JOINT_MODELS))
def test_each_joint_type_along_and_against_the_tree(kind):
    model = model_with(["run", kind, "rx", kind, "pz"])
    check_against_pinocchio(model, "tip")  # root -> tip
    check_against_pinocchio(model, "body0", "tip")  # against the tree
    check_against_pinocchio(model, "side_tip", "tip")  # up, then down another branch


def test_every_type_in_one_chain():
    model = model_with(sorted(JOINT_MODELS))
    chain = check_against_pinocchio(model, "tip", count=25)
    assert "sph11:0" in chain.joint_names and "sph11:2" in chain.joint_names
    assert "comp0:4" in chain.joint_names  # RX + spherical (3) + PY inside the composite
    assert chain.dof == sum(model.joints[j].nv for j in range(1, model.njoints - 1))


def test_joint_names_and_kinds_of_compound_joints():
    model = model_with(["sph", "planar", "hz", "uni"])
    path = chain_path(model, "tip")
    assert [s.name for s in path.screws] == [
        "sph0:0",
        "sph0:1",
        "sph0:2",
        "planar1:0",
        "planar1:1",
        "planar1:2",
        "hz2",
        "uni3:0",
        "uni3:1",
    ]
    kinds = [s.kind for s in path.screws]
    assert (
        kinds
        == ["revolute"] * 3 + ["prismatic", "prismatic", "revolute", "helical"] + ["revolute"] * 2
    )
    reverse = chain_path(model, "body0", "tip")
    assert [s.name for s in reverse.screws][:3] == ["uni3:1", "uni3:0", "hz2"]


def test_configuration_mapping_round_trips():
    model = model_with(["sph", "planar", "ruby", "comp", "hun"])
    chain = SerialChain.from_pinocchio(model, "tip")
    for q in samples(chain, 20):
        q_pin = chain.to_pinocchio_q(q)
        sph = model.joints[1]
        quat = q_pin[sph.idx_q : sph.idx_q + 4]
        assert abs(np.linalg.norm(quat) - 1.0) < 1e-15
        np.testing.assert_allclose(chain.from_pinocchio_q(q_pin), q, atol=1e-12)
        np.testing.assert_allclose(pin.normalize(model, q_pin), q_pin, rtol=0, atol=1e-14)


def test_euler_quaternion_conversions_against_pinocchio_rotations():
    for a, b, c in RNG.uniform(-1.5, 1.5, size=(50, 3)):
        quat = euler_xyz_to_quaternion(np.array([a, b, c]))
        rotation = pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix()
        expected = pin.utils.rotate("x", a) @ pin.utils.rotate("y", b) @ pin.utils.rotate("z", c)
        np.testing.assert_allclose(rotation, expected, atol=1e-15)
        np.testing.assert_allclose(quaternion_to_euler_xyz(quat), [a, b, c], atol=1e-12)
    # gimbal lock: b = π/2 keeps a rotation that reproduces the quaternion
    locked = quaternion_to_euler_xyz(euler_xyz_to_quaternion(np.array([0.3, np.pi / 2, 0.4])))
    again = euler_xyz_to_quaternion(locked)
    reference = euler_xyz_to_quaternion(np.array([0.3, np.pi / 2, 0.4]))
    assert min(np.abs(again - reference).max(), np.abs(again + reference).max()) < 1e-7


@pytest.mark.parametrize("kind", ["sph", "planar", "comp", "uni", "zyx", "trans"])
def test_velocity_basis_is_pinocchio_difference(kind):
    """E (chain rates -> Pinocchio velocity) against d/dε pin.difference(q, q(ε))."""
    model = model_with([kind])
    chain = SerialChain.from_pinocchio(model, "tip")
    mapping = chain.pinocchio_map
    for q in samples(chain, 10):
        basis = mapping.velocity_basis(q)
        eps = 1e-7
        for k in range(chain.dof):
            step = np.zeros(chain.dof)
            step[k] = eps
            v = pin.difference(
                model, chain.to_pinocchio_q(q - step), chain.to_pinocchio_q(q + step)
            )
            np.testing.assert_allclose(
                basis[:, k], (v / (2 * eps))[list(mapping.columns)], atol=1e-7
            )


def test_helical_kernel_is_the_library_screw_motor():
    line = np.r_[np.array([0.6, 0.0, 0.8]), np.cross([0.1, -0.2, 0.3], [0.6, 0.0, 0.8])]
    home = placement([0.1, 0.2, 0.3], [0.3, 0.2, 0.1]).homogeneous
    for pitch in (0.0, 0.05, -0.3):
        chain = SerialChain([line], ["helical"], home, joint_names=["h"], pitch=[pitch])
        for q in (-2.0, 0.3, 1.7):
            expected = motor_to_matrix(screw_motor(line, q, pitch)) @ home
            np.testing.assert_allclose(chain.pose(np.array([q])), expected, atol=1e-15)
            mv = chain.multivector_kinematics(np.array([q]))
            np.testing.assert_allclose(mv.pose, expected, atol=1e-15)
            np.testing.assert_allclose(chain.kinematics(np.array([q])).J_x, mv.J_x, atol=1e-15)


def test_helical_chain_batch_and_single_agree():
    model = model_with(["hx", "hun", "run", "hz"])
    chain = SerialChain.from_pinocchio(model, "tip")
    q = samples(chain, 30)
    batch = chain.kinematics(q)
    for i in range(q.shape[0]):
        single = chain.kinematics(q[i])
        np.testing.assert_array_equal(single.pose, batch.pose[i])
        np.testing.assert_allclose(chain.pose(q[i]), single.pose, atol=1e-15)
    lines = chain.joint_lines(q[0])
    np.testing.assert_allclose(lines[0, 3:] @ lines[0, :3], 0.05, atol=1e-14)  # pitch n·m'


MIMIC_URDF = """<?xml version="1.0"?>
<robot name="mim">
<link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
<link name="e"/><link name="tip"/>
<joint name="lead" type="revolute"><parent link="base"/><child link="a"/>
 <origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/><axis xyz="0.3 -0.5 0.81"/>
 <limit lower="-1.5" upper="1.2" effort="1" velocity="1"/></joint>
<joint name="mid" type="prismatic"><parent link="a"/><child link="b"/>
 <origin xyz="0.1 0.05 0.3" rpy="0.3 -0.2 0.1"/><axis xyz="0 1 0"/>
 <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
<joint name="fol" type="revolute"><parent link="b"/><child link="c"/>
 <origin xyz="0 0.2 0.1" rpy="0 0.4 0"/><axis xyz="0.2 0.7 -0.3"/>
 <limit lower="-5" upper="5" effort="1" velocity="1.5"/>
 <mimic joint="lead" multiplier="-2.5" offset="0.3"/></joint>
<joint name="pfol" type="prismatic"><parent link="c"/><child link="d"/>
 <origin xyz="0.1 0 0.2" rpy="0.1 0 0.2"/><axis xyz="1 0 0"/>
 <limit lower="-1" upper="1" effort="1" velocity="2"/>
 <mimic joint="mid" multiplier="0.7" offset="-0.1"/></joint>
<joint name="last" type="continuous"><parent link="d"/><child link="e"/>
 <origin xyz="0 0.1 0" rpy="0.2 0 0"/><axis xyz="0 0 1"/></joint>
<joint name="f" type="fixed"><parent link="e"/><child link="tip"/>
 <origin xyz="0.05 0.1 0.12" rpy="0 0.1 0"/></joint>
</robot>
"""


@pytest.fixture
def mimic_model(tmp_path):
    path = tmp_path / "mimic.urdf"
    path.write_text(MIMIC_URDF)
    model, _ = load_urdf(path)
    assert model.nq == 4 and [model.names[int(j)] for j in model.mimicking_joints] == [
        "fol",
        "pfol",
    ]
    return model


@pytest.mark.parametrize(
    ("base", "tip", "names"),
    [
        (None, "tip", ("lead", "mid", "last")),
        ("tip", "base", ("last", "mid", "lead")),  # against the tree
        ("b", "tip", ("lead", "mid", "last")),  # both leaders off the path: their coordinates
        ("a", "tip", ("mid", "lead", "last")),
    ],
)
def test_mimic_chains_equal_pinocchio_mimic_model(mimic_model, base, tip, names):
    chain = check_against_pinocchio(mimic_model, tip, base)
    assert isinstance(chain, CoupledChain) and chain.joint_names == names
    # one coordinate for leader and follower: the follower's q is scaling · q_leader + offset
    q = samples(chain, 1)[0]
    data = mimic_model.createData()
    pin.forwardKinematics(mimic_model, data, chain.to_pinocchio_q(q))
    lead = q[list(names).index("lead")]
    fol = mimic_model.getJointId("fol")
    parent = data.oMi[mimic_model.parents[fol]] * mimic_model.jointPlacements[fol]
    relative = parent.inverse() * data.oMi[fol]
    # the rotation by θ = -2.5 lead + 0.3 about the joint's axis, by its cos θ and |sin θ| (from
    # the trace and the skew part; log3's angle loses digits near π)
    rot, theta = relative.rotation, -2.5 * lead + 0.3
    skew = np.array([rot[2, 1] - rot[1, 2], rot[0, 2] - rot[2, 0], rot[1, 0] - rot[0, 1]])
    assert abs((np.trace(rot) - 1.0) / 2.0 - np.cos(theta)) < 1e-12
    assert abs(np.linalg.norm(skew) / 2.0 - abs(np.sin(theta))) < 1e-12


def test_mimic_jacobian_column_is_the_sum(mimic_model):
    chain = SerialChain.from_pinocchio(mimic_model, "tip")
    q = samples(chain, 1)[0]
    screws = chain.screws.kinematics(chain.screw_q(q))
    lead = chain.screws.joint_names.index("lead")
    fol = chain.screws.joint_names.index("fol")
    expected = screws.J_x[:, lead] - 2.5 * screws.J_x[:, fol]
    np.testing.assert_allclose(chain.kinematics(q).J_x[:, 0], expected, atol=1e-15)
    out = chain.kinematics(q)
    assert chain.kinematics(q + 0.1, out=out) is out
    np.testing.assert_allclose(out.pose, chain.pose(q + 0.1), atol=1e-15)


def test_ignoring_mimic_gives_independent_joints(tmp_path):
    path = tmp_path / "mimic.urdf"
    path.write_text(MIMIC_URDF)
    model, _ = load_urdf(path, mimic=False)
    chain = check_against_pinocchio(model, "tip", count=10)
    assert chain.joint_names == ("lead", "mid", "fol", "pfol", "last")


EXTENSION_URDF = """<?xml version="1.0"?>
<robot name="ext" xmlns:drake="http://drake.mit.edu">
<link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
<link name="tip"/>
<joint name="ball" type="ball"><parent link="base"/><child link="a"/>
 <origin xyz="0.1 0.05 0.3" rpy="0.3 -0.2 0.1"/></joint>
<joint name="scr" type="screw"><parent link="a"/><child link="b"/>
 <origin xyz="0 0.2 0.1" rpy="0 0.4 0"/><axis xyz="0 0 2"/>
 <drake:screw_thread_pitch value="0.05"/>
 <limit lower="-2" upper="2" effort="1" velocity="1.5"/></joint>
<joint name="uni" type="universal"><parent link="b"/><child link="c"/>
 <origin xyz="0.1 0 0.2" rpy="0.1 0 0.2"/>
 <limit lower="-1" upper="1" effort="1" velocity="2"/></joint>
<joint name="hel" type="helical"><parent link="c"/><child link="d"/>
 <origin xyz="0.1 0.1 0.1"/><axis xyz="0.6 0 0.8"/>
 <drake:screw_thread_pitch value="-0.1"/></joint>
<joint name="f" type="fixed"><parent link="d"/><child link="tip"/>
 <origin xyz="0.05 0.1 0.12"/></joint>
</robot>
"""


def test_urdf_extension_joint_types(tmp_path):
    path = tmp_path / "ext.urdf"
    path.write_text(EXTENSION_URDF)
    model, rewritten = load_urdf(path)
    kinds = {model.names[j]: model.joints[j].shortname() for j in range(1, model.njoints)}
    assert kinds == {
        "ball": "JointModelSpherical",
        "scr": "JointModelHZ",
        "uni": "JointModelUniversal",
        "hel": "JointModelHelicalUnaligned",
    }
    assert rewritten is not None and "ball" in rewritten
    screw = model.joints[model.getJointId("scr")].extract()
    assert abs(screw.pitch - 0.05 / (2 * np.pi)) < 1e-15  # Drake: metres per revolution
    scr = model.joints[model.getJointId("scr")]
    assert model.upperPositionLimit[scr.idx_q] == 2.0 and model.velocityLimit[scr.idx_v] == 1.5
    assert [f.name for f in model.frames].count("tip") == 1
    check_against_pinocchio(model, "tip")
    check_against_pinocchio(model, "base", "tip")


def test_urdf_errors(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text(EXTENSION_URDF.replace('<drake:screw_thread_pitch value="0.05"/>', ""))
    with pytest.raises(ModelLoadError, match="screw_thread_pitch"):
        load_urdf(bad)
    with pytest.raises(ModelLoadError, match="not well-formed"):
        bad.write_text("<robot><link></robot>")
        load_urdf(bad)
    with pytest.raises(ModelLoadError, match="cannot read"):
        load_urdf(tmp_path / "missing.urdf")


def test_free_flyer_root_says_what_to_do(mimic_model, tmp_path):
    path = tmp_path / "mimic.urdf"
    path.write_text(MIMIC_URDF)
    model, _ = load_urdf(path, free_flyer=True)
    with pytest.raises(FreeFlyerRootError) as info:
        SerialChain.from_pinocchio(model, "tip")
    assert info.value.root_body == "base"
    assert "use base = 'base' (the root body) or lock the root joint" in str(info.value)
    assert isinstance(info.value, UnsupportedJointError)
    check_against_pinocchio(model, "tip", "base", count=10)  # the documented path


def test_duplicate_frame_names_need_a_type(mimic_model):
    model = mimic_model
    joint = model.getJointId("last")
    model.addFrame(pin.Frame("tip", joint, 0, placement([0.0, 0.0, 0.3]), pin.FrameType.OP_FRAME))
    with pytest.raises(FrameNotFoundError) as info:
        SerialChain.from_pinocchio(model, "tip")
    assert info.value.candidates == [("tip", "body"), ("tip", "op")]
    assert "ambiguous" in str(info.value) and "type" in str(info.value)
    with pytest.raises(FrameNotFoundError):
        PinocchioKinematics(model, "tip")
    op = check_against_pinocchio(model, "tip", tip_type="op", count=5)
    body = SerialChain.from_pinocchio(model, "tip", tip_type="body")
    assert abs(op.pose(np.zeros(3))[2, 3] - body.pose(np.zeros(3))[2, 3]) > 0.0
    with pytest.raises(FrameNotFoundError, match="of type 'joint'"):
        SerialChain.from_pinocchio(model, "tip", tip_type="joint")


def test_ellipsoid_joint_is_refused_with_advice():
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelEllipsoid(0.1, 0.2, 0.3), pin.SE3.Identity(), "ell")
    model.addFrame(pin.Frame("tip", j, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    with pytest.raises(UnsupportedJointError, match="lock the joint"):
        SerialChain.from_pinocchio(model, "tip")
