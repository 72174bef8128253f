"""Study cases on dask.distributed: the same results as the local process pool, bit for bit.

One ``LocalCluster`` of 2 worker processes serves the module; a small real study (the paper arm
on a circle, the three method kinds) runs through ``cgactl study run --executor dask`` and
through the local executor, and every metric, every saved array and the summary table must be
identical. Also: resuming on dask computes only what is missing, and an unreachable scheduler
is a clear message, not a hang.
"""

from __future__ import annotations

import math
import socket
import time
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np
import pytest

from cgactl.reports.tables import summary_frame
from cgactl.studies.cases import run_case
from cgactl.studies.cli import main
from cgactl.studies.executors import ExecutorOptions, make_executor
from cgactl.studies.runner import StudyOutcome, run_study
from cgactl.studies.spec import load_study

STUDY = """
name = "small"
conventions = "step k sees ref(t_k); the feed-forward enters inside the law (ZOH)"
robot = "paper_arm"
dt = 0.001
duration = 0.4
transient = 0.1
store_every = 5
metrics = ["position_max", "position_rms_ss", "orientation_max", "peak_qdot"]
replay = false
[reference]
type = "circle"
[[methods]]
name = "cga"
kind = "cga"
k1 = 3.0
[[methods]]
name = "pinocchio"
kind = "pinocchio"
k1 = 3.0
[[methods]]
name = "qp"
kind = "qp"
k1 = 3.0
[[methods]]
name = "cga_soft"
kind = "cga"
k1 = 1.5
"""


@pytest.fixture(scope="module")
def scheduler() -> Iterator[str]:
    from distributed import LocalCluster

    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
        host="127.0.0.1",
        env={"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"},
    )  # fmt: skip
    try:
        yield str(cluster.scheduler_address)
    finally:
        cluster.close()


def _study(directory: Path) -> Path:
    path = directory / "small.toml"
    path.write_text(STUDY)
    return path


STUDY_METRICS = ["position_max", "position_rms_ss", "orientation_max", "peak_qdot"]


def _untimed(metrics: Mapping[str, float | None]) -> dict[str, float | None]:
    """Every metric but the wall times of the control step (they depend on the machine)."""
    return {k: v for k, v in metrics.items() if not k.startswith("compute_time")}


def _cli(study: Path, out: Path, *extra: str) -> int:
    return main(["study", "run", str(study), "--out", str(out), "--no-report", "--quiet", *extra])


def _outcome(study: Path, out: Path) -> StudyOutcome:
    """The finished outcome read back (every case reused: nothing is computed)."""
    outcome = run_study(load_study(study), out, case_fn=_never, jobs=1, progress=False)
    assert outcome.computed == [] and outcome.missing == []
    return outcome


def _never(case, progress):  # type: ignore[no-untyped-def]
    raise AssertionError(f"case {case.name} was computed again")


@pytest.mark.processes
@pytest.mark.xdist_group("study_dask_cluster")  # one cluster
def test_dask_gives_the_local_executors_summary_bit_for_bit(tmp_path: Path, scheduler: str) -> None:
    study = _study(tmp_path)
    assert _cli(study, tmp_path / "dask", "--executor", "dask", "--scheduler", scheduler) == 0
    assert _cli(study, tmp_path / "local", "--executor", "local", "--jobs", "2") == 0
    on_dask, local = _outcome(study, tmp_path / "dask"), _outcome(study, tmp_path / "local")
    names = ["cga", "cga_soft", "pinocchio", "qp"]
    assert sorted(on_dask.records) == sorted(local.records) == names
    for name, record in local.records.items():
        other = on_dask.records[name]
        assert record.status == other.status == "ok"
        assert record.fingerprint == other.fingerprint
        metrics, dask_metrics = _untimed(record.metrics), _untimed(other.metrics)
        assert metrics == dask_metrics  # the same floats, bit for bit
        assert len(metrics) > 10 and all(math.isfinite(metrics[m]) for m in STUDY_METRICS)
        arrays, others = record.arrays(), other.arrays()
        assert arrays.keys() == others.keys()
        for key, value in arrays.items():
            np.testing.assert_array_equal(value, others[key], err_msg=f"{name} {key}")
    frame, dask_frame = summary_frame(local), summary_frame(on_dask)
    assert frame.equals(dask_frame)
    assert frame.loc["cga", "position_rms_ss"] != frame.loc["cga_soft", "position_rms_ss"]


@pytest.mark.processes
@pytest.mark.xdist_group("study_dask_cluster")  # one cluster
def test_dask_resumes_with_the_missing_cases_only(tmp_path: Path, scheduler: str) -> None:
    study = _study(tmp_path)
    executor = make_executor("dask", ExecutorOptions(scheduler=scheduler))
    out = tmp_path / "out"
    first = run_study(load_study(study), out, case_fn=_partial, executor=executor, progress=False)
    assert sorted(first.computed) == ["cga", "cga_soft", "pinocchio", "qp"]
    assert first.records["qp"].status == "failed"
    assert "stand-in failure of qp" in first.records["qp"].reason
    log = (out / "small" / "run.log").read_text().splitlines()
    again = run_study(
        load_study(study), out, case_fn=run_case, executor=executor, retry_failed=True,
        progress=False,
    )  # fmt: skip
    assert again.computed == ["qp"] and sorted(again.reused) == ["cga", "cga_soft", "pinocchio"]
    assert again.records["qp"].status == "ok"
    rerun_log = (out / "small" / "run.log").read_text().splitlines()[len(log) :]
    assert [line.split()[1] for line in rerun_log] == ["qp"]
    assert not list((out / "small" / "cases").glob(".*.tmp"))


def _partial(case, progress):  # type: ignore[no-untyped-def]
    """The real case function, except that qp fails (as a case that raises on a worker)."""
    if case.method.kind == "qp":
        raise RuntimeError(f"stand-in failure of {case.name}")
    return run_case(case, progress)


@pytest.mark.processes
def test_an_unreachable_scheduler_is_a_clear_message_within_10_s(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = int(s.getsockname()[1])
    start = time.monotonic()
    code = _cli(_study(tmp_path), tmp_path / "out", "--executor", "dask", "--scheduler",
                f"tcp://127.0.0.1:{port}")  # fmt: skip
    elapsed = time.monotonic() - start
    err = capsys.readouterr().err
    assert code == 2 and elapsed < 10.0
    assert f"no Dask scheduler answered at tcp://127.0.0.1:{port}" in err
    assert "Traceback" not in err
