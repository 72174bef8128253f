"""studies.ik_benchmark: the protocol's sampling, the chains, the method registry, results that do
not depend on the executor or the number of workers, resuming after SIGKILL, a worker killed
mid-run, the progress lines, the short run of the paper report, and every bad input."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from numpy.random import PCG64, Generator

from cgactl.errors import InvalidInputError, UnknownNameError
from cgactl.studies.ik_benchmark.chains import arm_names, load_chain
from cgactl.studies.ik_benchmark.cli import main
from cgactl.studies.ik_benchmark.methods import METHODS
from cgactl.studies.ik_benchmark.protocol import COLUMNS, sample_starts, target_configurations
from cgactl.studies.ik_benchmark.run import BenchmarkConfig, run_benchmark, run_short_benchmark
from cgactl.studies.ik_benchmark.store import computed_log, partition_path, results_dir

ROOT = Path(__file__).resolve().parents[1]
EXACT = [c for c in COLUMNS if c not in ("time_s", "within_timeout")]
KEY = ["chain", "method", "seed_kind", "sample"]


def results(out: Path) -> pd.DataFrame:
    frame = pd.read_parquet(results_dir(out))
    return frame.sort_values(KEY).reset_index(drop=True)


def assert_same_rows(a: Path, b: Path) -> None:
    """Every column but the times is identical, bit for bit."""
    left, right = results(a), results(b)
    assert len(left) == len(right) > 0
    for column in EXACT:
        assert left[column].equals(right[column]), column


# ------------------------------------------------------------------------- protocol, chains
def test_targets_of_any_sample_range_equal_the_chains_single_generator():
    chain = load_chain("panda")
    full = Generator(PCG64(42)).random((90, chain.dof))
    expected = chain.sample_lower + (chain.sample_upper - chain.sample_lower) * full[37:90]
    got = target_configurations(chain, 42, 37, 90)
    assert got.tobytes() == expected.tobytes()


def test_sample_starts_depend_on_the_sample_only_and_share_restart_rows():
    chain = load_chain("ur5")
    seed_a, rows_a = sample_starts(chain, 0, 17, 20)
    seed_b, rows_b = sample_starts(chain, 0, 17, 5)
    assert seed_a.tobytes() == seed_b.tobytes()
    assert rows_a[:5].tobytes() == rows_b.tobytes()  # a smaller budget uses the first rows
    other, _ = sample_starts(chain, 0, 18, 5)
    other_chain, _ = sample_starts(load_chain("ur3"), 0, 17, 5)
    assert not np.array_equal(seed_a, other) and not np.array_equal(seed_a, other_chain)
    assert np.all(rows_a >= chain.sample_lower) and np.all(rows_a <= chain.sample_upper)


def test_every_arm_chain_loads_and_its_cga_kinematics_match_pinocchio():
    names = arm_names()
    assert len(names) >= 12
    rng = np.random.default_rng(0)
    for name in names:
        chain = load_chain(name)
        assert chain.dof >= 5
        for _ in range(5):
            q = chain.sample_lower + (chain.sample_upper - chain.sample_lower) * rng.random(
                chain.dof
            )
            np.testing.assert_allclose(chain.chain.pose(q), chain.reference_pose(q), atol=1e-12)


def test_the_method_registry_holds_the_methods_with_their_budgets():
    assert METHODS.names() == ["cga", "eaik", "nlp", "pink", "pinocchio", "qp", "rtb", "tracik"]
    for name, entry in METHODS.items():
        assert entry.doc and entry.chunk_samples > 0
        # tracik restarts on its own until its timeout, eaik is analytic: no restart rows
        restarts = entry.resolved()["restarts"]
        assert restarts == 0 if name in ("eaik", "tracik") else restarts > 0
    assert METHODS.get("cga").resolved({"restarts": 7})["restarts"] == 7
    with pytest.raises(InvalidInputError, match="unknown option"):
        METHODS.get("cga").resolved({"speed": 1})
    with pytest.raises(InvalidInputError, match="must be a whole number"):
        METHODS.get("cga").resolved({"restarts": 2.5})
    with pytest.raises(InvalidInputError, match="must be ≥ 1"):
        METHODS.get("pink").resolved({"patience": 0})
    with pytest.raises(UnknownNameError, match="valid choices: cga, eaik, nlp, pink, pinocchio"):
        METHODS.get("kdl")


def test_a_runs_option_overrides_reach_its_chunks_and_report(tmp_path: Path) -> None:
    from cgactl.studies.ik_benchmark.run import config_facts

    config = BenchmarkConfig(
        robots=("ur5",), methods=("cga", "nlp"), samples=3, out=tmp_path,
        options_by_method=(("nlp", (("jit", 0), ("restarts", 2))),),
    )  # fmt: skip
    config.validate()
    options = {c.method: dict(c.options) for c in config.chunks()}
    assert options["nlp"] == {"iterations": 30, "jit": 0, "restarts": 2}
    assert options["cga"] == METHODS.get("cga").resolved()
    assert dict((m, o) for m, _, o in config_facts(config)["methods"])["nlp"]["jit"] == 0
    bad = BenchmarkConfig(robots=("ur5",), methods=("cga",), samples=3, out=tmp_path,
                          options_by_method=(("cga", (("speed", 1),)),))  # fmt: skip
    with pytest.raises(InvalidInputError, match="unknown option 'speed'"):
        bad.validate()


# ------------------------------------------------------------------- executors and workers
SMALL = {"robots": ("ur5", "kinova"), "methods": ("cga", "pinocchio"), "samples": 200}


@pytest.fixture(scope="module")
def small_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    runs = {}
    for label, extra in (
        ("serial", {"executor": "serial"}),
        ("dask2", {"executor": "dask", "workers": 2}),
        ("dask1", {"executor": "dask", "workers": 1}),
    ):
        out = tmp_path_factory.mktemp(label)
        runs[label] = run_benchmark(BenchmarkConfig(out=out, **SMALL, **extra), progress=False)
    return runs


@pytest.mark.processes
@pytest.mark.xdist_group("ik_small_runs")  # one worker runs the fixture
def test_serial_and_dask_give_identical_rows(small_runs: dict[str, Any]) -> None:
    assert_same_rows(small_runs["serial"].config.out, small_runs["dask2"].config.out)
    frame = results(small_runs["serial"].config.out)
    assert len(frame) == 2 * 2 * 2 * 200  # chains × methods × seed kinds × samples
    assert frame["success"].mean() > 0.9


@pytest.mark.processes
@pytest.mark.xdist_group("ik_small_runs")  # one worker runs the fixture
def test_one_or_two_workers_give_the_same_table(small_runs: dict[str, Any]) -> None:
    assert_same_rows(small_runs["dask1"].config.out, small_runs["dask2"].config.out)
    timeless = (
        "solves",
        "solve_rate",
        "pos_err_p50",
        "pos_err_p98",
        "rot_err_p50",
        "rot_err_p98",
        "mean_iterations",
        "mean_restarts",
    )
    for one, two in zip(
        small_runs["dask1"].aggregates.rows, small_runs["dask2"].aggregates.rows, strict=True
    ):
        assert {k: one[k] for k in timeless} == {k: two[k] for k in timeless}
    csv = pd.read_csv(small_runs["dask1"].summary_csv)
    assert len(csv) == 2 * 2 * 2 and set(csv["method"]) == {"cga", "pinocchio"}


@pytest.mark.processes
def test_a_worker_killed_mid_run_has_its_chunks_rerun(tmp_path: Path) -> None:
    from distributed import default_client

    killed: list[int] = []

    def kill_a_busy_worker(chunk: Any) -> None:
        if killed:
            return
        client = default_client()
        busy = {addr: keys for addr, keys in client.processing().items() if keys}
        assert busy, "no worker was processing a chunk"
        pids = client.run(os.getpid)
        address = max(busy, key=lambda a: len(busy[a]))
        killed.append(pids[address])
        os.kill(pids[address], signal.SIGKILL)

    config = BenchmarkConfig(
        robots=("ur5", "panda", "ur10"),
        methods=("cga",),
        samples=6000,
        executor="dask",
        workers=2,
        out=tmp_path / "dask",
    )
    outcome = run_benchmark(config, progress=False, on_chunk=kill_a_busy_worker)
    assert killed
    assert all(partition_path(config.out, c).exists() for c in outcome.chunks)
    assert len(outcome.chunks) == 9
    reference = BenchmarkConfig(
        robots=config.robots,
        methods=config.methods,
        samples=6000,
        executor="serial",
        out=tmp_path / "serial",
    )
    run_benchmark(reference, progress=False, report=False)
    assert_same_rows(config.out, reference.out)


# ------------------------------------------------------------------------------ resuming
@pytest.mark.processes
def test_sigkill_then_rerun_computes_only_the_missing_chunks(tmp_path: Path) -> None:
    out = tmp_path / "killed"
    command = [
        sys.executable,
        "-m",
        "cgactl.studies.ik_benchmark",
        "--robots",
        "ur5",
        "--methods",
        "cga",
        "--samples",
        "8000",
        "--executor",
        "serial",
        "--quiet",
        "--out",
        str(out),
    ]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        command,
        cwd=ROOT,
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 120
    while not (results_dir(out).exists() and any(results_dir(out).glob("*.parquet"))):
        assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
        assert time.monotonic() < deadline
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    logged = computed_log(out)
    config = BenchmarkConfig(robots=("ur5",), methods=("cga",), samples=8000, executor="serial")
    chunks = config.chunks()
    plan = [c.name for c in chunks]
    # what is on disk is what a rerun keeps (the log line follows its partition, so a kill
    # between the two leaves a partition the log does not name yet)
    first = [c.name for c in chunks if partition_path(out, c).exists()]
    assert 1 <= len(first) < len(plan) == 4
    assert set(logged) <= set(first)
    finished = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, timeout=300)
    assert finished.returncode == 0, finished.stderr.decode()
    second = computed_log(out)[len(logged) :]
    assert sorted(second) == sorted(set(plan) - set(first))  # only the missing chunks ran
    assert not list(results_dir(out).glob(".*"))  # no temporary file left
    uninterrupted = tmp_path / "whole"
    run_benchmark(
        BenchmarkConfig(
            robots=("ur5",), methods=("cga",), samples=8000, executor="serial", out=uninterrupted
        ),
        progress=False,
        report=False,
    )
    assert_same_rows(out, uninterrupted)


# ------------------------------------------------------------------ command line, progress
def test_progress_is_plain_lines_when_stdout_is_not_a_terminal(tmp_path, capsys):
    code = main(
        [
            "--robots",
            "so100",
            "--methods",
            "cga",
            "--samples",
            "50",
            "--executor",
            "serial",
            "--out",
            str(tmp_path),
        ]
    )
    printed = capsys.readouterr().out
    assert code == 0
    assert "ik-benchmark: 1/1 chunks, 100 solves" in printed
    assert "\x1b" not in printed and "\r" not in printed
    assert (tmp_path / "index.html").exists() and (tmp_path / "ik_summary.csv").exists()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--robots", "ur5,nope"], "unknown robot 'nope'; valid choices: baxter_left_arm"),
        (["--methods", "cga,kdl"], "unknown IK method 'kdl'; valid choices: cga, eaik, nlp"),
        (["--samples", "0"], "--samples: must be > 0, got 0"),
        (["--samples", "-3"], "--samples: must be > 0, got -3"),
        (["--timeout-ms", "0"], "--timeout-ms: must be a finite number > 0, got 0"),
        (["--timeout-ms", "-1"], "--timeout-ms: must be a finite number > 0, got -1"),
        (["--workers", "0"], "--workers: must be > 0, got 0"),
        (["--executor", "threads"], "invalid choice: 'threads'"),
        (["--samples-of", "nlp"], "--samples-of: expected METHOD=N, got 'nlp'"),
        (["--samples-of", "nlp=0"], "--samples-of: must be > 0, got 0"),
        (["--samples-of", "kdl=5"], "unknown IK method 'kdl'; valid choices: cga, eaik, nlp"),
        (
            ["--methods", "cga", "--samples-of", "nlp=5"],
            "a sample count is given for 'nlp', which this run does not have (methods: cga)",
        ),
    ],
)
def test_bad_input_is_a_clear_message_and_exit_status_2(tmp_path, capsys, args, message):
    executor = [] if "--executor" in args else ["--executor", "serial"]
    code = main([*args, *executor, "--out", str(tmp_path), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err
    assert "Traceback" not in err


@pytest.mark.processes
def test_an_unreachable_scheduler_is_reported_within_10_s(tmp_path, capsys):
    start = time.monotonic()
    code = main(
        [
            "--robots",
            "ur5",
            "--methods",
            "cga",
            "--samples",
            "10",
            "--scheduler",
            f"tcp://127.0.0.1:{free_port()}",
            "--out",
            str(tmp_path),
            "--quiet",
        ]
    )
    elapsed = time.monotonic() - start
    err = capsys.readouterr().err
    assert code == 2 and elapsed < 10.0
    assert "no Dask scheduler answered at tcp://127.0.0.1:" in err


def test_a_failing_method_ends_the_run_with_the_chunk_named_and_keeps_the_rest(tmp_path, capsys):
    from cgactl.studies.ik_benchmark.methods import IKMethod
    from cgactl.studies.methods import Option

    def broken(chain: Any, options: Any) -> Any:
        raise RuntimeError("solver exploded")

    METHODS.register(
        "broken", IKMethod("raises", broken, (Option("restarts", "number", 1, ""),), 10)
    )
    try:
        code = main(
            [
                "--robots",
                "ur5",
                "--methods",
                "cga,broken",
                "--samples",
                "10",
                "--executor",
                "serial",
                "--quiet",
                "--out",
                str(tmp_path),
            ]
        )
    finally:
        del METHODS._entries["broken"]
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "chunk ur5__broken__00000000-00000010__" in err and "solver exploded" in err
    assert len(list(results_dir(tmp_path).glob("ur5__cga__*.parquet"))) == 1


def test_the_library_refuses_bad_configurations():
    for bad in (
        {"samples": 0},
        {"samples": -1},
        {"timeout_s": 0.0},
        {"timeout_s": -1e-3},
        {"samples_by_method": (("nlp", 0),)},
        {"robots": ()},
        {"workers": 0},
    ):
        with pytest.raises(InvalidInputError):
            BenchmarkConfig(**bad).validate()  # type: ignore[arg-type]


# ---------------------------------------------------------------------- paper report's run
def test_the_short_run_gives_the_report_page_and_the_summary_table(tmp_path):
    outcome = run_short_benchmark(
        tmp_path, samples=6, nlp_samples=2, robots=("so100",), executor="serial"
    )
    assert outcome.index == tmp_path / "index.html" and outcome.index.exists()
    solves = {(r["method"], r["seed_kind"]): r["solves"] for r in outcome.aggregates.rows}
    assert solves == {
        (m, k): 2 if m == "nlp" else 6 for m in METHODS.names() for k in ("mid", "random")
    }


ARGS = ["--robots", "so100", "--methods", "cga,pinocchio", "--samples", "6", "--samples-of",
        "pinocchio=2", "--executor", "serial", "--quiet"]  # fmt: skip


def test_samples_of_gives_one_method_the_first_n_of_the_same_sequence(tmp_path, capsys):
    """And the page's header: this invocation's wall time with the chunks it computed, and the
    solves' own time, the same on a rerun that computes nothing."""
    import pandas as pd

    code = main([*ARGS, "--out", str(tmp_path)])
    assert code == 0, capsys.readouterr().err
    summary = pd.read_csv(tmp_path / "ik_summary.csv")
    solves = {(r.method, r.seed_kind): r.solves for r in summary.itertuples()}
    assert solves == {(m, k): 2 if m == "pinocchio" else 6
                      for m in ("cga", "pinocchio") for k in ("mid", "random")}  # fmt: skip
    rows = pd.read_parquet(results_dir(tmp_path))
    cga, pin = (
        rows[rows.method == m].sort_values(["seed_kind", "sample"]) for m in ("cga", "pinocchio")
    )
    first = cga[cga["sample"] < 2]
    # the same sample indices, so the same targets (their generator depends on the index only)
    assert (
        first[["seed_kind", "sample"]].values.tolist()
        == pin[["seed_kind", "sample"]].values.tolist()
    )
    page = (tmp_path / "index.html").read_text()
    assert "wall time of this invocation" in page and "2 of 2 chunks computed now" in page
    solving = float(np.sum(rows["time_s"]))  # the solves' own time, from the rows
    assert f"summed over every row: {solving:.1f} s" in page
    assert main([*ARGS, "--out", str(tmp_path)]) == 0  # a rerun reuses every chunk
    again = (tmp_path / "index.html").read_text()
    assert "0 of 2 chunks computed now" in again and f"every row: {solving:.1f} s" in again
