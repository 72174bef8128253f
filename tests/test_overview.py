"""The index's overview (reports.overview): its table holds the numbers of every study's
summary.csv, each cell coloured by its ratio to the study's best and linked to an anchor the
page has; the figure and the table come before the long tables."""

from __future__ import annotations

import math
import re
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest

from cgactl.reports.index import write_report
from cgactl.reports.overview import KEY_METRICS, ratio_colour
from cgactl.reports.tables import format_value
from cgactl.studies.metrics import METRICS
from cgactl.studies.results import CaseResult
from cgactl.studies.runner import ProgressFn, run_studies
from cgactl.studies.spec import CaseSpec, load_study
from tests.study_fixtures import standin_case, write_study

KEYS = [m for m, _ in KEY_METRICS]


def varied_case(case: CaseSpec, progress: ProgressFn) -> CaseResult:
    """The stand-in case with key metrics that differ by method (k1 = 1, 2, 3)."""
    result: CaseResult = standin_case(case, progress)
    k1 = float(case.method.k1) if not hasattr(case.method.k1, "__len__") else 1.0
    scale = 2.0 if case.study.name == "second" else 1.0
    result.metrics.update({
        "position_max_ss": 1e-3 * k1 * scale, "peak_qdot": 0.5 + k1, "min_h": 0.2 / k1,
        "compute_time_median": 2e-5 * (4.0 - k1),
    })  # fmt: skip
    return result


class Cells(HTMLParser):
    """Rows of the overview table: each cell's text, background and link targets; and every
    id on the page."""

    def __init__(self) -> None:
        super().__init__()
        self.ids: set[str] = set()
        self.rows: list[list[tuple[str, str, list[str]]]] = []
        self._in_table = False
        self._in_cell = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(str(a["id"]))
        if tag == "table" and a.get("class") == "overview":
            self._in_table = True
        elif self._in_table and tag == "tr":
            self.rows.append([])
        elif self._in_table and tag == "td":
            style = str(a.get("style") or "")
            self.rows[-1].append(("", style.removeprefix("background:"), []))
            self._in_cell = True
        elif self._in_table and tag == "a" and self.rows and self.rows[-1]:
            self.rows[-1][-1][2].append(str(a.get("href")))

    def handle_endtag(self, tag: str) -> None:
        if tag == "table":
            self._in_table = False
        if tag == "td":
            self._in_cell = False

    def handle_data(self, data: str) -> None:
        if self._in_cell:
            text, style, links = self.rows[-1][-1]
            self.rows[-1][-1] = (text + data, style, links)


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[str]]:
    directory = tmp_path_factory.mktemp("overview")
    keys = ", ".join(f'"{m}"' for m in ["position_max", *KEYS])
    studies = []
    for name in ("first", "second"):
        path = write_study(directory, name=name, duration=0.2,
                           extra='[[methods]]\nname = "broken"\nkind = "cga"\n')  # fmt: skip
        text = re.sub(r"metrics = \[.*\]", f"metrics = [{keys}]", path.read_text())
        path.write_text(text)
        studies.append(load_study(path))
    out = directory / "out"
    outcomes = run_studies(studies, out, case_fn=varied_case, jobs=1, progress=False)
    index = write_report(out, outcomes, [], jobs=1)
    return index, [o.study.name for o in outcomes]


def test_overview_numbers_are_the_summary_csvs(report: tuple[Path, list[str]]) -> None:
    index, names = report
    parser = Cells()
    parser.feed(index.read_text(encoding="utf-8"))
    rows = parser.rows[1:]  # the header row has no td
    expected = []
    for name in names:
        frame = pd.read_csv(index.parent / name / "summary.csv", index_col="case")
        for case in frame.index:
            expected.append((name, case, [format_value(float(frame.at[case, m])) for m in KEYS],
                             str(frame.at[case, "path"]) if case != "broken" else ""))  # fmt: skip
    assert len(rows) == len(expected) == 8
    for row, (study, case, values, path) in zip(rows, expected, strict=True):
        assert row[1][0] == case
        assert [cell[0] for cell in row[2 : 2 + len(KEYS)]] == values
        assert row[-1][0] == ("" if path == "nan" else path)
        for _, _, links in row:
            assert set(links) <= {f"#{study}"}
    broken = [r for r in rows if r[1][0] == "broken"]
    assert all(cell[0] == "—" for r in broken for cell in r[2 : 2 + len(KEYS)])


def test_each_cell_is_coloured_by_its_ratio_to_the_study_best(
    report: tuple[Path, list[str]],
) -> None:
    index, _ = report
    parser = Cells()
    parser.feed(index.read_text(encoding="utf-8"))
    rows = [r for r in parser.rows[1:] if r[1][0] != "broken"][:3]  # the first study
    k1 = [1.0, 2.0, 3.0]  # cga, pinocchio, qp
    ratios = {  # independent: from the formulas of varied_case
        "position_max_ss": [k / min(k1) for k in k1],
        "peak_qdot": [(0.5 + k) / 1.5 for k in k1],
        "min_h": [(0.2 / 1.0) / (0.2 / k) for k in k1],
        "compute_time_median": [(4.0 - k) / 1.0 for k in k1],
    }
    for j, metric in enumerate(KEYS):
        colours = [row[2 + j][1] for row in rows]
        assert colours == [ratio_colour(r) for r in ratios[metric]], metric
        assert ratio_colour(1.0) in colours  # the best of the study
    assert ratio_colour(math.nan) != ratio_colour(1.0)


def test_every_link_has_its_anchor_and_the_overview_comes_first(
    report: tuple[Path, list[str]],
) -> None:
    index, names = report
    page = index.read_text(encoding="utf-8")
    parser = Cells()
    parser.feed(page)
    links = {link for row in parser.rows for cell in row for link in cell[2]}
    assert links == {f"#{n}" for n in names}
    assert {link[1:] for link in links} <= parser.ids
    assert (index.parent / "overview.png").stat().st_size > 0
    assert page.index('src="overview.png"') < page.index('id="paper-vs-reproduction"')
    assert page.index('class="overview"') < page.index('class="dataframe summary"')
    for metric in KEYS:  # the units are the registry's
        assert f"{metric} [{METRICS.get(metric).unit.replace('length', 'm')}]" in page
    first = page.index(f'id="{names[0]}"')
    section = page[first : page.index(f'id="{names[1]}"')]
    assert section.index("<img") < section.index('class="dataframe summary"')  # figures first
