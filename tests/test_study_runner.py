"""The study runner: atomic per-case results, resume after SIGKILL, failures recorded per case."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from cgactl.studies.results import read_case
from cgactl.studies.runner import run_study
from cgactl.studies.spec import expand_cases, load_study
from tests.study_fixtures import standin_arrays, standin_case, write_study

ROOT = Path(__file__).resolve().parents[1]
CASE_FN = "tests.study_fixtures:standin_case"


def stamps(cases_dir: Path) -> dict[str, tuple[int, int]]:
    """(inode, mtime_ns) of every finished case file."""
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in sorted(cases_dir.iterdir())}


def saved(cases_dir: Path) -> dict[str, dict[str, np.ndarray]]:
    out = {}
    for js in sorted(cases_dir.glob("*.json")):
        record = read_case(cases_dir, js.stem)
        assert record is not None
        out[js.stem] = record.arrays()
    return out


@pytest.mark.parametrize("jobs", [1, 2])
def test_failing_case_records_its_reason_and_the_others_finish(tmp_path: Path, jobs: int) -> None:
    extra = '[[methods]]\nname = "broken"\nkind = "cga"\n'
    study = load_study(write_study(tmp_path, duration=0.4, extra=extra))
    outcome = run_study(study, tmp_path / "out", case_fn=standin_case, jobs=jobs, progress=False)
    assert sorted(outcome.computed) == ["broken", "cga", "pinocchio", "qp"]
    assert outcome.missing == []
    broken = outcome.records["broken"]
    assert broken.status == "failed"
    assert broken.reason.startswith("SimulationError: simulation stopped at step 7")
    assert "stand-in failure" in broken.reason
    assert not (outcome.study_dir / "cases" / "broken.npz").exists()
    for case in expand_cases(study):
        if case.name == "broken":
            continue
        record = outcome.records[case.name]
        assert record.status == "ok"
        arrays = record.arrays()
        for key, value in standin_arrays(case).items():
            np.testing.assert_array_equal(arrays[key], value)
        assert record.metrics["decay_rate"] == float(np.max(case.method.k1))
        assert record.metrics["convergence_time"] == float("inf")


def test_rerun_reuses_finished_cases_and_force_recomputes(tmp_path: Path) -> None:
    study = load_study(write_study(tmp_path, duration=0.2))
    out = tmp_path / "out"
    first = run_study(study, out, case_fn=standin_case, jobs=1, progress=False)
    cases_dir = first.study_dir / "cases"
    before = stamps(cases_dir)
    (cases_dir / ".qp.json.12345.tmp").write_text("{half a fil")  # a killed run's leftover
    again = run_study(study, out, case_fn=standin_case, jobs=1, progress=False)
    assert (again.computed, sorted(again.reused)) == ([], ["cga", "pinocchio", "qp"])
    assert stamps(cases_dir) == before  # the leftover temporary is gone, nothing rewritten
    forced = run_study(study, out, case_fn=standin_case, jobs=1, force=True, progress=False)
    assert sorted(forced.computed) == ["cga", "pinocchio", "qp"]
    assert all(stamps(cases_dir)[k] != v for k, v in before.items())


def test_a_changed_method_reruns_only_that_case(tmp_path: Path) -> None:
    path = write_study(tmp_path, duration=0.2)
    out = tmp_path / "out"
    run_study(load_study(path), out, case_fn=standin_case, jobs=1, progress=False)
    path.write_text(path.read_text().replace("k1 = 3.0", "k1 = 4.0"))
    again = run_study(load_study(path), out, case_fn=standin_case, jobs=1, progress=False)
    assert again.computed == ["qp"]
    assert again.records["qp"].metrics["decay_rate"] == 4.0


REAL_STUDY = """
name = "resume"
conventions = "step k sees ref(t_k); the feed-forward enters inside the law (ZOH)"
robot = "paper_arm"
dt = 0.001
duration = 1.5
store_every = 5
metrics = ["position_max"]
replay = false
[reference]
type = "circle"
"""


def _real_study(tmp_path: Path) -> Path:
    kinds = ["cga", "pinocchio", "qp", "cga", "pinocchio", "qp"]
    methods = "".join(
        f'[[methods]]\nname = "{kind}{k}"\nkind = "{kind}"\nk1 = {1 + k}.0\n'
        for k, kind in enumerate(kinds)
    )
    path = tmp_path / "resume.toml"
    path.write_text(REAL_STUDY + methods)
    return path


def _standin_study(tmp_path: Path) -> Path:
    extra = "".join(f'[[methods]]\nname = "cga{k}"\nkind = "cga"\nk1 = {k}.5\n' for k in range(3))
    return write_study(tmp_path, name="resume", duration=1.2, extra=extra)


def _cli(study: Path, out: Path, jobs: int, case_fn: str) -> list[str]:
    return [sys.executable, "-m", "cgactl.studies.cli", "run", str(study), "--out", str(out),
            "--jobs", str(jobs), "--no-report", "--quiet", "--case-fn", case_fn]  # fmt: skip


@pytest.mark.processes
@pytest.mark.parametrize(
    ("make_study", "jobs", "case_fn"),
    [(_standin_study, 1, CASE_FN), (_real_study, 2, "cgactl.studies.cases:run_case")],
    ids=["standin-1-job", "paper-arm-2-jobs"],
)
def test_sigkill_part_way_then_rerun_completes_without_recomputing(
    tmp_path: Path, make_study: Any, jobs: int, case_fn: str
) -> None:
    study_file = make_study(tmp_path)
    names = [c.name for c in expand_cases(load_study(study_file))]
    out = tmp_path / "killed"
    cases_dir = out / "resume" / "cases"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = _cli(study_file, out, jobs, case_fn)
    proc = subprocess.Popen(
        command, cwd=ROOT, env=env, start_new_session=True, stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    finished: list[Path] = []
    while time.monotonic() < deadline and proc.poll() is None:
        finished = sorted(cases_dir.glob("*.json")) if cases_dir.exists() else []
        if finished:
            break
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read() if proc.stderr else ""
    finished = sorted(cases_dir.glob("*.json"))
    assert 1 <= len(finished) < len(names), "the kill must land between the first and last case"
    before = stamps(cases_dir)
    done_before = {p.stem for p in finished}
    log_path = out / "resume" / "run.log"
    logged_before = len(log_path.read_text().splitlines()) if log_path.exists() else 0

    rerun = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert rerun.returncode == 0, rerun.stderr
    after = stamps(cases_dir)
    for name, stamp in before.items():
        if name.endswith(".json") or (name.endswith(".npz") and name[:-4] in done_before):
            assert after[name] == stamp, f"{name} was rewritten"
    assert sorted(p.stem for p in cases_dir.glob("*.json")) == sorted(names)
    assert not list(cases_dir.glob(".*.tmp"))
    rerun_log = log_path.read_text().splitlines()[logged_before:]
    recomputed = [line.split()[1] for line in rerun_log if line.startswith("computed")]
    assert not set(recomputed) & done_before, "a finished case was computed again"
    assert sorted(recomputed) == sorted(set(names) - done_before)

    fresh = tmp_path / "fresh"
    command = _cli(study_file, fresh, jobs, case_fn)
    clean = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert clean.returncode == 0, clean.stderr
    resumed, uninterrupted = saved(cases_dir), saved(fresh / "resume" / "cases")
    assert resumed.keys() == uninterrupted.keys() == set(names)
    for name in names:
        assert resumed[name].keys() == uninterrupted[name].keys()
        for key in resumed[name]:
            np.testing.assert_array_equal(resumed[name][key], uninterrupted[name][key])


def test_cli_lists_an_invalid_study_file_and_still_runs_the_others(tmp_path: Path) -> None:
    from cgactl.studies.cli import main

    good = write_study(tmp_path, name="good", duration=0.2)
    bad = tmp_path / "bad.toml"
    bad.write_text(good.read_text().replace('robot = "paper_arm"', 'robot = "r2d2"'))
    out = tmp_path / "out"
    argv = ["study", "run", str(bad), str(good), "--out", str(out), "--jobs", "1", "--quiet",
            "--case-fn", CASE_FN]  # fmt: skip
    assert main(argv) == 1  # an invalid study file is reported with a non-zero status
    assert sorted(p.name for p in (out / "good" / "cases").glob("*.json")) == [
        "cga.json", "pinocchio.json", "qp.json"
    ]  # fmt: skip
    page = (out / "index.html").read_text()
    assert "Study files that did not validate" in page
    assert "at key &#x27;robot&#x27;: unknown value &#x27;r2d2&#x27;" in page
    rerun = ["run", str(good), "--out", str(out), "--jobs", "1", "--quiet", "--case-fn", CASE_FN]
    assert main(rerun) == 0  # everything valid and present: status 0
