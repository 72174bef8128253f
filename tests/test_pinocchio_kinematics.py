"""Tests of baselines.pinocchio_kinematics against Pinocchio's own placements differentiated by
central finite differences (no CGA involved), for root and non-root base frames."""

from __future__ import annotations

import example_robot_data as erd
import numpy as np
import pinocchio as pin
import pytest

from cgactl.baselines.pinocchio_kinematics import PinocchioKinematics
from cgactl.errors import DegenerateGeometryError, InvalidInputError, NonFiniteError, ShapeError

EPS = 1e-6


@pytest.fixture(scope="module")
def ur5():
    return erd.load("ur5").model


@pytest.fixture(scope="module")
def talos():
    urdf = erd.load("talos_legs").urdf
    return pin.buildModelFromUrdf(urdf)  # fixed base at the pelvis, no free-flyer


def relative_placement(model, q_pin, tip, base):
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_pin)
    b = 0 if base is None else model.getFrameId(base)
    return (data.oMf[b].inverse() * data.oMf[model.getFrameId(tip)]).homogeneous


def check_against_finite_differences(model, tip, base, ee_point=None, ee_line=None):
    provider = PinocchioKinematics(model, tip, base, ee_point=ee_point, ee_line=ee_line)
    rng = np.random.default_rng(3)
    for q in rng.uniform(-2.0, 2.0, size=(20, provider.dof)):
        kin = provider.kinematics(q)
        np.testing.assert_allclose(
            kin.pose, relative_placement(model, provider.map.to_pinocchio(q), tip, base), atol=1e-14
        )
        for j in range(provider.dof):
            step = np.zeros(provider.dof)
            step[j] = EPS
            plus, minus = provider.kinematics(q + step), provider.kinematics(q - step)
            np.testing.assert_allclose(
                kin.J_x[:, j], (plus.position - minus.position) / (2 * EPS), atol=1e-7
            )
            np.testing.assert_allclose(
                kin.J_L[:, j], (plus.line - minus.line) / (2 * EPS), atol=1e-7
            )
            r_dot = (plus.pose[:3, :3] - minus.pose[:3, :3]) / (2 * EPS)
            w_hat = r_dot @ kin.pose[:3, :3].T
            np.testing.assert_allclose(
                kin.J_w[:, j], [w_hat[2, 1], w_hat[0, 2], w_hat[1, 0]], atol=1e-7
            )
    return provider


def test_root_base_matches_finite_differences_and_lwa_jacobian(ur5):
    provider = check_against_finite_differences(ur5, "tool0", None)
    q = np.linspace(-1, 1, 6)
    data = ur5.createData()
    pin.computeJointJacobians(ur5, data, provider.map.to_pinocchio(q))
    pin.updateFramePlacements(ur5, data)
    J = pin.getFrameJacobian(ur5, data, ur5.getFrameId("tool0"), pin.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(provider.kinematics(q).J_x, J[:3], atol=1e-15)


def test_non_root_base_within_the_tree(ur5):
    check_against_finite_differences(ur5, "tool0", "shoulder_link")


def test_chain_against_the_tree(talos):
    provider = check_against_finite_differences(talos, "base_link", "left_sole_link")
    assert provider.joint_names[0] == "leg_left_6_joint"
    check_against_finite_differences(talos, "base_link", "right_sole_link")


def test_custom_point_and_line(ur5):
    n = np.array([0.0, 0.6, 0.8])
    line = np.r_[n, np.cross([0.1, 0.0, 0.05], n)]
    provider = check_against_finite_differences(
        ur5, "tool0", "base_link", ee_point=[0.02, 0.03, 0.1], ee_line=line
    )
    kin = provider.kinematics(np.zeros(provider.dof))
    np.testing.assert_allclose(kin.line[:3], kin.pose[:3, :3] @ n, atol=1e-15)


def test_bad_input(ur5):
    provider = PinocchioKinematics(ur5, "tool0")
    with pytest.raises(ShapeError):
        provider.kinematics(np.zeros(5))
    with pytest.raises(NonFiniteError):
        provider.kinematics(np.array([0, 0, np.nan, 0, 0, 0.0]))


@pytest.mark.parametrize(
    ("options", "error", "message"),
    [
        ({"ee_point": [np.nan, 0.0, 0.0]}, NonFiniteError, "ee_point"),
        ({"ee_point": [0.0, 0.0]}, ShapeError, "ee_point"),
        ({"ee_point": ["a", "b", "c"]}, InvalidInputError, "ee_point"),
        ({"ee_line": np.zeros(6)}, DegenerateGeometryError, "norm 0"),
        ({"ee_line": [0.0, 0.0, 1.0, 0.0, 0.0, 1.0]}, DegenerateGeometryError, "n·m = 1"),
        ({"ee_line": [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]}, DegenerateGeometryError, "norm 2"),
    ],
)
def test_end_effector_validated_as_in_serial_chain(ur5, options, error, message):
    from cgactl.chain.serial_chain import SerialChain

    with pytest.raises(error, match=message):
        PinocchioKinematics(ur5, "tool0", **options)
    with pytest.raises(error, match=message):
        SerialChain.from_pinocchio(ur5, "tool0", **options)
