"""The ``cgactl`` command dispatcher (cgactl/cli.py) and the demo it runs."""

from __future__ import annotations

import subprocess
import sys

import pytest

from cgactl.cli import COMMANDS, main
from cgactl.registry import Registry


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


def test_a_command_missing_a_package_names_it_and_the_extra(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A sub-command that needs a package that is not installed: one line, exit 2, no
    traceback; the extra comes from the command's entry point (``main [study]``)."""
    from cgactl import cli

    def needs_a_model(argv: list[str]) -> int:
        raise ModuleNotFoundError("No module named 'example_robot_data'", name="example_robot_data")

    commands: Registry[cli.Command] = Registry("command")
    commands.register("study", needs_a_model)
    monkeypatch.setattr(cli, "COMMANDS", commands)
    monkeypatch.setattr(cli, "_extras", lambda name: ["study"] if name == "study" else [])
    assert cli.main(["study", "list"]) == 2
    err = capsys.readouterr().err
    assert err == (
        "cgactl study: needs the Python package 'example_robot_data', which is not installed: "
        "pip install 'cgactl[study]'\n"
    )


def test_a_missing_module_of_cgactl_itself_is_a_bug_not_a_missing_extra() -> None:
    from cgactl.cli import missing_package

    assert missing_package("study", ModuleNotFoundError("x", name="cgactl.nothing")) is None
    assert missing_package("study", ValueError("x")) is None


def test_the_installed_commands_declare_their_extras() -> None:
    from cgactl.cli import _extras

    assert _extras("study") == ["study"] and _extras("ik-benchmark") == ["study"]
    assert _extras("demo") == []
