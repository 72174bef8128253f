"""Robot tables (``robots/*.toml`` and a study's ``[robot]``): the same code builds both, every
bad input is a StudySpecError naming the file, the key and the valid choices, and a case's
fingerprint follows the URDF's contents."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cgactl import robots
from cgactl.robots.build import build_robot
from cgactl.robots.errors import RobotSpecError
from cgactl.robots.registry import ROBOTS_DIR, URDF_DIR
from cgactl.robots.spec import read_robot_file
from cgactl.studies.errors import StudySpecError
from cgactl.studies.spec import expand_cases, load_study

HEAD = """name = "user_robot"
conventions = "zero-order hold"
duration = 0.01
"""
TAIL = """
[reference]
type = "setpoint"
position = "tip"
direction = "tip"

[[methods]]
name = "cga"
kind = "cga"
"""

DUPLICATE_URDF = """<?xml version="1.0"?>
<robot name="dup"><link name="base"/><link name="arm"/><link name="hand"/>
<joint name="hand" type="revolute"><parent link="base"/><child link="arm"/>
 <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="2"/></joint>
<joint name="wrist" type="revolute"><parent link="arm"/><child link="hand"/>
 <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="2"/>
</joint></robot>
"""


def study(tmp_path: Path, robot: str, urdf: str | None = DUPLICATE_URDF) -> Path:
    if urdf is not None:
        (tmp_path / "dup.urdf").write_text(urdf)
    path = tmp_path / "study.toml"
    path.write_text(HEAD + robot + TAIL)
    return path


def spec_error(path: Path) -> StudySpecError:
    with pytest.raises(StudySpecError) as info:
        load_study(path)
    assert info.value.file == str(path)
    return info.value


def test_user_urdf_study_loads_with_its_chain(tmp_path):
    path = study(tmp_path, '[robot]\nurdf = "dup.urdf"\n[robot.chains.arm]\ntip = "wrist"\n')
    loaded = load_study(path)
    assert loaded.robot == "dup" and loaded.robot_spec.urdf == str(tmp_path / "dup.urdf")
    entry = robots.registry.load_spec(loaded.robot_spec)
    assert entry.chain("arm").joint_names == ("hand", "wrist")
    assert entry.chain("arm").sources["velocity_limit"] == ("dup.urdf (velocity limit)",) * 2


@pytest.mark.parametrize(
    ("robot", "urdf", "key", "reason", "choice"),
    [
        (
            '[robot]\nurdf = "missing.urdf"\n[robot.chains.a]\ntip = "t"\n',
            DUPLICATE_URDF,
            "robot.urdf",
            "no such file",
            "dup.urdf",
        ),
        (
            '[robot]\nurdf = "dup.urdf"\n[robot.chains.a]\ntip = "t"\n',
            "<robot><link></robot>",
            "robot.urdf",
            "not well-formed XML",
            None,
        ),
        (
            '[robot]\nurdf = "dup.urdf"\n[robot.chains.a]\ntip = "t"\n',
            '<robot name="x"><joint name="j" type="revolute"/></robot>',
            "robot.urdf",
            "Pinocchio cannot build a model",
            None,
        ),
        (
            '[robot]\nurdf = "dup.urdf"\n[robot.chains.arm]\ntip = "tool0"\n',
            DUPLICATE_URDF,
            "robot.chains.arm.tip",
            "'tool0' is not in the model",
            "wrist",
        ),
        (
            '[robot]\nurdf = "dup.urdf"\n[robot.chains.arm]\ntip = "hand"\n',
            DUPLICATE_URDF,
            "robot.chains.arm.tip",
            "names several frames; give its type",
            "{ name = 'hand', type = 'body' }",
        ),
        (
            '[robot]\nurdf = "dup.urdf"\nlocked_joints = ["elbow"]\n[robot.chains.arm]\n'
            'tip = "arm"\n',
            DUPLICATE_URDF,
            "robot.locked_joints.elbow",
            "no joint 'elbow'",
            "wrist",
        ),
        (
            '[robot]\nurdf = "dup.urdf"\n[robot.chains.arm]\ntip = "base"\n',
            DUPLICATE_URDF,
            "robot.chains.arm",
            "no joint between",
            "hand",
        ),
        (
            '[robot]\nurdf = "dup.urdf"\n[robot.chains.arm]\ntip = "wrist"\nq_nominal = [0.1]\n',
            DUPLICATE_URDF,
            "robot.chains.arm.q_nominal",
            "needs 2 values",
            None,
        ),
        (
            '[robot]\nurdf = "dup.urdf"\n[robot.chains.arm]\ntip = "wrist"\n'
            "velocity_limit = { elbow = 1.0 }\n",
            DUPLICATE_URDF,
            "robot.chains.arm.velocity_limit.elbow",
            "not a coordinate",
            "hand",
        ),
        (
            '[robot]\nexample_robot_data = "ur55"\n[robot.chains.a]\ntip = "tool0"\n',
            None,
            "robot.example_robot_data",
            "unknown value",
            "ur5",
        ),
        (
            '[robot]\nexample_robot_data = "solo12"\n[robot.chains.leg]\ntip = "FL_FOOT"\n',
            None,
            "robot.chains.leg",
            "use base = 'base_link'",
            None,
        ),
        (
            '[robot]\nexample_robot_data = "panda"\nposture = "stretched"\n[robot.chains.a]\n'
            'tip = "panda_hand"\n',
            None,
            "robot.posture",
            "no reference configuration",
            "default",
        ),
        (
            '[robot]\nurdf = "dup.urdf"\nexample_robot_data = "ur5"\n[robot.chains.a]\ntip = "x"\n',
            DUPLICATE_URDF,
            "robot",
            "exactly one model",
            None,
        ),
        ('[robot]\nurdf = "dup.urdf"\n', DUPLICATE_URDF, "robot.chains", "at least one", None),
        (
            '[robot]\nurdf = "dup.urdf"\ncolour = "red"\n[robot.chains.a]\ntip = "x"\n',
            DUPLICATE_URDF,
            "robot.colour",
            "unknown key",
            "locked_joints",
        ),
        ('robot = "ur6"\n', None, "robot", "unknown value 'ur6'", "ur5"),
        ('robot = "nowhere.toml"\n', None, "robot", "no robot file", None),
    ],
)
def test_bad_robot_tables_name_file_key_and_choices(tmp_path, robot, urdf, key, reason, choice):
    error = spec_error(study(tmp_path, robot, urdf))
    assert error.key == key, error
    assert reason in error.reason, error
    if choice is not None:
        assert error.choices is not None and choice in error.choices, error
    assert str(tmp_path / "study.toml") in str(error)


def test_typed_frames_pick_one_of_a_shared_name(tmp_path):
    table = (
        '[robot]\nurdf = "dup.urdf"\n[robot.chains.arm]\ntip = { name = "hand", type = "body" }\n'
    )
    loaded = load_study(study(tmp_path, table))
    entry = robots.registry.load_spec(loaded.robot_spec)
    spec = entry.chain("arm")
    assert (spec.tip_frame, spec.tip_type, spec.joint_names) == ("hand", "body", ("hand", "wrist"))
    chain = entry.cga_chain("arm")
    np.testing.assert_allclose(chain.pose(np.zeros(2))[:3, 3], [0.0, 0.0, 0.3], atol=1e-15)
    joint_frame = table.replace('"body"', '"joint"')
    spec = robots.registry.load_spec(load_study(study(tmp_path, joint_frame)).robot_spec)
    assert spec.chain("arm").joint_names == ("hand",)


def test_fingerprint_changes_with_the_urdf(tmp_path):
    path = study(tmp_path, '[robot]\nurdf = "dup.urdf"\n[robot.chains.arm]\ntip = "wrist"\n')
    before = expand_cases(load_study(path))[0].fingerprint()
    assert expand_cases(load_study(path))[0].fingerprint() == before
    (tmp_path / "dup.urdf").write_text(DUPLICATE_URDF.replace('velocity="2"', 'velocity="3"'))
    assert expand_cases(load_study(path))[0].fingerprint() != before


def test_a_study_table_is_read_by_the_same_code_as_a_shipped_robot(tmp_path):
    """paper_arm.toml's table copied into a study gives the same numbers, bit for bit."""
    text = (ROBOTS_DIR / "paper_arm.toml").read_text()
    table = "\n".join(
        line.replace('"urdf/', f'"{URDF_DIR}/')
        .replace('["urdf"]', f'["{URDF_DIR}"]')
        .replace("[chains.", "[robot.chains.")
        for line in text.splitlines()
        if not line.startswith("name")
    )
    table = "[robot]\n" + table
    loaded = load_study(study(tmp_path, table, urdf=None))
    mine = robots.registry.load_spec(loaded.robot_spec)
    shipped = robots.load("paper_arm")
    q = np.random.default_rng(0).uniform(-1, 1, (20, 6))
    a, b = mine.cga_chain("arm").kinematics(q), shipped.cga_chain("arm").kinematics(q)
    np.testing.assert_array_equal(a.pose, b.pose)
    np.testing.assert_array_equal(a.J_L, b.J_L)
    for key in ("lower", "upper", "velocity_limit", "q_nominal", "base_in_world"):
        np.testing.assert_array_equal(
            getattr(mine.chain("arm"), key), getattr(shipped.chain("arm"), key)
        )


