"""A study on a robot that is not shipped: a random serial URDF (unaligned revolute, prismatic,
continuous, screw/helical and ball/spherical joints) written here, named by a ``[robot]`` table
with ``urdf = "..."`` relative to the study file. Every method runs; the CGA and Pinocchio
controllers give the same joint trajectory (≤ 1e-9 rad), every case's pose agrees with
Pinocchio along the run, and the case records say where each limit came from."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cgactl.studies.cases import run_case
from cgactl.studies.methods import METHODS
from cgactl.studies.spec import expand_cases, load_study

JOINT_KINDS = ("revolute", "prismatic", "continuous", "screw", "ball", "revolute", "continuous")


def random_urdf(seed: int) -> str:
    """A serial chain base -> l0 -> ... -> tool with the kinds above, unaligned axes."""
    rng = np.random.default_rng(seed)
    parts = [
        '<?xml version="1.0"?>',
        '<robot name="random_arm" xmlns:drake="http://drake.mit.edu">',
    ]
    links = ["base", *(f"l{k}" for k in range(len(JOINT_KINDS))), "tool"]
    for link in links:
        parts.append(
            f'<link name="{link}"><inertial><mass value="1"/><inertia ixx="0.01" '
            'ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>'
        )
    for k, kind in enumerate(JOINT_KINDS):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        xyz = " ".join(f"{v:.4f}" for v in rng.uniform([-0.05, -0.05, 0.12], [0.05, 0.05, 0.2]))
        rpy = " ".join(f"{v:.4f}" for v in rng.uniform(-0.6, 0.6, 3))
        body = (
            f'<parent link="{links[k]}"/><child link="{links[k + 1]}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/>'
        )
        if kind != "ball":
            body += f'<axis xyz="{axis[0]:.5f} {axis[1]:.5f} {axis[2]:.5f}"/>'
        if kind in ("revolute", "screw"):
            body += '<limit lower="-2.5" upper="2.5" effort="10" velocity="3"/>'
        if kind == "prismatic":
            body += '<limit lower="-0.3" upper="0.3" effort="10" velocity="0.5"/>'
        if kind == "screw":
            body += '<drake:screw_thread_pitch value="0.06"/>'
        parts.append(f'<joint name="j{k}_{kind}" type="{kind}">{body}</joint>')
    parts.append(
        '<joint name="flange" type="fixed"><parent link="l6"/><child link="tool"/>'
        '<origin xyz="0 0 0.08" rpy="0 0 0"/></joint>'
    )
    parts.append("</robot>")
    return "\n".join(parts)


STUDY = """
name = "random_arm_circle"
conventions = "zero-order hold at dt; step k sees the reference at t_k; feed-forward inside the law"
dt = 0.002
duration = 2.0
transient = 1.0
store_every = 5
metrics = ["position_rms", "position_max_ss", "peak_qdot", "pose_discrepancy_max"]

[robot]
urdf = "models/random_arm.urdf"

[robot.chains.arm]
tip = "tool"
q_nominal = [0.3, 0.05, -0.4, 0.2, 0.3, -0.2, 0.25, 0.6, 0.4]
[robot.chains.arm.velocity_limit]  # the URDF gives none for the ball and continuous joints
"j4_ball:0" = 2.0
"j4_ball:1" = 2.0
"j4_ball:2" = 2.0
j2_continuous = 3.0
j6_continuous = 3.0

[reference]
type = "circle"
centre = "tip"
radius = 0.04
omega = 2.0
plane = "xy"
direction = "tip"

[[methods]]
name = "cga"
kind = "cga"
k1 = 4.0
k2 = 4.0

[[methods]]
name = "pinocchio"
kind = "pinocchio"
k1 = 4.0
k2 = 4.0

[[methods]]
name = "qp"
kind = "qp"
k1 = 4.0
k2 = 4.0
"""


@pytest.fixture(scope="module")
def study_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("user_robot")
    (root / "models").mkdir()
    (root / "models" / "random_arm.urdf").write_text(random_urdf(seed=3))
    path = root / "random_arm_circle.toml"
    path.write_text(STUDY)
    return path


@pytest.mark.slow
def test_every_method_runs_and_cga_equals_pinocchio(study_file: Path) -> None:
    study = load_study(study_file)
    assert study.robot == "random_arm"
    cases = {c.method.kind: c for c in expand_cases(study)}
    assert set(cases) == set(METHODS.names()) >= {"cga", "pinocchio", "qp"}
    results = {kind: run_case(case, lambda fraction: None) for kind, case in cases.items()}
    joints = results["cga"].info["provenance"]["arm"]
    names = [row["joint"] for row in joints]
    assert names == [
        "j0_revolute",
        "j1_prismatic",
        "j2_continuous",
        "j3_screw",
        "j4_ball:0",
        "j4_ball:1",
        "j4_ball:2",
        "j5_revolute",
        "j6_continuous",
    ]
    q = {kind: r.arrays["arm.q"] for kind, r in results.items()}
    difference = float(np.abs(q["cga"] - q["pinocchio"]).max())
    print(
        f"\nmax |q_cga - q_pinocchio| = {difference:.2e} rad over {q['cga'].shape[0]} samples; "
        + ", ".join(
            f"{k}: position_max_ss {r.metrics['position_max_ss']:.2e} m, decay rate "
            f"{r.metrics['decay_rate']:.3f}/s"
            for k, r in results.items()
        )
    )
    assert difference <= 1e-9
    assert np.abs(q["qp"] - q["cga"]).max() < 0.05  # the QP solves the same task
    for result in results.values():
        assert result.metrics["position_max_ss"] < 2e-3  # tracked [m]
    assert results["cga"].metrics["pose_discrepancy_max"] <= 1e-12
    # provenance: URDF limits, the study's robot table, unbounded coordinates
    by_name = {row["joint"]: row for row in joints}
    assert by_name["j0_revolute"]["upper"] == 2.5
    assert "random_arm.urdf" in by_name["j0_revolute"]["upper_source"]
    assert by_name["j4_ball:1"]["velocity_limit"] == 2.0
    assert "robot.chains.arm.velocity_limit" in by_name["j4_ball:1"]["velocity_limit_source"]
    assert (
        math.isinf(by_name["j4_ball:0"]["upper"])
        and "unbounded" in by_name["j4_ball:0"]["upper_source"]
    )
    assert "robot.chains.arm.q_nominal" in by_name["j1_prismatic"]["q_nominal_source"]
