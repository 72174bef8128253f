"""The IK benchmark's peers (tracik, rtb, eaik; the ik-peers extra) judge and record like every
other method: the same columns and types, a failure recorded as a failure, solutions that
Pinocchio's forward kinematics confirms; a missing package is one line naming the extra; a chain
whose peer kinematics differs from Pinocchio's is refused; a chain EAIK cannot decompose is
"n/a" with the reason."""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
from ik_fixtures import assert_reaches, pinocchio_pose, uniform
from test_ik_tasks import closed_form

from cgactl.baselines.errors import MissingDependencyError, PeerKinematicsError
from cgactl.ik import TASK_TOLERANCE
from cgactl.studies.ik_benchmark.chains import load_chain
from cgactl.studies.ik_benchmark.chunk_plan import Chunk
from cgactl.studies.ik_benchmark.chunks import run_chunk
from cgactl.studies.ik_benchmark.cli import main
from cgactl.studies.ik_benchmark.methods import METHODS
from cgactl.studies.ik_benchmark.peers import FK_TOLERANCE, PEERS, build_tracik
from cgactl.studies.ik_benchmark.primitives import FAMILIES, primitive_pose, sample_targets
from cgactl.studies.ik_benchmark.primitives import judge as primitive_judge
from cgactl.studies.ik_benchmark.protocol import COLUMNS, judge
from cgactl.studies.ik_benchmark.run import BenchmarkConfig, run_benchmark
from cgactl.studies.ik_benchmark.store import results_dir

CHAINS = ("ur5", "panda")
#: (peer, chain) pairs a peer solves (EAIK: 6R arms; panda is redundant).
SOLVED = [(m, c) for m in PEERS for c in CHAINS if (m, c) != ("eaik", "panda")]
#: and the toolbox on an arm inside a tree (its joints are not the robot's first ones).
SOLVED += [("rtb", "tiago_arm")]


def solver(method: str, chain: str, **options):
    entry = METHODS.get(method)
    return entry.build(load_chain(chain), entry.resolved(options))


def chunk(method: str, chain: str, samples: int) -> Chunk:
    options = tuple(sorted(METHODS.get(method).resolved().items()))
    return Chunk(chain, method, 0, samples, 0, 5e-3, options)


@pytest.mark.parametrize(("method", "chain"), SOLVED)
def test_a_peers_rows_have_the_columns_and_types_of_cgas(method, chain):
    ours, theirs = run_chunk(chunk("cga", chain, 3)), run_chunk(chunk(method, chain, 3))
    assert list(theirs) == list(ours) == list(COLUMNS)
    for column in COLUMNS:
        assert theirs[column].dtype == ours[column].dtype, column
        assert theirs[column].shape == ours[column].shape == (6,), column
    assert theirs["success"].dtype == bool and (theirs["method"] == method).all()


@pytest.mark.parametrize(("method", "chain"), SOLVED)
def test_a_peers_solutions_reach_the_target_by_pinocchio(method, chain):
    # TRAC-IK's budget is wall time: 200 ms keeps its success independent of a busy machine
    ik = solver(method, chain, **({"timeout_ms": 200.0} if method == "tracik" else {}))
    ikchain = load_chain(chain)
    rng = np.random.default_rng(7)
    converged = 0
    for q_target in uniform(ikchain, rng, 12):
        target = pinocchio_pose(ikchain, q_target)
        result = ik.solve(target, ikchain.mid, uniform(ikchain, rng, 20))
        verdict = judge(ikchain, target, result.q)
        if result.converged:  # its own success implies the protocol's (tracik: ε = ½ tol)
            converged += 1
            assert_reaches(ikchain, target, result.q)
            assert verdict.success
    assert converged >= 10  # the peer solves (nearly) all of these


@pytest.mark.parametrize(("method", "chain"), SOLVED)
def test_an_unreachable_target_is_a_recorded_failure(method, chain):
    ik, ikchain = solver(method, chain), load_chain(chain)
    target = pinocchio_pose(ikchain, ikchain.mid)
    target[:3, 3] += [10.0, 0.0, 0.0]  # 10 m beyond the reach of either arm
    rng = np.random.default_rng(3)
    result = ik.solve(target, ikchain.mid, uniform(ikchain, rng, 3))
    assert not result.converged
    assert result.q.shape == (ikchain.dof,) and np.isfinite(result.q).all()
    verdict = judge(ikchain, target, result.q)
    assert not verdict.success and verdict.pos_err_max > 8.0


