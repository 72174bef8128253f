"""``cgactl robot show``: joints, frames (duplicates marked), candidate chains, a [robot] table."""

from __future__ import annotations

from pathlib import Path

import pytest

from cgactl.cli import main as cgactl_main
from cgactl.robots.cli import main
from cgactl.robots.registry import ROBOTS_DIR
from tests.test_chain_joint_types import EXTENSION_URDF
from tests.urdf_fixtures import every_joint_urdf


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["show", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_legged_robot_from_example_robot_data(capsys):
    code, out, _ = run(capsys, "solo12")
    assert code == 0
    assert "root_joint" in out and "FreeFlyer" in out and "floating base" in out
    assert "FL_KFE" in out and "-10" in out and "1000" in out  # limits and speed limits
    assert "base_link -> FL_FOOT [root -> leaf]: ok, 3 coordinates: FL_HAA, FL_HFE, FL_KFE" in out
    assert "FL_FOOT -> base_link [leaf -> root (leg: foot -> trunk)]: ok" in out
    assert "FL_FOOT -> FR_FOOT [leaf -> leaf]: ok, 6 coordinates" in out
    assert "refused" in out and "use base = 'base_link'" in out
    assert 'example_robot_data = "solo12"\n\n[robot.chains.FL_FOOT]\nbase = "base_link"\n' in out


def test_duplicate_frame_names_are_marked(capsys):
    code, out, _ = run(capsys, "anymal_c")
    assert code == 0
    marked = [line for line in out.splitlines() if line.startswith("*LF_KFE")]
    assert len(marked) == 2 and {line.split()[1] for line in marked} == {"body", "joint"}


def test_urdf_with_extension_joints(tmp_path, capsys):
    path = tmp_path / "ext.urdf"
    path.write_text(EXTENSION_URDF)
    code, out, _ = run(capsys, str(path))
    assert code == 0
    assert "Spherical" in out and "coordinates ball:0..2" in out and "HZ" in out
    assert (
        "base -> tip [root -> leaf]: ok, 7 coordinates: ball:0, ball:1, ball:2, scr, uni:0" in out
    )
    assert f'urdf = "{path}"' in out


@pytest.mark.parametrize("target", ["paper_biped", str(ROBOTS_DIR / "talos_legs.toml")])
def test_shipped_robots_and_robot_files(capsys, target):
    code, out, _ = run(capsys, target)
    assert code == 0 and "candidate chains" in out


def test_bad_input_exits_2_without_a_traceback(tmp_path, capsys):
    code, _, err = run(capsys, "r2d2")
    assert code == 2 and "unknown robot" in err and "solo12" in err and "paper_arm" in err
    code, _, err = run(capsys, str(tmp_path / "missing.urdf"))
    assert code == 2 and "cannot read" in err
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><joint name='j' type='revolute'/></robot>")
    code, _, err = run(capsys, str(bad))
    assert code == 2 and "Pinocchio cannot build" in err and "Traceback" not in err


def test_registered_as_a_cgactl_command(capsys):
    assert cgactl_main(["robot", "show", "ur5"]) == 0
    assert "shoulder_pan_joint" in capsys.readouterr().out
    assert cgactl_main([]) == 0
    assert "robot" in capsys.readouterr().out
    assert Path(ROBOTS_DIR / "ur5.toml").is_file()


#: Pinocchio's joint type of each URDF type, with an axis that is no coordinate axis.
PINOCCHIO_TYPES = {
    "floating": "FreeFlyer", "revolute": "RevoluteUnaligned",
    "continuous": "RevoluteUnboundedUnaligned", "prismatic": "PrismaticUnaligned",
    "fixed": "-", "planar": "Planar", "ball": "Spherical", "universal": "Universal",
    "screw": "HelicalUnaligned",
}  # fmt: skip


def _joint_table(out: str) -> dict[str, list[str]]:
    """The rows of robot show's joint table by joint name (the columns split on spaces)."""
    lines = out.split("\n\n")[1].splitlines()
    assert lines[0].split()[:3] == ["joint", "URDF", "type"]
    return {line.split()[0]: line.split() for line in lines[1:]}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_joint_type_under_its_urdf_type(tmp_path, capsys, seed):
    text, joints = every_joint_urdf(seed)
    path = tmp_path / "every.urdf"
    path.write_text(text)
    code, out, err = run(capsys, str(path))
    assert code == 0, err
    rows = _joint_table(out)
    assert list(rows) == [j.name for j in joints]  # fixed joints too, in chain order
    for joint in joints:
        row = rows[joint.name]
        if joint.mimic is not None:
            assert row[1:5] == [joint.urdf_type, "(mimic)", "Mimic", "0"]
            assert row[6:9] == ["-", "-", "-"]  # it moves with its leader
            assert f"mimics {joint.mimic}: q = -0.5 q_leader + 0.1" in " ".join(row)
            continue
        assert row[1:3] == [joint.urdf_type, PINOCCHIO_TYPES[joint.urdf_type]]
        n = {"universal": 2}.get(joint.urdf_type, 1)  # a universal joint: two coordinates
        lower, upper, speed = row[5:8]
        if joint.lower is not None:
            assert lower.split(",") == [f"{joint.lower:g}"] * n
            assert upper.split(",") == [f"{joint.upper:g}"] * n
            assert speed.split(",") == [f"{joint.velocity:g}"] * n
        elif joint.urdf_type == "continuous":  # no limit, not its cos/sin bounds
            assert (lower, upper, speed) == ("-", "-", f"{joint.velocity:g}")
        else:  # floating, planar, ball: no limits in the URDF; fixed: no coordinates
            assert (lower, upper, speed) == ("-", "-", "-")
    assert "1.01" not in out.split("\n\n")[1]
    assert rows["j_fixed"][3:5] == ["0", "0"] and rows["j_ball"][3:5] == ["4", "3"]
    assert rows["j_planar"][3:5] == ["4", "3"] and rows["j_floating"][3:5] == ["7", "6"]


def test_a_root_joint_the_urdf_lacks_is_marked(tmp_path, capsys):
    text, _ = every_joint_urdf(0)
    path = tmp_path / "every.urdf"
    path.write_text(text)
    code, out, _ = run(capsys, str(path), "--free-flyer", "--no-mimic")
    assert code == 0
    rows = _joint_table(out)
    assert rows["root_joint"][1:3] == ["floating*", "FreeFlyer"]
    assert rows["j_mimic"][1:3] == ["revolute", "RevoluteUnaligned"]  # independent now
    assert "(* not in the URDF" in out


def test_a_locked_joint_keeps_its_urdf_type(tmp_path, capsys):
    text, _ = every_joint_urdf(4)
    (tmp_path / "every.urdf").write_text(text)
    robot = tmp_path / "every.toml"
    robot.write_text(
        'name = "every"\nurdf = "every.urdf"\nlocked_joints = ["j_prismatic"]\n'
        '[chains.arm]\nbase = "l0"\ntip = "tip"\n'
    )
    code, out, err = run(capsys, str(robot))
    assert code == 0, err
    rows = _joint_table(out)
    assert rows["j_prismatic"][1:7] == ["prismatic", "(locked)", "-", "0", "0", "-"]
    assert rows["j_revolute"][1:3] == ["revolute", "RevoluteUnaligned"]
