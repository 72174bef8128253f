"""The exit status says when cases failed or are missing (and lists them); failures of the
environment are retried by the next run, failures of the method only with --retry-failed."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cgactl.studies.cli import EXIT_CASES, main
from tests.runner_fixtures import CASE_FN
from tests.study_fixtures import write_study

FLAKY_FN = "tests.runner_fixtures:environment_then_ok"
BROKEN = '[[methods]]\nname = "broken"\nkind = "cga"\n'
FLAKY = '[[methods]]\nname = "flaky"\nkind = "cga"\n'


def _argv(study: Path, out: Path, case_fn: str, *extra: str) -> list[str]:
    return ["run", str(study), "--out", str(out), "--jobs", "1", "--quiet", "--no-report",
            "--case-fn", case_fn, *extra]  # fmt: skip


def _log(out: Path) -> list[str]:
    return [line.split()[1] for line in (out / "standin" / "run.log").read_text().splitlines()
            if line.startswith("computed")]  # fmt: skip


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_failed_case_gives_a_non_zero_status_and_is_listed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], jobs: str
) -> None:
    study = write_study(tmp_path, duration=0.2, extra=BROKEN)
    argv = _argv(study, tmp_path / "out", CASE_FN, "--jobs", jobs)
    assert main(argv) == EXIT_CASES == 1
    out = capsys.readouterr().out
    assert "1 failed, 0 missing" in out
    assert "  failed standin/broken: SimulationError: simulation stopped at step 7" in out
    assert main(argv) == 1  # still failed on a rerun: a method failure is not retried


def test_environment_failures_are_retried_method_failures_are_not(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    flag = tmp_path / "flaky-now"
    flag.touch()
    monkeypatch.setenv("CGACTL_TEST_FLAKY", str(flag))
    study = write_study(tmp_path, duration=0.2, extra=BROKEN + FLAKY)
    out = tmp_path / "out"
    assert main(_argv(study, out, FLAKY_FN)) == 1
    record = json.loads((out / "standin" / "cases" / "flaky.json").read_text())
    assert (record["status"], record["cause"]) == ("failed", "environment")
    assert record["reason"] == "MemoryError: stand-in: no memory left"
    broken = json.loads((out / "standin" / "cases" / "broken.json").read_text())
    assert (broken["status"], broken["cause"]) == ("failed", "method")
    flag.unlink()  # the machine has memory again
    assert main(_argv(study, out, FLAKY_FN)) == 1  # broken still fails
    assert sorted(_log(out)) == sorted(["broken", "cga", "pinocchio", "qp", "flaky", "flaky"])
    record = json.loads((out / "standin" / "cases" / "flaky.json").read_text())
    assert record["status"] == "ok"
    assert main(_argv(study, out, FLAKY_FN, "--retry-failed")) == 1
    assert _log(out).count("broken") == 2
