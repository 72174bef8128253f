"""Concurrent runs into one --out (the lock, per-process temporaries) and the run's processes:
workers die with the parent, Ctrl-C stops the run with one line."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cgactl.studies.errors import OutputDirError
from cgactl.studies.results import (
    HOST,
    process_alive,
    read_case,
    remove_stale_temporaries,
    temporary_path,
)
from cgactl.studies.run_lock import output_lock
from cgactl.studies.spec import expand_cases, load_study
from tests.runner_fixtures import (
    CASE_FN,
    ROOT,
    alive,
    children,
    cli_command,
    cli_env,
    wait_for,
    workers,
)
from tests.study_fixtures import standin_arrays, write_study

MORE = "".join(f'[[methods]]\nname = "cga{k}"\nkind = "cga"\nk1 = {k}.5\n' for k in range(3))


def _interruptible() -> None:
    """In the child: SIGINT as a terminal delivers it. A background job of a non-interactive
    shell (how CI may start pytest) inherits SIGINT ignored, and Python then installs no
    KeyboardInterrupt handler; Ctrl-C at a terminal never meets that state."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _popen(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        cli_command(*args), cwd=ROOT, env=cli_env(), stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, preexec_fn=_interruptible,
    )  # fmt: skip


@pytest.mark.processes
def test_two_runs_into_one_out_both_finish_with_every_case_intact(tmp_path: Path) -> None:
    study_file = write_study(tmp_path, duration=0.8, extra=MORE)  # ~0.2 s a case
    out = tmp_path / "out"
    args = (str(study_file), "--out", str(out), "--jobs", "2", "--quiet", "--case-fn", CASE_FN)
    first = _popen(*args)
    assert wait_for(lambda: (out / "standin" / "cases").is_dir(), 60)
    second = _popen(*args)
    results = [p.communicate(timeout=180) for p in (first, second)]
    assert (first.returncode, second.returncode) == (0, 0), results
    assert "waiting for the run" in results[1][1]  # the second waited for the first
    assert "6 reused" in results[1][0]
    cases_dir = out / "standin" / "cases"
    for case in expand_cases(load_study(study_file)):
        record = read_case(cases_dir, case.name)  # verifies the arrays' checksum
        assert record is not None and record.status == "ok", case.name
        for key, value in standin_arrays(case).items():
            np.testing.assert_array_equal(record.arrays()[key], value)
    assert not list(cases_dir.glob(".*.tmp")) and not list(out.glob("*.tmp"))


def test_temporaries_are_per_process_and_only_dead_runs_ones_are_removed(tmp_path: Path) -> None:
    target = tmp_path / "qp.json"
    names = {temporary_path(target).name for _ in range(50)}
    assert len(names) == 50 and all(f"-{os.getpid()}." in n for n in names)
    live = temporary_path(target)
    live.write_text("a live run's half-written record")
    dead_proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                               capture_output=True, text=True, check=True)  # fmt: skip
    dead = Path(str(live).replace(f"-{os.getpid()}.", f"-{int(dead_proc.stdout)}."))
    dead.write_text("a killed run's leftover")
    assert remove_stale_temporaries(tmp_path) == 1
    assert live.exists() and not dead.exists()


def test_a_killed_runs_unreaped_process_counts_as_dead(tmp_path: Path) -> None:
    """A writer killed but not yet reaped (a zombie: an orphaned pool worker waits so where PID 1
    reaps late) writes nothing more, so its temporary goes; a live writer's stays."""
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        assert process_alive(sleeper.pid)
        live = tmp_path / f".qp.json.{HOST}-{sleeper.pid}.00aa11bb22cc.tmp"
        live.write_text("a live run's half-written record")
        assert remove_stale_temporaries(tmp_path) == 0 and live.exists()
        sleeper.kill()  # not waited for yet: a zombie until the wait below
        assert wait_for(lambda: not process_alive(sleeper.pid), 10)
        assert Path(f"/proc/{sleeper.pid}/stat").read_text().rpartition(")")[2].split()[0] == "Z"
        assert remove_stale_temporaries(tmp_path) == 1 and not live.exists()
    finally:
        sleeper.kill()
        sleeper.wait()


def _started_workers(study: Path, out: Path) -> tuple[subprocess.Popen[str], list[int]]:
    proc = _popen(str(study), "--out", str(out), "--jobs", "2", "--quiet", "--no-report",
                  "--case-fn", CASE_FN)  # fmt: skip
    assert wait_for(lambda: len(workers(proc.pid)) >= 2, 60)
    return proc, children(proc.pid)  # the workers and any helper process


def test_no_worker_survives_a_sigkill_of_the_parent(tmp_path: Path) -> None:
    study = write_study(tmp_path, duration=40.0, extra=MORE)  # 10 s a case
    proc, spawned = _started_workers(study, tmp_path / "out")
    assert len(spawned) >= 2
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=30)
    assert wait_for(lambda: not any(alive(pid) for pid in spawned), 5.0), [
        pid for pid in spawned if alive(pid)
    ]


def test_sigint_to_the_parent_only_stops_the_run_with_one_line(tmp_path: Path) -> None:
    study = write_study(tmp_path, duration=40.0, extra=MORE)
    proc, spawned = _started_workers(study, tmp_path / "out")
    os.kill(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == 130
    assert "Traceback" not in err
    assert err.strip().splitlines() == [
        "interrupted: finished cases are kept; rerun the same command to resume"
    ]
    assert wait_for(lambda: not any(alive(pid) for pid in spawned), 5.0)


def test_the_lock_refuses_without_waiting_when_asked_and_is_reentrant(tmp_path: Path) -> None:
    out = tmp_path / "out"
    holder = subprocess.Popen(
        [sys.executable, "-c",
         "import sys, time\nfrom cgactl.studies.run_lock import output_lock\n"
         f"with output_lock({str(out)!r}):\n    print('held', flush=True)\n    time.sleep(60)"],
        cwd=ROOT, env=cli_env(), stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "held\n"
        busy = f"another run \\(pid {holder.pid}\\)"
        with pytest.raises(OutputDirError, match=busy), output_lock(out, wait=False):
            pass
    finally:
        holder.kill()
        holder.wait()
    with output_lock(out, wait=False), output_lock(out, wait=False):  # free again; re-entrant
        pass


def test_sigint_with_one_job_stops_the_run_with_one_line(tmp_path: Path) -> None:
    study = write_study(tmp_path, duration=40.0, extra=MORE)
    out = tmp_path / "out"
    proc = _popen(str(study), "--out", str(out), "--jobs", "1", "--quiet", "--no-report",
                  "--case-fn", CASE_FN)  # fmt: skip
    assert wait_for(lambda: (out / "standin" / "cases").is_dir(), 60)
    os.kill(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == 130
    assert err.strip().splitlines() == [
        "interrupted: finished cases are kept; rerun the same command to resume"
    ]
