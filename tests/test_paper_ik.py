"""``cgactl study run paper`` runs the IK benchmark's short run and puts it in the report.

The shipped studies are replaced by one stand-in study and the short run's plan by a tiny one
(two chains, two methods), so the test exercises the wiring: the section's numbers equal those
recomputed from the Parquet rows, a rerun reuses every partition, the full run is linked when it
exists under the same output root, and ``--no-ik`` skips it.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from cgactl.studies import cli as studies_cli
from cgactl.studies.ik_benchmark import paper
from cgactl.studies.ik_benchmark.paper import MethodPlan
from cgactl.studies.ik_benchmark.store import LOG_FILE, RESULTS_DIR
from tests.study_fixtures import write_study

CASE_FN = "tests.study_fixtures:standin_case"
PLAN = {"cga": MethodPlan(12, ("paper_arm", "ur5")), "pinocchio": MethodPlan(3, ("ur5",))}


@pytest.fixture
def paper_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    study = write_study(tmp_path, name="standin", duration=0.2)
    monkeypatch.setattr(studies_cli, "study_files", lambda targets: [study])
    monkeypatch.setattr(paper, "PAPER_PLAN", PLAN)

    def run(out: Path, *extra: str) -> int:
        argv = ["study", "run", "paper", "--out", str(out), "--jobs", "1", "--workers", "1",
                "--quiet", "--case-fn", CASE_FN, *extra]  # fmt: skip
        return studies_cli.main(argv)

    return run


def _rows(out: Path) -> pd.DataFrame:
    return pd.read_parquet(out / "ik_short" / RESULTS_DIR)


@pytest.mark.processes
def test_the_paper_report_has_the_short_ik_table_from_the_parquet_rows(tmp_path, paper_run):  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    assert paper_run(out, "--executor", "dask") == 0  # cases and short run on one local cluster
    rows = _rows(out)
    counts = rows.groupby(["chain", "method"]).size().to_dict()
    assert counts == {("paper_arm", "cga"): 24, ("ur5", "cga"): 24, ("ur5", "pinocchio"): 6}
    page = (out / "index.html").read_text()
    section = page[page.index('<h2 id="ik-benchmark">') :]
    section = section[: section.index("<h2", 10)]
    for (chain, method, kind), group in rows.groupby(["chain", "method", "seed_kind"]):
        if kind == "mid":
            assert f"{100.0 * group['success'].mean():.2f}" in section, (chain, method)
    assert "<b>cga</b>: N = 12 per chain on every chain" in section
    assert "<b>pinocchio</b>: N = 3 per chain on ur5 — 3 × 2 seeds × 1 chains × ~3.5 ms" in section
    assert "href='ik_short/index.html'" in section
    assert "full benchmark: not run under this output root" in section
    assert (out / "ik_short" / "index.html").exists()
    assert (out / "ik_short" / "ik_summary.csv").exists()
    assert sorted(p.name for p in (out / "standin" / "cases").glob("*.json")) == [
        "cga.json", "pinocchio.json", "qp.json"
    ]  # fmt: skip


@pytest.mark.processes
def test_a_rerun_reuses_the_partitions_and_links_the_full_run(tmp_path, paper_run):  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    assert paper_run(out) == 0
    log = (out / "ik_short" / LOG_FILE).read_text().splitlines()
    before = _rows(out)
    (out / "ik").mkdir()
    (out / "ik" / "index.html").write_text("<html>the full run</html>")
    assert paper_run(out) == 0
    assert (out / "ik_short" / LOG_FILE).read_text().splitlines() == log  # nothing recomputed
    pd.testing.assert_frame_equal(_rows(out), before)
    page = (out / "index.html").read_text()
    assert "0 chunks computed in this run, 3 reused" in page
    assert "<a href='ik/index.html'>full benchmark</a>" in page


def test_no_ik_skips_the_short_run(tmp_path, paper_run):  # type: ignore[no-untyped-def]
    out = tmp_path / "out"
    assert paper_run(out, "--no-ik") == 0
    assert not (out / "ik_short").exists()
    assert 'id="ik-benchmark"' not in (out / "index.html").read_text()


#: Columns that are wall times (the rest depend only on the chunk, not on where it ran).
WALL_COLUMNS = ["time_s", "within_timeout"]


@pytest.mark.processes
def test_on_the_cases_pool_the_short_run_gives_the_rows_of_the_dask_run(tmp_path, paper_run):  # type: ignore[no-untyped-def]
    pooled, dask = tmp_path / "pooled", tmp_path / "dask"
    assert paper_run(pooled, "--jobs", "2") == 0  # local executor: one pool for both
    assert paper_run(dask, "--executor", "dask") == 0
    keys = ["chain", "method", "seed_kind", "sample"]
    a, b = (
        _rows(o).drop(columns=WALL_COLUMNS).sort_values(keys).reset_index(drop=True)
        for o in (pooled, dask)
    )
    pd.testing.assert_frame_equal(a, b)
    assert len(a) == 54
    page = (pooled / "index.html").read_text()
    assert "3 chunks computed in this run, 0 reused" in page
    assert "of worker time, on the study cases' pool" in page
    assert "local process pool" in (pooled / "ik_short" / "index.html").read_text()
