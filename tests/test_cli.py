"""The ``cgactl`` command dispatcher (cgactl/cli.py) and the demo it runs."""

from __future__ import annotations

import subprocess
import sys

import pytest

from cgactl.cli import COMMANDS, main


def test_no_arguments_print_the_usage(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 0
    out = capsys.readouterr().out
    for command in COMMANDS:
        assert command in out


def test_unknown_command_exits_2_and_names_it(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["frobnicate"]) == 2
    err = capsys.readouterr().err
    assert "unknown command 'frobnicate'" in err and "usage: cgactl" in err


def test_demo_prints_the_identities_with_their_values(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo"]) == 0
    lines = dict(
        (key.strip(), value.strip())
        for key, value in (line.split("=", 1) for line in capsys.readouterr().out.splitlines())
    )
    assert lines["x² (a point is null)"] == "0"
    assert lines["einf·e0"] == "-1.0"
    assert lines["x·y"].endswith("-5.125")  # -½|(1,2,3) - (0.5,-1,2)|² = -½(0.25 + 9 + 1)
    assert lines["rotor 90° about z applied to e1"] == "1.0 e2"
    assert lines["translate [1, 2, 3] by +2 e1"] == "[3. 2. 3.]"


def test_study_help_is_dispatched_without_running_anything() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "cgactl.cli", "study", "--help"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert "paper" in done.stdout


def test_import_cgactl_loads_no_heavy_dependency() -> None:
    code = (
        "import sys, cgactl; "
        "print(sorted(m for m in ('pinocchio', 'casadi', 'pandas', 'matplotlib', 'meshcat', "
        "'qpsolvers', 'osqp') if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