def test_a_missing_peer_package_is_one_line_naming_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "trac_ik", None)  # import trac_ik raises ImportError
    with pytest.raises(MissingDependencyError, match=r"pip install 'cgactl\[ik-peers\]'"):
        BenchmarkConfig(robots=("ur5",), methods=("cga", "tracik"), out=tmp_path).validate()
    code = main(["--robots", "ur5", "--methods", "tracik", "--executor", "serial",
                 "--samples", "2", "--out", str(tmp_path), "--quiet"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "ik-peers" in err and "pytracik" in err
    assert "Traceback" not in err
    assert not list(tmp_path.glob("ik_results.parquet/*.parquet"))  # refused before any work


def test_a_chain_whose_peer_kinematics_differs_from_pinocchios_is_refused():
    chain = load_chain("ur5")
    model = chain.model.copy()
    moved = model.jointPlacements[3].copy()
    moved.translation = moved.translation + np.array([0.0, 0.0, 2e-6])  # 2 µm on the elbow
    model.jointPlacements[3] = moved
    perturbed = dataclasses.replace(chain, model=model)
    q = chain.mid + 0.1
    assert np.abs(perturbed.reference_pose(q) - chain.reference_pose(q)).max() > 1e-6
    with pytest.raises(PeerKinematicsError, match="chain 'ur5' differs") as info:
        build_tracik(perturbed, METHODS.get("tracik").resolved())
    assert info.value.chain == "ur5" and info.value.max_difference > 1e-6 > FK_TOLERANCE


def test_eaik_is_na_on_a_redundant_arm_and_the_ratios_are_cgas_over_the_peers(tmp_path):
    config = BenchmarkConfig(
        robots=CHAINS, methods=("cga", "eaik"), samples=3, executor="serial", out=tmp_path
    )
    [(method, chain, reason)] = config.not_applicable()
    assert (method, chain) == ("eaik", "panda") and "7 joints" in reason
    assert {(c.method, c.chain) for c in config.chunks()} == {
        ("cga", "ur5"), ("cga", "panda"), ("eaik", "ur5")
    }  # fmt: skip
    outcome = run_benchmark(config, progress=False)
    rows = {(r["chain"], r["method"], r["seed_kind"]): r for r in outcome.aggregates.rows}
    for kind in ("mid", "random"):
        na = rows[("panda", "eaik", kind)]
        assert na["solves"] == 0 and na["note"] == f"n/a: {reason}"
        assert np.isnan(na["solve_rate"]) and np.isnan(
            rows[("panda", "cga", kind)]["cga_over_eaik"]
        )
        cga, eaik = rows[("ur5", "cga", kind)], rows[("ur5", "eaik", kind)]
        assert eaik["solves"] == 3 and eaik["solve_rate"] == 1.0
        assert cga["cga_over_eaik"] == cga["mean_time_ms"] / eaik["mean_time_ms"]
        assert np.isnan(eaik["cga_over_eaik"])
    csv = (tmp_path / "ik_summary.csv").read_text().splitlines()
    assert csv[0].endswith("note,targets,cga_over_tracik,cga_over_rtb,cga_over_eaik,cga_over_nlp")
    page = (tmp_path / "index.html").read_text()
    assert "n/a: eaik on panda" in page and "cga / eaik" in page
    assert (tmp_path / "ik_time_cdf_ur5.png").exists() and (
        tmp_path / "ik_time_cdf_panda.png"
    ).exists()


def test_eaiks_analytic_solutions_are_exact_by_pinocchio():
    ik, chain = solver("eaik", "ur5"), load_chain("ur5")
    rng = np.random.default_rng(11)
    for q_target in uniform(chain, rng, 10):
        target = pinocchio_pose(chain, q_target)
        result = ik.solve(target, chain.mid, np.empty((0, chain.dof)))
        assert result.converged
        reached = pinocchio_pose(chain, result.q)
        assert np.abs(reached[:3, 3] - target[:3, 3]).max() < 1e-12
        assert np.abs(pin.log3(target[:3, :3] @ reached[:3, :3].T)).max() < 1e-12


def tracik_tasks(chain: str, **options):
    entry = METHODS.get("tracik")
    return entry.build_tasks(load_chain(chain), entry.resolved(options))


@pytest.mark.parametrize("family", FAMILIES)
def test_tracik_on_a_random_full_pose_completing_a_primitive_holds_by_pinocchio(family):
    # TRAC-IK's budget is wall time: 200 ms keeps its success independent of a busy machine
    ik, chain = tracik_tasks("ur5", timeout_ms=200.0), load_chain("ur5")
    converged = 0
    for sample in range(6):
        _, targets, rng = sample_targets(chain, 0, sample)
        target = targets[family]
        pose = primitive_pose(target, rng)
        result = ik.solve_tasks(pose, chain.mid, np.empty((0, chain.dof)))
        verdict = primitive_judge(chain, target, result.q)
        if result.converged:  # its own success meets the primitive (ε scaled to 1e-6)
            converged += 1
            assert verdict.success
        if verdict.success:  # the full pose reached, and the primitive by the test's geometry
            assert np.abs(closed_form(chain, target, result.q)).max() <= TASK_TOLERANCE
            assert np.abs(pinocchio_pose(chain, result.q) - pose).max() <= 1e-5
    assert converged >= 5


def test_tracik_on_primitives_records_cgas_columns_and_the_report_lists_the_family(tmp_path):
    out = tmp_path / "prim"
    config = BenchmarkConfig(robots=("ur5",), methods=("cga", "tracik"), samples=2,
                             executor="serial", out=out, targets="primitives")  # fmt: skip
    outcome = run_benchmark(config, progress=False, report=True)
    frame = pd.read_parquet(results_dir(out))
    assert list(frame.columns) == list(COLUMNS)
    ours, theirs = frame[frame["method"] == "cga"], frame[frame["method"] == "tracik"]
    assert len(theirs) == len(ours) == 3 * 2 * 2  # families × samples × seed kinds
    assert (theirs.dtypes == ours.dtypes).all()
    rows = [r for r in outcome.aggregates.rows if r["method"] == "tracik"]
    assert {r["targets"] for r in rows} == set(FAMILIES)
    assert all(r["note"] == METHODS.get("tracik").tasks_doc for r in rows)
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "<th class=text rowspan=2>targets</th>" in page
    for family in FAMILIES:
        assert f"<td class=text>ur5</td><td>6</td><td class=text>{family}</td>" in page
    assert "TRAC-IK on a random full pose completing the primitive" in page
