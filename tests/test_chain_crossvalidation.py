"""Cross-validation of SerialChain against Pinocchio on real robots: ur5, panda and the TALOS legs
from example-robot-data URDFs (fixed base, no free-flyer) and every chain of the robots/
registry, on 1000 random configurations within the joint limits; plus finite differences,
casadi autodiff of the CGA expressions, and planes, spheres and circles carried by the end
effector against the same geometry moved by Pinocchio's placement."""

from __future__ import annotations

import functools
from pathlib import Path

import casadi
import example_robot_data as erd
import numpy as np
import pinocchio as pin
import pytest

from cgactl import robots
from cgactl.baselines.pinocchio_kinematics import PinocchioKinematics
from cgactl.chain.serial_chain import SerialChain
from cgactl.conformal import einf, up
from cgactl.multivector import Multivector

SAMPLES = 1000


def erd_urdf(relative: str) -> str:
    """URDF path inside example-robot-data's share directory (found via the ur5 loader)."""
    share = Path(erd.load("ur5").urdf).resolve().parents[3]
    return str(share / relative)


@functools.cache
def erd_model(robot: str):
    paths = {
        "ur5": "robots/ur_description/urdf/ur5_robot.urdf",
        "panda": "robots/panda_description/urdf/panda.urdf",
        "talos": "robots/talos_data/robots/talos_reduced.urdf",
    }
    return pin.buildModelFromUrdf(erd_urdf(paths[robot]))


ERD_CASES = [
    ("ur5", "tool0", None),
    ("panda", "panda_hand", None),
    ("talos", "base_link", "left_sole_link"),
    ("talos", "base_link", "right_sole_link"),
]
REGISTRY_CASES = [
    (name, chain_name) for name in robots.names() for chain_name in robots.load(name).chains
]


@functools.cache
def case(kind: str, a: str, b: str, c: str | None):
    """(model, chain, reference, configurations) of an erd case or a registry chain."""
    if kind == "erd":
        model, tip, base = erd_model(a), b, c
        chain = SerialChain.from_pinocchio(model, tip, base)
        lower, upper = chain.lower, chain.upper
    else:
        entry = robots.load(a)
        spec = entry.chains[b]
        model, tip, base = entry.model, spec.tip_frame, spec.base_frame
        chain = SerialChain.from_pinocchio(model, tip, base)
        assert chain.joint_names == spec.joint_names
        lower, upper = spec.lower, spec.upper
    lo = np.where(np.isfinite(lower), lower, -np.pi)
    hi = np.where(np.isfinite(upper), upper, np.pi)
    q = np.random.default_rng(7).uniform(lo, hi, size=(SAMPLES, chain.dof))
    return model, tip, base, chain, PinocchioKinematics(model, tip, base), q


ALL_CASES = [("erd", *c) for c in ERD_CASES] + [
    ("registry", n, ch, None) for n, ch in REGISTRY_CASES
]
IDS = [f"{k}-{a}-{b}" for k, a, b, _ in ALL_CASES]


@pytest.mark.parametrize("spec", ALL_CASES, ids=IDS)
def test_pose_and_jacobians_match_pinocchio(spec):
    model, tip, base, chain, reference, q = case(*spec)
    kin = chain.kinematics(q)
    data = model.createData()
    tip_id = model.getFrameId(tip)
    err = dict.fromkeys(("position", "rotation", "J_x", "J_x_lwa", "J_L", "J_w"), 0.0)
    for i in range(SAMPLES):
        ref = reference.kinematics(q[i])
        err["position"] = max(err["position"], np.abs(kin.pose[i, :3, 3] - ref.pose[:3, 3]).max())
        err["rotation"] = max(err["rotation"], np.abs(kin.pose[i, :3, :3] - ref.pose[:3, :3]).max())
        for field in ("J_x", "J_L", "J_w"):
            err[field] = max(err[field], np.abs(getattr(kin, field)[i] - getattr(ref, field)).max())
        if base is None:  # straight from Pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian
            pin.computeJointJacobians(model, data, chain.to_pinocchio_q(q[i]))
            pin.updateFramePlacements(model, data)
            J = pin.getFrameJacobian(model, data, tip_id, pin.LOCAL_WORLD_ALIGNED)
            cols = [j.idx_v for j in chain.pinocchio_map.joints]
            err["J_x_lwa"] = max(err["J_x_lwa"], np.abs(kin.J_x[i] - J[:3, cols]).max())
    assert err["position"] <= 1e-12 and err["rotation"] <= 1e-12, err
    assert max(err["J_x"], err["J_x_lwa"], err["J_L"], err["J_w"]) <= 1e-11, err


@pytest.mark.parametrize("spec", ALL_CASES, ids=IDS)
def test_jacobians_match_central_finite_differences(spec):
    *_, chain, _, q = case(*spec)
    eps = 1e-6
    kin = chain.kinematics(q)
    for j in range(chain.dof):
        step = np.zeros(chain.dof)
        step[j] = eps
        plus, minus = chain.kinematics(q + step), chain.kinematics(q - step)
        fd_x = (plus.position - minus.position) / (2 * eps)
        fd_l = (plus.line - minus.line) / (2 * eps)
        assert np.abs(kin.J_x[:, :, j] - fd_x).max() <= 1e-6
        assert np.abs(kin.J_L[:, :, j] - fd_l).max() <= 1e-6


@pytest.mark.parametrize("spec", ALL_CASES, ids=IDS)
def test_casadi_autodiff_of_cga_expressions(spec):
    *_, chain, _, q = case(*spec)
    qs = casadi.SX.sym("q", chain.dof)
    point = casadi.vertcat(*chain.symbolic_point(qs))
    line = casadi.vertcat(*chain.symbolic_line(qs))
    f = casadi.Function("f", [qs], [casadi.jacobian(point, qs), casadi.jacobian(line, qs)])
    for qv in q[:10]:
        jx, jl = (np.array(v) for v in f(qv))
        kin = chain.kinematics(qv)
        assert np.abs(jx - kin.J_x).max() <= 1e-12
        assert np.abs(jl - kin.J_L).max() <= 1e-12


def sphere(center: np.ndarray, radius: float) -> Multivector:
    return up(center) - 0.5 * radius**2 * einf


def plane(normal: np.ndarray, distance: float) -> Multivector:
    return Multivector.vector(normal) + distance * einf


@pytest.mark.parametrize("spec", ALL_CASES, ids=IDS)
def test_carried_planes_spheres_circles_match_pinocchio_placement(spec):
    *_, chain, reference, q = case(*spec)
    c1, c2, r1, r2 = np.array([0.1, -0.05, 0.2]), np.array([0.15, 0.0, 0.1]), 0.3, 0.25
    normal, distance = np.array([2.0, -1.0, 2.0]) / 3.0, 0.4
    for qv in q[:10]:
        pose = reference.kinematics(qv).pose
        R, t = pose[:3, :3], pose[:3, 3]
        s1, s2 = sphere(R @ c1 + t, r1), sphere(R @ c2 + t, r2)
        expected = {
            "sphere": s1,
            "plane": plane(R @ normal, distance + (R @ normal) @ t),
            "circle": s1 ^ s2,
        }
        carried = {
            "sphere": chain.carry(sphere(c1, r1), qv),
            "plane": chain.carry(plane(normal, distance), qv),
            "circle": chain.carry(sphere(c1, r1) ^ sphere(c2, r2), qv),
        }
        for name, value in carried.items():
            scale = max(1.0, float(np.abs(expected[name].coefficients).max()))
            diff = np.abs(value.coefficients - expected[name].coefficients).max()
            assert diff <= 1e-12 * scale, (name, diff)
