"""What a study run prints: plain lines per finished case off a terminal, a case-counting bar
on one (studies.progress_display)."""

from __future__ import annotations

import io
import re
from pathlib import Path

import pytest

from cgactl.studies.cli import main
from cgactl.studies.progress_display import ProgressDisplay
from tests.study_fixtures import write_study

ANSI = re.compile(r"\x1b\[|\r")


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_plain_lines_without_a_terminal() -> None:
    stream = io.StringIO()
    display = ProgressDisplay(2, stream=stream)
    for fraction in (0.0, 0.3, 0.7, 1.0):
        display.update("s/a", fraction)
    display.finish("s/a", "ok", 1.25)
    display.update("s/b", 0.5)
    display.finish("s/b", "failed", 0.5)
    display.close()
    assert stream.getvalue().splitlines() == ["[1/2] s/a ok 1.25 s", "[2/2] s/b failed 0.50 s"]


def test_terminal_bar_counts_cases_not_percent_per_second() -> None:
    stream = _Terminal()
    display = ProgressDisplay(3, stream=stream)
    display.update("s/a", 0.5)
    display.finish("s/a", "ok", 0.1)
    display.update("s/b", 0.25)
    display.close()
    text = stream.getvalue()
    assert "1/3 cases" in text and "running s/b" in text
    assert "%/s" not in text and "it/s" not in text
    assert "[1/3] s/a ok 0.10 s" in text


def test_disabled_prints_nothing() -> None:
    stream = io.StringIO()
    display = ProgressDisplay(1, enabled=False, stream=stream)
    display.update("s/a", 0.5)
    display.finish("s/a", "ok", 0.1)
    assert stream.getvalue() == ""


@pytest.mark.parametrize("jobs", [1, 2])
def test_redirected_run_log_has_one_plain_line_per_case(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], jobs: int
) -> None:
    study = write_study(tmp_path)
    argv = ["run", str(study), "--out", str(tmp_path / "out"), "--jobs", str(jobs),
            "--no-report", "--case-fn", "tests.study_fixtures:standin_case"]  # fmt: skip
    main(argv)
    captured = capsys.readouterr()
    log = captured.out + captured.err
    assert not ANSI.search(log)
    finished = [line for line in captured.out.splitlines() if line.startswith("[")]
    assert sorted(line.split()[1] for line in finished) == [
        "standin/cga",
        "standin/pinocchio",
        "standin/qp",
    ]
    assert all(line.split()[2] == "ok" for line in finished)
    assert {line.split()[0] for line in finished} == {"[1/3]", "[2/3]", "[3/3]"}
