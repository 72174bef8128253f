"""Report files: summary tables with the study's columns, figures, index links and claims."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from cgactl.reports.figures import write_figures
from cgactl.reports.index import write_report
from cgactl.reports.paper_claims import NOT_RUN, paper_claims
from cgactl.reports.tables import Q_DIFF, column_label, summary_frame, to_markdown, write_tables
from cgactl.studies.runner import StudyOutcome, run_study
from cgactl.studies.spec import expand_cases, load_study
from tests.study_fixtures import standin_arrays, standin_case, write_study

METRICS = ["position_max", "position_rms_ss", "decay_rate", "peak_qdot"]


@pytest.fixture(scope="module")
def outcome(tmp_path_factory: pytest.TempPathFactory) -> StudyOutcome:
    tmp = tmp_path_factory.mktemp("reports")
    extra = '[[methods]]\nname = "broken"\nkind = "cga"\n'
    extra += '[[methods]]\nname = "same_law"\nkind = "pinocchio"\nk1 = 1.0\n'
    study = load_study(write_study(tmp, duration=0.2, extra=extra))
    return run_study(study, tmp / "out", case_fn=standin_case, jobs=1, progress=False)


def test_summary_table_has_a_row_per_case_and_the_study_metrics(outcome: StudyOutcome) -> None:
    paths = write_tables(outcome, outcome.study_dir)
    with open(paths["csv"], newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["case", "kind", "status", "path", *METRICS, Q_DIFF]
    by_case = {row["case"]: row for row in rows}
    assert sorted(by_case) == ["broken", "cga", "pinocchio", "qp", "same_law"]
    assert by_case["broken"]["status"].startswith("SimulationError: simulation stopped at step 7")
    assert by_case["broken"]["decay_rate"] == ""
    assert by_case["cga"]["path"] == "compiled"
    assert by_case["pinocchio"]["path"] == "python (no kinematics feed)"
    decay = [float(by_case[c]["decay_rate"]) for c in ("cga", "pinocchio", "qp", "same_law")]
    assert decay == [1.0, 2.0, 3.0, 1.0]
    cases = {c.name: c for c in expand_cases(outcome.study)}
    q_cga = standin_arrays(cases["cga"])["arm.q"]
    expected = np.abs(standin_arrays(cases["same_law"])["arm.q"] - q_cga).max()
    assert 0.5e-12 < expected < 2e-12
    assert float(by_case["same_law"][Q_DIFF]) == pytest.approx(expected, rel=1e-15)
    assert float(by_case["cga"][Q_DIFF]) == 0.0
    # different gains: no cga case runs the same law, so there is nothing to compare
    assert by_case["pinocchio"][Q_DIFF] == by_case["qp"][Q_DIFF] == ""
    md = paths["md"].read_text().splitlines()
    headers = [column_label(c) for c in [*METRICS, Q_DIFF]]
    assert md[0] == "| " + " | ".join(["case", "kind", "status", "path", *headers]) + " |"
    assert md[2 + 5] == ""  # the table, then its legend
    assert md[3 + 5].startswith("- `path`: which loop ran the case: compiled")
    assert "| broken | cga | SimulationError" in paths["md"].read_text()
    html = paths["html"].read_text()
    assert html.count("<tr>") == 1 + 5  # the index-name row and 5 cases (+ a styled header)
    for metric in METRICS:
        assert f"<th>{column_label(metric)}</th>" in html


def test_markdown_formats_missing_and_infinite_values() -> None:
    import pandas as pd

    frame = pd.DataFrame({"a": [np.nan, np.inf, 0.123456789]}, index=["x", "y", "z"])
    frame.index.name = "case"
    assert to_markdown(frame).splitlines()[2:] == ["| x | — |", "| y | inf |", "| z | 0.1235 |"]


def test_figures_are_png_files(outcome: StudyOutcome, tmp_path: Path) -> None:
    paths = write_figures(outcome, tmp_path / "figures")
    names = [p.name for p in paths]
    assert names == ["position.png", "orientation.png", "control.png", "error_log.png",
                     "damping.png"]  # fmt: skip
    for path in paths:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_index_links_every_table_and_figure_and_lists_failures(outcome: StudyOutcome) -> None:
    out = outcome.study_dir.parent
    invalid = [("studies/bad.toml", "studies/bad.toml at key 'robot': unknown value 'r2d2'")]
    index = write_report(out, [outcome], invalid, jobs=1, cases_time=1.5)
    page = index.read_text()
    for rel in ("standin/summary.csv", "standin/summary.md", "standin/summary.html",
                "standin/figures/position.png", "standin/figures/control.png",
                "standin/figures/error_log.png", "standin/figures/damping.png"):  # fmt: skip
        assert f'href="{rel}"' in page
        assert (out / rel).is_file()
    assert "Paper vs reproduction" in page
    assert "case broken failed: SimulationError" in page
    assert "unknown value &#x27;r2d2&#x27;" in page
    assert "feed-forward inside the law" in page  # the study's conventions are printed
    frame = summary_frame(outcome)
    assert list(frame.index) == ["cga", "pinocchio", "qp", "broken", "same_law"]


def test_claims_without_their_studies_say_not_run(outcome: StudyOutcome) -> None:
    claims = paper_claims({outcome.study.name: outcome})
    assert len(claims) >= 12
    assert all(c.measured == NOT_RUN and c.verdict == NOT_RUN for c in claims)
