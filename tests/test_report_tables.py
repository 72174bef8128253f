"""Summary tables read by a researcher: headers with units, one legend entry per column from
the metric registry, a box that scrolls on its own, and max_q_diff_vs_cga against the case
with the same law."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cgactl.reports.tables import (
    Q_DIFF,
    column_label,
    legend,
    reference_cases,
    summary_frame,
    write_tables,
)
from cgactl.studies.metrics import METRICS
from cgactl.studies.runner import StudyOutcome, run_study
from cgactl.studies.spec import expand_cases, load_study
from tests.study_fixtures import standin_arrays, standin_case, write_study

# a singularity-like study: plain and damped cga, a pinocchio and a qp with the same gains
LAWS = """
[[methods]]
name = "cga_plain"
kind = "cga"
k1 = 4.0
pinv = { type = "plain" }

[[methods]]
name = "cga_dls"
kind = "cga"
k1 = 4.0
pinv = { type = "dls", alpha0 = 0.02, h_s = 0.1 }

[[methods]]
name = "pinocchio_dls"
kind = "pinocchio"
k1 = 4.0
pinv = { type = "dls", alpha0 = 0.02, h_s = 0.1 }

[[methods]]
name = "pinocchio_plain"
kind = "pinocchio"
k1 = 4.0
pinv = { type = "plain" }

[[methods]]
name = "qp4"
kind = "qp"
k1 = 4.0
"""


@pytest.fixture(scope="module")
def outcome(tmp_path_factory: pytest.TempPathFactory) -> StudyOutcome:
    tmp = tmp_path_factory.mktemp("tables")
    study = load_study(write_study(tmp, name="laws", duration=0.2, extra=LAWS))
    return run_study(study, tmp / "out", case_fn=standin_case, jobs=1, progress=False)


def test_headers_carry_the_registry_units() -> None:
    assert column_label("position_max_ss") == "position_max_ss [m]"
    assert column_label("peak_qdot") == "peak_qdot [rad/s]"
    assert column_label("decay_rate") == "decay_rate [1/s]"
    assert column_label("position_max", "scene unit") == "position_max [scene unit]"
    assert column_label(Q_DIFF) == f"{Q_DIFF} [rad]"
    assert column_label("status") == "status"


def test_q_diff_reference_is_the_case_with_the_same_law(outcome: StudyOutcome) -> None:
    refs = reference_cases(outcome)
    assert refs["pinocchio_dls"] == "cga_dls"
    assert refs["pinocchio_plain"] == "cga_plain"
    assert refs["qp4"] == "cga_dls"  # qp is regularised: a damped reference, not the plain one
    assert refs["cga_plain"] == "cga_plain" and refs["cga_dls"] == "cga_dls"
    assert "pinocchio" not in refs and "qp" not in refs  # other gains: nothing to compare
    frame = summary_frame(outcome)
    cases = {c.name: c for c in expand_cases(outcome.study)}
    for case, ref in (("pinocchio_dls", "cga_dls"), ("qp4", "cga_dls")):
        expected = np.abs(
            standin_arrays(cases[case])["arm.q"] - standin_arrays(cases[ref])["arm.q"]
        ).max()
        assert frame.loc[case, Q_DIFF] == pytest.approx(expected, rel=1e-15)
    notes = dict(legend(list(frame.columns), "m", refs))
    assert "pinocchio_dls vs cga_dls" in notes[f"{Q_DIFF} [rad]"]
    assert "qp4 vs cga_dls" in notes[f"{Q_DIFF} [rad]"]


def test_every_column_defined_once_under_the_table(outcome: StudyOutcome) -> None:
    paths = write_tables(outcome, outcome.study_dir)
    html = paths["html"].read_text()
    md = paths["md"].read_text()
    for metric in outcome.study.metrics:
        label = column_label(metric)
        assert html.count(f"<dt>{label}</dt>") == 1
        assert md.count(f"- `{label}`: {METRICS.get(metric).doc}") == 1
        assert html.index(f"<dt>{label}</dt>") > html.index("</table>")
    assert html.count(f"<dt>{Q_DIFF} [rad]</dt>") == 1
    assert html.startswith('<div class="table-box" style="overflow-x: auto')
    assert html.index("</table>") < html.index("</div>")


def test_index_puts_the_table_in_a_scrolling_box(outcome: StudyOutcome, tmp_path: Path) -> None:
    from cgactl.reports.index import CSS, write_report

    page = write_report(outcome.study_dir.parent, [outcome], [], jobs=1).read_text()
    assert ".table-box { overflow-x: auto" in CSS
    assert '<div class="table-box"' in page and '<dl class="legend">' in page
    assert "<th>position_max [m]</th>" in page
