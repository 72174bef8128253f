"""Study names are slugs: nothing is written outside --out, names that differ only by case
clash, and every link of index.html is a quoted relative path."""

from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from cgactl.studies.cli import main
from cgactl.studies.errors import StudySpecError
from cgactl.studies.spec import load_study
from tests.runner_fixtures import CASE_FN
from tests.study_fixtures import write_study

BAD_NAMES = ["../../x", "/abs/path", "index.html", "javascript:alert(1)//", "./good", "a b", ""]


def _named(tmp_path: Path, name: str, file: str = "study") -> Path:
    path = write_study(tmp_path, name=file, duration=0.2)
    path.write_text(path.read_text().replace(f'name = "{file}"', f"name = {name!r}", 1))
    return path


@pytest.mark.parametrize("name", BAD_NAMES)
def test_a_name_that_is_not_a_slug_is_refused_and_nothing_is_written(
    tmp_path: Path, name: str
) -> None:
    (tmp_path / "in").mkdir()
    path = _named(tmp_path / "in", name)
    with pytest.raises(StudySpecError, match="letters, digits, '_' and '-' only") as info:
        load_study(path)
    assert info.value.key == "name"
    out = tmp_path / "deep" / "er" / "out"
    before = sorted(p for p in tmp_path.rglob("*"))
    code = main(["run", str(path), "--out", str(out), "--jobs", "1", "--quiet", "--no-report",
                 "--case-fn", CASE_FN])  # fmt: skip
    assert code == 1
    written = sorted(p for p in tmp_path.rglob("*") if p not in before)
    assert all(p == out or out in p.parents or p in out.parents for p in written), written
    assert not list(out.glob("*/cases/*.json"))


def test_names_equal_but_for_case_clash(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    first = _named(tmp_path, "good", "one")
    second = _named(tmp_path, "Good", "two")
    code = main(["run", str(first), str(second), "--out", str(tmp_path / "out"), "--jobs", "1",
                 "--quiet", "--no-report", "--case-fn", CASE_FN])  # fmt: skip
    assert code == 2
    assert "share a name" in capsys.readouterr().err
    assert not (tmp_path / "out" / "good").exists()


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.links += [v for k, v in attrs if k in ("href", "src") and v is not None]


def test_every_link_of_the_index_is_a_relative_path_inside_out(tmp_path: Path) -> None:
    study = write_study(tmp_path, name="odd-Name_1", duration=0.2)
    out = tmp_path / "out"
    code = main(["run", str(study), "--out", str(out), "--jobs", "1", "--quiet",
                 "--case-fn", CASE_FN])  # fmt: skip
    assert code == 0
    parser = _Links()
    parser.feed((out / "index.html").read_text())
    assert parser.links
    for link in parser.links:
        parts = urlparse(link)
        assert parts.scheme == "" and parts.netloc == "", link
        if link.startswith("#"):
            continue
        target = (out / unquote(parts.path)).resolve()
        assert out.resolve() in target.parents and target.exists(), link


@pytest.mark.parametrize(
    ("path", "href"),
    [
        ("javascript:alert(1)//figures/a.png", "javascript%3Aalert%281%29/figures/a.png"),
        ("/etc/passwd", "etc/passwd"),
        ('a b/"x"<y>.csv', "a%20b/%22x%22%3Cy%3E.csv"),
        ("standin/table.csv", "standin/table.csv"),
    ],
)
def test_a_link_target_is_a_quoted_relative_path(path: str, href: str) -> None:
    from cgactl.reports.index import _href

    assert _href(path) == href
    assert urlparse(href).scheme == "" and not href.startswith("/")
