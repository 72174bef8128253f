"""Helpers of the runner hardening tests: the CLI in a subprocess, processes by parent, case
functions that fail the way the environment or a method does."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from cgactl.studies.results import CaseResult
from cgactl.studies.spec import CaseSpec
from tests.study_fixtures import standin_case

ROOT = Path(__file__).resolve().parents[1]
CASE_FN = "tests.study_fixtures:standin_case"


def cli_command(*args: str) -> list[str]:
    """``python -m studies.cli run <args>`` (the first run-level words are the caller's)."""
    return [sys.executable, "-m", "cgactl.studies.cli", "run", *args]


def cli_env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def run_cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run the study CLI to completion; stdout and stderr captured as text."""
    return subprocess.run(
        cli_command(*args), cwd=ROOT, env=cli_env(), capture_output=True, text=True,
        timeout=timeout,
    )  # fmt: skip


def children(pid: int) -> list[int]:
    """Live (non-zombie) processes whose parent is ``pid``, from /proc."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if fields[0] != "Z" and int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def workers(pid: int) -> list[int]:
    """Children of ``pid`` running the same command line (forked workers, not helpers such as
    multiprocessing's resource tracker)."""
    try:
        command = Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return []
    out = []
    for child in children(pid):
        try:
            if Path(f"/proc/{child}/cmdline").read_bytes() == command:
                out.append(child)
        except OSError:
            continue
    return out


def alive(pid: int) -> bool:
    """Whether ``pid`` is a live, non-zombie process."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return False
    return fields[0] != "Z"


def wait_for(predicate: Any, timeout: float, step: float = 0.02) -> bool:
    """Poll ``predicate()`` until it is true or ``timeout`` [s] passed; return its last value."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(step)
    return bool(predicate())


def environment_then_ok(case: CaseSpec, progress: Any) -> CaseResult:
    """Method ``flaky`` raises MemoryError while the file ``$CGACTL_TEST_FLAKY`` exists, method
    ``broken`` always fails like a method; the others are :func:`standin_case`."""
    if case.method.name == "flaky" and Path(os.environ["CGACTL_TEST_FLAKY"]).exists():
        raise MemoryError("stand-in: no memory left")
    return standin_case(case, progress)


def started_then_asleep(case: CaseSpec, progress: Any) -> CaseResult:
    """Touch the file ``$CGACTL_TEST_STARTED``, then sleep a minute (a case in flight when its
    scheduler is killed)."""
    Path(os.environ["CGACTL_TEST_STARTED"]).touch()
    time.sleep(60.0)
    return standin_case(case, progress)