def test_robot_files_and_names(tmp_path):
    assert robots.names() == sorted(p.stem for p in ROBOTS_DIR.glob("*.toml"))
    for name in robots.names():
        spec = read_robot_file(ROBOTS_DIR / f"{name}.toml")
        assert spec.name == name and len(spec.digest) == 64
    path = tmp_path / "mine.toml"
    path.write_text('urdf = "dup.urdf"\n[chains.arm]\ntip = "wrist"\nbase = "base"\n')
    (tmp_path / "dup.urdf").write_text(DUPLICATE_URDF)
    entry = build_robot(read_robot_file(path), geometry=False)
    assert entry.name == "mine" and entry.visual_model.ngeoms == 0
    study_path = tmp_path / "s.toml"
    study_path.write_text(HEAD + 'robot = "mine.toml"\n' + TAIL)
    assert load_study(study_path).robot == "mine"
    path.write_text(
        'urdf = "dup.urdf"\nroot_position = [0, 0, 1]\nground_frame = "base"\n'
        '[chains.arm]\ntip = "wrist"\n'
    )
    with pytest.raises(RobotSpecError, match="root_position or ground_frame"):
        read_robot_file(path)


def test_locked_joints_make_a_reduced_model(tmp_path):
    table = (
        '[robot]\nurdf = "dup.urdf"\nlocked_joints = { hand = 0.5 }\n[robot.chains.arm]\n'
        'tip = "wrist"\nbase = "arm"\n'
    )
    entry = robots.registry.load_spec(load_study(study(tmp_path, table)).robot_spec)
    assert entry.model.nq == 1 and entry.chain("arm").joint_names == ("wrist",)
    root_to_arm = entry.frame_placement({}, "arm")
    np.testing.assert_allclose(
        root_to_arm[:2, :2], [[np.cos(0.5), -np.sin(0.5)], [np.sin(0.5), np.cos(0.5)]], atol=1e-15
    )


