"""Robots and tasks for the task tests: the paper arm, ur5, panda, a URDF written here with
unaligned revolute and prismatic joints and a model with helical and spherical joints, each as a
CGA chain and as Pinocchio kinematics, and one task of every type with targets placed around
the tool (moving at a small velocity)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from test_chain_from_pinocchio import JOINTS, urdf_text

from cgactl import robots
from cgactl.baselines.pinocchio_kinematics import PinocchioKinematics
from cgactl.chain.serial_chain import SerialChain
from cgactl.control.tasks import (
    AbovePlane,
    AxisInPlane,
    AxisOnLine,
    AxisTangentToSphere,
    AxisThroughPoint,
    DirectionTask,
    InsideSphere,
    LineTask,
    OutsideSphere,
    PointOnCircle,
    PointOnLine,
    PointOnPlane,
    PointOnSphere,
    PoseTask,
    PositionTask,
    PostureTask,
)

ROBOTS = ("paper_arm", "ur5", "panda", "synthetic", "screws")
VELOCITY = np.array([0.02, -0.03, 0.01])


@dataclass
class Robot:
    name: str
    chain: SerialChain
    pinocchio: PinocchioKinematics
    q: np.ndarray  # a few configurations, (k, dof)


def robot(name: str, tmp_dir: Any = None) -> Robot:
    """The CGA chain, the Pinocchio provider and 3 configurations around the nominal one."""
    rng = np.random.default_rng(7)
    if name == "screws":  # helical, unaligned, spherical (three screws) and prismatic joints
        from test_chain_joint_types import model_with

        model = model_with(["hx", "run", "hun", "sph", "pun"])
        chain = SerialChain.from_pinocchio(model, "tip")
        provider = PinocchioKinematics(model, "tip")
        q0 = np.linspace(-0.4, 0.5, chain.dof)
    elif name == "synthetic":
        path = tmp_dir / "synthetic.urdf"
        path.write_text(urdf_text(JOINTS))
        model = pin.buildModelFromUrdf(str(path))
        chain = SerialChain.from_pinocchio(model, "tip")
        provider = PinocchioKinematics(model, "tip")
        q0 = np.array([0.3, -0.4, 0.2, -0.1, 0.5, 0.7])
    else:
        entry = robots.load(name)
        spec = entry.chain("arm")
        chain, provider = entry.cga_chain("arm"), entry.pinocchio_kinematics("arm")
        q0 = np.array(spec.q_nominal) + (0.3 if name == "paper_arm" else 0.0)
    q = q0 + 0.15 * rng.standard_normal((3, q0.size))
    return Robot(name, chain, provider, q)


def every_task(chain: SerialChain, q: np.ndarray, moving: bool = True) -> list[Any]:
    """One task of every type, targets a few cm to dm from the tool at q (moving at VELOCITY)."""
    kin = chain.kinematics(q)
    x, n = kin.position, kin.direction
    side = np.cross(n, [0.3, 0.5, 0.8])
    side /= np.linalg.norm(side)
    v = VELOCITY if moving else None
    return [
        PositionTask(name="position"),
        PositionTask(x + 0.03 * side, velocity=v, name="position_point"),
        DirectionTask(name="direction"),
        DirectionTask(n + 0.2 * side, name="direction_fixed"),
        LineTask(name="line"),
        PostureTask(q - 0.1, name="posture"),
        PoseTask(name="pose", rotation=_turned(kin.pose[:3, :3], side, 0.3)),
        PoseTask(
            x - 0.02 * side,
            name="pose_point",
            velocity=v,
            rotation=_turned(kin.pose[:3, :3], n, 2.9),
        ),  # beyond π/2: w < 0 branch
        PointOnPlane(normal=n + 0.3 * side, offset=float(x @ n) + 0.04, velocity=v),
        PointOnSphere(centre=x + 0.2 * side, radius=0.15, velocity=v),
        PointOnLine(point=x + 0.05 * n, direction=side + 0.2 * n, velocity=v),
        PointOnCircle(centre=x + 0.1 * side, normal=n + 0.2 * side, radius=0.08, velocity=v),
        AxisThroughPoint(x + 0.3 * n + 0.04 * side, velocity=v),
        AxisOnLine(point=x + 0.03 * side, direction=n + 0.1 * side, velocity=v),
        AxisInPlane(normal=side + 0.1 * n, offset=float(side @ x) + 0.02, velocity=v),
        AxisTangentToSphere(centre=x + 0.3 * n + 0.08 * side, radius=0.05, velocity=v),
        InsideSphere(centre=x + 0.1 * side, radius=0.5, velocity=v),
        OutsideSphere(centre=x + 0.25 * side, radius=0.1, velocity=v),
        AbovePlane(normal=n, offset=float(n @ x) - 0.05, velocity=v),
    ]


def _turned(rotation: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """``rotation`` turned by ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return (np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K) @ rotation
