"""The README quotes the shipped results (docs/results, written by `make readme` from the last
full run), links nothing outside the repository, and the docs name no issue numbers."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

from cgactl.reports.readme_results import (
    FIGURES,
    README,
    RESULTS,
    RESULTS_DIR,
    ROOT,
    ResultsError,
    extract,
    readme_section,
    render_section,
)
from cgactl.reports.tables import Q_DIFF

LINK = re.compile(r"\]\(([^)\s]+)\)")
DOCS = [README, *sorted((ROOT / "docs").glob("*.md"))]


def test_readme_section_is_what_the_shipped_results_give() -> None:
    assert readme_section(README.read_text(encoding="utf-8")) == render_section(RESULTS_DIR)


def test_shipped_results_are_small_tables_of_the_quoted_columns() -> None:
    assert sorted(p.stem for p in RESULTS_DIR.glob("*.csv")) == sorted(RESULTS)
    for study, columns in RESULTS.items():
        path = RESULTS_DIR / f"{study}.csv"
        assert path.stat().st_size < 2000
        with open(path, newline="") as handle:
            rows = list(csv.DictReader(handle))
        assert rows and list(rows[0]) == ["case", *columns]
    for name in FIGURES.values():
        assert (ROOT / "docs" / "img" / name).read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_links_stay_inside_the_repository(doc: Path) -> None:
    for target in LINK.findall(doc.read_text(encoding="utf-8")):
        if re.match(r"[a-z]+://", target):
            continue
        path = (doc.parent / target.split("#")[0]).resolve()
        assert path.is_relative_to(ROOT), f"{doc.name} links {target} outside the repository"
        assert path.exists(), f"{doc.name} links {target}, which does not exist"
    assert "../shared" not in doc.read_text(encoding="utf-8")


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_docs_name_no_issue_numbers(doc: Path) -> None:
    assert not re.search(r"\bissues?\b", doc.read_text(encoding="utf-8"), re.IGNORECASE)


def test_errata_cite_tests_that_exist() -> None:
    text = (ROOT / "docs" / "errata.md").read_text(encoding="utf-8")
    cited = re.findall(r"`(tests/\w+\.py)::(\w+)`", text)
    assert len(cited) >= 25
    for file, test in cited:
        assert f"def {test}(" in (ROOT / file).read_text(encoding="utf-8"), f"{file}::{test}"
    assert "Modeling and Pose Control of Robotic Manipulators and Legs" in text


def _fake_run(out: Path, plain: float, dls: float) -> None:
    values = {"paper_arm_circle": {"cga": 1.0, "pinocchio": 1.0, "qp": 1.0},
              "singularity": {"cga_plain": plain, "cga_dls": dls, "qp": 3.0}}  # fmt: skip
    for study, cases in values.items():
        (out / study / "figures").mkdir(parents=True)
        columns = ["kind", "status", *RESULTS[study]]
        with open(out / study / "summary.csv", "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["case", *columns])
            writer.writerow(["broken", "cga", "SimulationError: x", *[""] * len(RESULTS[study])])
            for case, value in cases.items():
                row = {c: value for c in RESULTS[study]} | {Q_DIFF: 5e-16}
                writer.writerow([case, "cga", "ok", *(row[c] for c in RESULTS[study])])
        for (s, figure), _ in FIGURES.items():
            if s == study:
                (out / study / "figures" / figure).write_bytes(b"\x89PNG fake")


@pytest.mark.parametrize(("plain", "dls", "bound"), [(738.0, 5.9, "100"), (3.6e4, 5.9, "1000")])
def test_singularity_peak_is_stated_as_a_ratio_to_dls(
    tmp_path: Path, plain: float, dls: float, bound: str
) -> None:
    _fake_run(tmp_path / "out", plain, dls)
    extract(tmp_path / "out", tmp_path / "results", tmp_path / "img")
    text = " ".join(render_section(tmp_path / "results").split())
    assert f"more than {bound} times faster than the adaptive DLS" in text
    assert f"ratio {plain / dls:.0f} in the last run" in text
    assert f"{plain:.4g}" not in text and f"{plain:.2g}" not in text  # no raw undamped peak
    with open(tmp_path / "results" / "singularity.csv", newline="") as handle:
        assert [r["case"] for r in csv.DictReader(handle)] == ["cga_plain", "cga_dls", "qp"]


def test_missing_run_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(ResultsError, match="make paper"):
        extract(tmp_path / "nothing", tmp_path / "results", tmp_path / "img")
