"""The benchmark's primitive target family (``--targets primitives``): the chunks it plans, the
rows it records (the same columns as the pose protocol, each row re-judged here by Pinocchio in
closed form), a full-pose method refused with the reason, and the pose chunks' names and
fingerprints unchanged by the new field."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_ik_tasks import closed_form

from cgactl.errors import InvalidInputError
from cgactl.ik import TASK_TOLERANCE, CgaIK
from cgactl.studies.ik_benchmark.chains import load_chain
from cgactl.studies.ik_benchmark.chunk_plan import Chunk, plan_chunks
from cgactl.studies.ik_benchmark.primitives import (
    FAMILIES,
    judge,
    primitive_pose,
    residuals,
    sample_targets,
)
from cgactl.studies.ik_benchmark.protocol import COLUMNS
from cgactl.studies.ik_benchmark.run import BenchmarkConfig, run_benchmark
from cgactl.studies.ik_benchmark.store import read_columns, results_dir


def test_pose_chunks_keep_their_names_and_primitive_chunks_name_their_family():
    pose = Chunk("ur5", "cga", 0, 10, 0, 5e-3, (("iterations", 40), ("restarts", 200)))
    assert pose.name == "ur5__cga__00000000-00000010__" + pose.fingerprint()
    assert pose.fingerprint() == "ee746fdacdf8"  # its value before target families existed
    chunks = plan_chunks(["ur5"], ["cga"], {"cga": 10}, 0, 5e-3, targets="primitives")
    assert [c.targets for c in chunks] == list(FAMILIES)
    assert len({c.fingerprint() for c in chunks}) == 3
    with pytest.raises(InvalidInputError, match="full poses only"):
        plan_chunks(["ur5"], ["qp"], {"qp": 10}, 0, 5e-3, targets="primitives")
    with pytest.raises(InvalidInputError, match="targets"):
        plan_chunks(["ur5"], ["cga"], {"cga": 10}, 0, 5e-3, targets="planes")


def test_a_method_revision_gives_new_partitions_and_revision_0_keeps_the_old_names(
    monkeypatch: pytest.MonkeyPatch,
):
    """A method whose code changed its results raises its revision: its chunks get new
    fingerprints, so a rerun into the same output recomputes them instead of reusing rows."""
    import dataclasses

    from cgactl.studies.ik_benchmark.methods import METHODS

    options = (("iterations", 40), ("restarts", 200))
    old = Chunk("ur5", "cga", 0, 10, 0, 5e-3, options)
    assert Chunk("ur5", "cga", 0, 10, 0, 5e-3, options, "pose", 0).fingerprint() == "ee746fdacdf8"
    revised = Chunk("ur5", "cga", 0, 10, 0, 5e-3, options, "pose", 1)
    assert revised.fingerprint() not in (old.fingerprint(), "ee746fdacdf8")
    entry = METHODS.get("qp")
    monkeypatch.setitem(METHODS._entries, "qp", dataclasses.replace(entry, revision=3))
    (planned,) = plan_chunks(["ur5"], ["qp"], {"qp": 1}, 0, 5e-3)
    assert planned.revision == 3
    assert planned.fingerprint() != dataclasses.replace(planned, revision=0).fingerprint()


def test_a_primitive_run_records_the_columns_and_every_row_holds_by_pinocchio(tmp_path: Path):
    out = tmp_path / "prim"
    config = BenchmarkConfig(robots=("ur5",), methods=("cga", "pinocchio"), samples=3,
                             executor="serial", out=out, targets="primitives")  # fmt: skip
    outcome = run_benchmark(config, progress=False, report=False)
    frame = pd.read_parquet(results_dir(out))
    assert list(frame.columns) == list(COLUMNS)
    assert len(frame) == 2 * 3 * 3 * 2  # methods × families × samples × seed kinds
    assert frame["success"].all()
    assert {r["targets"] for r in outcome.aggregates.rows} == set(FAMILIES)
    # the cga rows again: the same deterministic solves, judged here by Pinocchio
    chain = load_chain("ur5")
    solver = CgaIK(chain.chain, lower=chain.lower, upper=chain.upper, iterations=40)
    span = chain.sample_upper - chain.sample_lower
    for chunk in [c for c in outcome.chunks if c.method == "cga"]:
        data = read_columns(out, [chunk], ["sample", "seed_kind", "pos_err_max", "rot_err_max"])
        for k in np.flatnonzero(data["seed_kind"] == "mid"):
            _, targets, rng = sample_targets(chain, 0, int(data["sample"][k]))
            starts = chain.sample_lower + span * rng.random((201, chain.dof))
            target = targets[chunk.targets]
            result = solver.solve_tasks(target.tasks(), chain.mid, starts[1:])
            assert np.abs(closed_form(chain, target, result.q)).max() <= TASK_TOLERANCE
            verdict = judge(chain, target, result.q)
            assert data["pos_err_max"][k] == verdict.metres_max
            assert data["rot_err_max"][k] == verdict.unitless_max


def test_the_judge_and_the_pose_hook():
    chain = load_chain("panda")
    q, targets, rng = sample_targets(chain, 0, 1)
    for target in targets.values():
        assert judge(chain, target, q).success  # the drawn q satisfies its own targets
        np.testing.assert_allclose(
            np.abs(residuals(chain, target, chain.reference_pose(q))),
            np.abs(closed_form(chain, target, q)), atol=1e-12,
        ) if target.family == "pen" else None  # fmt: skip
        pose = primitive_pose(target, rng)
        np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
        # the pose satisfies the target (its tool is the tip frame's origin and z axis)
        x, n = pose[:3, 3], pose[:3, 2]
        fake = np.eye(4)
        fake[:3, :3], fake[:3, 3] = pose[:3, :3], x
        assert np.abs(residuals(chain, target, fake)).max() <= 1e-12
        assert np.allclose(n, target.direction)
    assert not judge(chain, targets["pen"], np.full(chain.dof, np.nan)).success


def test_the_primitive_run_defaults_to_every_method_with_a_task_solver(capsys):
    """``--targets primitives`` without ``--methods`` runs the methods that solve primitives
    (the registry's task solvers), and a full-pose-only method is refused with their names."""
    from cgactl.studies.ik_benchmark.cli import main, methods_for
    from cgactl.studies.ik_benchmark.methods import METHODS

    solving = tuple(n for n, e in METHODS.items() if e.build_tasks is not None)
    assert methods_for("primitives") == solving and {"cga", "nlp", "pinocchio"} <= set(solving)
    assert methods_for("pose") == tuple(METHODS.names())
    assert main(["--targets", "primitives", "--methods", "eaik", "--samples", "1",
                 "--robots", "ur5", "--executor", "serial", "--quiet"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "'eaik' solves full poses only" in err and f"({', '.join(solving)})" in err
