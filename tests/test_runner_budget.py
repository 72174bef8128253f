"""The size of a run is bounded when the study is loaded: steps and stored samples per case."""

from __future__ import annotations

from pathlib import Path

import pytest

from cgactl.studies.cli import main
from cgactl.studies.errors import RunTooLargeError
from cgactl.studies.run_budget import DEFAULT_MAX_STEPS, FLOATS_PER_STEP_AND_CHAIN
from cgactl.studies.spec import load_study
from tests.runner_fixtures import CASE_FN
from tests.study_fixtures import write_study


def test_duration_1e5_is_refused_with_the_memory_estimate(tmp_path: Path) -> None:
    path = write_study(tmp_path, duration=1e5)  # dt = 0.01 s, store_every = 2, one chain
    with pytest.raises(RunTooLargeError) as info:
        load_study(path)
    steps = 10_000_000  # 1e5 s / 0.01 s
    samples = steps // 2 + 1
    expected = (steps + samples) * 8 * (1 + FLOATS_PER_STEP_AND_CHAIN)  # 7.8e9 bytes
    error = info.value
    assert (error.steps, error.samples, error.estimated_bytes) == (steps, samples, expected)
    assert error.key == "duration"
    assert f"max_steps = {DEFAULT_MAX_STEPS:,}" in str(error)
    assert "about 7.8 GB of memory per case" in str(error)


def test_the_limits_can_be_raised_in_the_study(tmp_path: Path) -> None:
    path = write_study(tmp_path, duration=2e4)  # 2e6 steps: above the default
    with pytest.raises(RunTooLargeError):
        load_study(path)
    path.write_text("max_steps = 3_000_000\nmax_stored_samples = 1_000_001\n" + path.read_text())
    study = load_study(path)
    assert (study.max_steps, study.max_stored_samples) == (3_000_000, 1_000_001)


def test_too_many_stored_samples_are_refused(tmp_path: Path) -> None:
    path = write_study(tmp_path, duration=1000.0)  # 1e5 steps, 50001 samples
    path.write_text("max_stored_samples = 50_000\n" + path.read_text())
    with pytest.raises(RunTooLargeError, match="50,001 stored samples per case") as info:
        load_study(path)
    assert info.value.key == "store_every"


def test_the_cli_refuses_it_without_running_a_case(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write_study(tmp_path, duration=1e5)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--jobs", "1", "--quiet", "--no-report",
                 "--case-fn", CASE_FN]) == 1  # fmt: skip
    captured = capsys.readouterr()
    assert "GB of memory per case" in captured.err and "Traceback" not in captured.err
    assert not (out / "standin").exists()
