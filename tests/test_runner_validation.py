"""Study values caught when the file is loaded (store_every, [limits]); the CGA side's input
checks (cgactl check on a missing file, a path given instead of a model); case file modes."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import numpy as np
import pytest

from cgactl.check import main as check_main
from cgactl.errors import InvalidInputError
from cgactl.studies.errors import StudySpecError
from cgactl.studies.runner import run_study
from cgactl.studies.spec import load_study
from cgactl.studies.world import chain_limits
from tests.study_fixtures import standin_case, write_study

ROBOTS = Path(__file__).resolve().parents[1] / "robots"


def _with(tmp_path: Path, top: str = "", tables: str = "") -> Path:
    path = write_study(tmp_path, duration=0.2, extra=tables)
    path.write_text(top + "\n" + path.read_text().replace("store_every = 2\n", ""))
    return path


@pytest.mark.parametrize("value", ["0.5", "10.9", "0", "-3", "true", '"10"', "10.0"])
def test_store_every_must_be_an_integer_of_at_least_1(tmp_path: Path, value: str) -> None:
    with pytest.raises(StudySpecError, match="must be an integer >= 1") as info:
        load_study(_with(tmp_path, f"store_every = {value}"))
    assert info.value.key == "store_every"


def test_store_every_integer_is_kept(tmp_path: Path) -> None:
    assert load_study(_with(tmp_path, "store_every = 7")).store_every == 7


@pytest.mark.parametrize(
    ("tables", "key", "reason"),
    [
        ("[limits.lower]\njoint2 = 1.0\n[limits.upper]\njoint2 = 0.5\n", "limits.lower.joint2",
         "lower = 1 >= upper = 0.5"),
        ("[limits.lower]\njoint2 = 0.5\n[limits.upper]\njoint2 = 0.5\n", "limits.lower.joint2",
         "lower = 0.5 >= upper = 0.5"),
        ("[limits.lower]\njoint3 = 2.5\n", "limits.lower.joint3", "lower = 2.5 >= upper = 2.4"),
        ("[limits.upper]\nelbow = 1.0\n", "limits.upper.elbow", "not a joint of the study's"),
    ],
    ids=["crossed", "equal", "above-the-robot's-upper", "unknown-joint"],
)  # fmt: skip
def test_limits_are_checked_when_the_study_is_loaded(
    tmp_path: Path, tables: str, key: str, reason: str
) -> None:
    with pytest.raises(StudySpecError, match=reason) as info:
        load_study(write_study(tmp_path, duration=0.2, extra=tables))
    assert info.value.key == key
    if "unknown" in reason:
        assert info.value.choices == [f"joint{k}" for k in range(1, 7)]


def test_valid_limit_overrides_are_applied(tmp_path: Path) -> None:
    from cgactl import robots

    tables = "[limits.lower]\njoint2 = -0.5\n[limits.upper]\njoint5 = 1.25\n"
    study = load_study(write_study(tmp_path, duration=0.2, extra=tables))
    lower, upper = chain_limits(study, robots.load("paper_arm"), "arm")
    np.testing.assert_array_equal(lower, [-2.9, -0.5, -2.4, -2.9, -2.0, -2.9])  # the URDF's
    np.testing.assert_array_equal(upper, [2.9, 1.8, 2.4, 2.9, 1.25, 2.9])


def test_check_on_a_missing_file_says_so_first(capsys: pytest.CaptureFixture[str]) -> None:
    missing = "/nonexistent/robot.urdf"
    assert check_main([missing, "--tip", "tool"]) == 2
    captured = capsys.readouterr()
    assert captured.err == (
        f"cgactl check: cannot load URDF {missing!r}: cannot read it ([Errno 2] No such file "
        f"or directory: {missing!r})\n"
    )


@pytest.mark.parametrize("as_path", [str, Path])
def test_from_pinocchio_given_a_path_says_to_build_the_model(as_path: type) -> None:
    from cgactl.chain.serial_chain import SerialChain

    urdf = as_path(ROBOTS / "urdf" / "paper_arm.urdf")
    with pytest.raises(InvalidInputError, match="build the model first") as info:
        SerialChain.from_pinocchio(urdf, "tool")
    assert "load_urdf" in str(info.value)


@pytest.mark.parametrize("jobs", [1, 2])
def test_case_files_are_mode_0600_whatever_the_umask(tmp_path: Path, jobs: int) -> None:
    study = load_study(write_study(tmp_path, duration=0.2))
    old = os.umask(0o000)
    try:
        outcome = run_study(study, tmp_path / "out", case_fn=standin_case, jobs=jobs,
                            progress=False)  # fmt: skip
    finally:
        os.umask(old)
    files = sorted((outcome.study_dir / "cases").iterdir())
    assert [p.name for p in files] == [f"{c}.{e}" for c in ("cga", "pinocchio", "qp")
                                       for e in ("json", "npz")]  # fmt: skip
    assert {stat.S_IMODE(p.stat().st_mode) for p in files} == {0o600}