def test_talos_half_sitting_posture_is_data():
    spec = robots.registry.spec("talos_legs")
    assert spec.posture == "half_sitting" and len(spec.locked_joints) == 20
    entry = robots.load("talos_legs")
    sources = entry.chain("left_leg").sources["q_nominal"]
    assert sources[0].endswith("chains.left_leg.q_nominal")  # ankle roll set flat
    assert all("SRDF 'half_sitting'" in s for s in sources[1:])


def test_a_plugin_package_adds_a_robot(tmp_path):
    """An installed distribution (on PYTHONPATH, found by importlib.metadata) registers a robot
    through the entry-point group cgactl.robots; a study names it like a shipped one."""
    import os
    import subprocess
    import sys

    site = tmp_path / "site"
    (site / "my_robot_plugin").mkdir(parents=True)
    (site / "my_robot_plugin" / "dup.urdf").write_text(DUPLICATE_URDF)
    (site / "my_robot_plugin" / "my_arm.toml").write_text(
        'description = "a two-joint arm"\nurdf = "dup.urdf"\n[chains.arm]\ntip = "wrist"\n'
    )
    (site / "my_robot_plugin" / "__init__.py").write_text(
        "from pathlib import Path\nfrom cgactl.robots import RobotFile\n"
        'ROBOT = RobotFile(Path(__file__).parent / "my_arm.toml")\n'
    )
    info = site / "my_robot_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: my-robot-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[cgactl.robots]\nmy_arm = my_robot_plugin:ROBOT\n")
    study_path = tmp_path / "s.toml"
    study_path.write_text(HEAD + 'robot = "my_arm"\n' + TAIL)
    script = (
        "from cgactl import robots\nfrom cgactl.studies.spec import load_study\n"
        "assert 'my_arm' in robots.names()\n"
        f"study = load_study({str(study_path)!r})\n"
        "print(study.robot, robots.load('my_arm').chain('arm').joint_names)\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), os.getcwd()])}
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=300, env=env, cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "my_arm ('hand', 'wrist')"
