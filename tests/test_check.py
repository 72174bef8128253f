"""Tests of the ``cgactl check`` command logic (cgactl.check.main)."""

from __future__ import annotations

import example_robot_data as erd
import pytest

from cgactl.check import main


@pytest.fixture(scope="module")
def ur5_urdf() -> str:
    return str(erd.load("ur5").urdf)


def test_ur5_passes_and_prints_a_table(ur5_urdf, capsys):
    assert main([ur5_urdf, "--tip", "tool0", "--samples", "50"]) == 0
    out = capsys.readouterr().out
    for row in ("position", "rotation", "J_x", "J_L", "J_w", "finite diff."):
        assert row in out
    assert "all within tolerance" in out and "FAIL" not in out


def test_talos_leg_against_the_tree_passes(capsys):
    urdf = str(erd.load("talos_legs").urdf)
    code = main([urdf, "--tip", "base_link", "--base", "left_sole_link", "--samples", "30"])
    assert code == 0
    assert "leg_left_6_joint" in capsys.readouterr().out


def test_errors_above_tolerance_exit_non_zero(ur5_urdf, capsys):
    # machine-precision errors (~1e-16) are above 1e-30, so every exact row must fail
    assert main([ur5_urdf, "--tip", "tool0", "--samples", "5", "--tol", "1e-30"]) == 1
    out = capsys.readouterr().out
    assert out.count("  FAIL") == 5 and "FAILED: errors above tolerance" in out


def test_unknown_frame_lists_valid_names(ur5_urdf, capsys):
    assert main([ur5_urdf, "--tip", "tool9"]) == 2
    err = capsys.readouterr().err
    assert "'tool9'" in err and "tool0" in err and "wrist_3_link" in err


def test_bad_urdf_and_bad_arguments(tmp_path, ur5_urdf, capsys):
    missing = tmp_path / "missing.urdf"
    assert main([str(missing), "--tip", "tool0"]) == 2
    assert "cannot load URDF" in capsys.readouterr().err
    assert main([ur5_urdf, "--tip", "tool0", "--samples", "0"]) == 2
    with pytest.raises(SystemExit) as info:
        main([ur5_urdf])  # --tip is required
    assert info.value.code == 2


def test_unsupported_joint_is_reported(tmp_path, capsys):
    urdf = tmp_path / "planar.urdf"
    urdf.write_text(
        '<?xml version="1.0"?><robot name="p"><link name="a"/><link name="b"/><link name="c"/>'
        '<joint name="slide" type="planar"><parent link="a"/><child link="b"/>'
        '<axis xyz="0 0 1"/></joint>'
        '<joint name="turn" type="revolute"><parent link="b"/><child link="c"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        "</robot>"
    )
    assert main([str(urdf), "--tip", "c"]) == 2
    err = capsys.readouterr().err
    assert "slide" in err and "JointModelPlanar" in err
    assert main([str(urdf), "--tip", "c", "--base", "b", "--samples", "5"]) == 0
