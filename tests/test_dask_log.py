"""A Dask run that fails shows one line on the terminal; Dask's own log goes to ``<out>/dask.log``.

A ``LocalCluster`` (worker processes, one thread each, no dashboard, on 127.0.0.1) runs in its
own process group and kills that whole group (scheduler and workers) as soon as the first
task reaches its scheduler; ``cgactl study run --executor dask`` and ``cgactl ik-benchmark``
run against it in a subprocess. Their stderr must be the command's one line, and the log
file must hold the client's account (``distributed.client`` records), not the terminal.
"""

from __future__ import annotations

import logging
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from cgactl.studies.dask_cluster import dask_log
from cgactl.studies.errors import SchedulerUnreachableError
from tests.runner_fixtures import ROOT
from tests.test_study_dask import STUDY

#: A local cluster that prints its address, then SIGKILLs its process group (itself, the
#: scheduler it hosts, the workers) once a task is submitted: the scheduler lost mid-run.
CLUSTER = """
import os, signal, time
from distributed import LocalCluster
cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                       dashboard_address=None, host="127.0.0.1")
print(cluster.scheduler_address, flush=True)
deadline = time.monotonic() + 300
while not cluster.scheduler.tasks and time.monotonic() < deadline:
    time.sleep(0.005)
os.killpg(0, signal.SIGKILL)
"""


@pytest.fixture
def doomed_scheduler(tmp_path: Path) -> Iterator[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "CGACTL_TEST_STARTED": str(tmp_path / "s")}
    proc = subprocess.Popen(
        [sys.executable, "-c", CLUSTER], env=env, stdout=subprocess.PIPE, text=True,
        stderr=subprocess.DEVNULL, start_new_session=True,
    )  # fmt: skip
    assert proc.stdout is not None
    address = proc.stdout.readline().strip()
    assert address.startswith("tcp://127.0.0.1:"), address
    try:
        yield address
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, 9)
        proc.wait(timeout=30)


def _run(*command: str, tmp_path: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "CGACTL_TEST_STARTED": str(tmp_path / "s")}
    return subprocess.run(
        [sys.executable, "-m", *command], cwd=ROOT, env=env, capture_output=True, text=True,
        timeout=240,
    )  # fmt: skip


def _assert_one_line_and_the_log(done: subprocess.CompletedProcess[str], prefix: str,
                                 address: str, out: Path) -> None:  # fmt: skip
    assert done.returncode == 2, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"{prefix}: lost the Dask scheduler at {address} mid-run")
    assert f"(Dask's log: {out / 'dask.log'})" in lines[0]
    log = (out / "dask.log").read_text()
    assert " - distributed.client - ERROR - " in log  # its account of the lost connection


@pytest.mark.processes
def test_study_run_when_the_scheduler_dies(tmp_path, doomed_scheduler):
    study = tmp_path / "small.toml"
    study.write_text(STUDY)
    out = tmp_path / "out"
    done = _run(
        "cgactl.studies.cli", "study", "run", str(study), "--executor", "dask", "--scheduler",
        doomed_scheduler, "--out", str(out), "--no-report", "--quiet",
        "--case-fn", "tests.runner_fixtures:started_then_asleep", tmp_path=tmp_path,
    )  # fmt: skip
    _assert_one_line_and_the_log(done, "cgactl study", doomed_scheduler, out)
    assert done.stdout == ""
    assert not list((out / "small" / "cases").glob("*.json"))  # missing, not failed: a rerun
    # computes them


@pytest.mark.processes
def test_ik_benchmark_when_the_scheduler_dies(tmp_path, doomed_scheduler):
    out = tmp_path / "ik"
    done = _run(
        "cgactl.studies.ik_benchmark", "--robots", "so100", "--methods", "cga", "--samples", "50",
        "--executor", "dask", "--scheduler", doomed_scheduler, "--out", str(out), "--quiet",
        tmp_path=tmp_path,
    )  # fmt: skip
    _assert_one_line_and_the_log(done, "cgactl ik-benchmark", doomed_scheduler, out)


def test_dask_log_moves_every_dask_logger_to_the_file_and_back(tmp_path, caplog):
    """Inside, each record is in the file only (not at the root logger, where pytest's and any
    terminal handler are); after, the loggers are as they were."""
    import distributed  # noqa: F401  (sets up its loggers)

    path = tmp_path / "sub" / "dask.log"
    names = ("distributed", "distributed.client", "distributed.core", "tornado.application")

    def state() -> dict[str, tuple[list[logging.Handler], bool]]:
        return {n: (list(logging.getLogger(n).handlers), logging.getLogger(n).propagate)
                for n in names}  # fmt: skip

    before = state()
    with caplog.at_level(logging.INFO), dask_log(path):
        for name in names:
            logging.getLogger(name).error("record from %s", name)
    text = path.read_text()
    for name in names:
        assert f" - {name} - ERROR - record from {name}" in text
    assert caplog.records == []
    assert state() == before
    with caplog.at_level(logging.INFO):
        logging.getLogger("distributed.client").error("after the run")
    assert "after the run" not in path.read_text()
    assert [r.getMessage() for r in caplog.records] == ["after the run"]
    with pytest.raises(SchedulerUnreachableError), dask_log(path):  # a failure: restored too
        raise SchedulerUnreachableError("tcp://127.0.0.1:1", 1.0, "refused")
    assert state() == before


def test_a_second_local_cluster_says_nothing_about_taken_ports(tmp_path, capfd, recwarn):
    """With port 8787 (Dask's default HTTP port) taken, as by another run's cluster, a local
    cluster starts, computes and closes without a warning or a line on the terminal."""
    import socket

    from cgactl.studies.dask_cluster import dask_client

    taken = socket.socket()
    try:
        taken.bind(("127.0.0.1", 8787))
        taken.listen()
    except OSError:
        pass  # already taken by another cluster: the same situation
    try:
        with dask_client(workers=1, log_file=tmp_path / "dask.log") as client:
            assert client.submit(sum, [1, 2, 3]).result() == 6
    finally:
        taken.close()
    assert not [w for w in recwarn if "already in use" in str(w.message)]
    captured = capfd.readouterr()
    assert "already in use" not in captured.err and "8787" not in captured.err, captured.err


def test_a_local_workers_log_goes_to_the_file(tmp_path, capfd):
    """A record logged inside a worker process of the local cluster lands in the run's log
    file, and nothing reaches the terminal the worker inherited."""
    from cgactl.studies.dask_cluster import dask_client

    log = tmp_path / "dask.log"
    with dask_client(workers=1, log_file=log) as client:
        pids = client.run(os.getpid)
        client.run(lambda: logging.getLogger("distributed.worker").warning("probe from a worker"))
    (pid,) = pids.values()
    assert pid != os.getpid()
    text = log.read_text()
    assert f"worker {pid} - distributed.worker - WARNING - probe from a worker" in text
    assert "probe from a worker" not in capfd.readouterr().err
