"""Packaging metadata and command-line help: requires-python admits no Python the
dependencies refuse, the license is an SPDX expression, the help shows defaults in plain text."""

from __future__ import annotations

import contextlib
import importlib.metadata as metadata
import io
import re
import tomllib
from pathlib import Path

import pytest

packaging = pytest.importorskip("packaging")
from packaging.requirements import Requirement  # noqa: E402
from packaging.specifiers import SpecifierSet  # noqa: E402
from packaging.version import Version  # noqa: E402

PYPROJECT = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
PROJECT = PYPROJECT["project"]
REST_MARKUP = re.compile(r"``|:(mod|func|class|meth|data|attr):`")


def _lowest_python() -> Version:
    bounds = [s.version for s in SpecifierSet(PROJECT["requires-python"]) if s.operator == ">="]
    assert bounds, "requires-python needs a lower bound"
    return Version(max(bounds, key=Version))


def _lowest(req: Requirement) -> Version | None:
    found = [Version(s.version) for s in req.specifier if s.operator in (">=", "==")]
    return max(found) if found else None


def test_requires_python_is_what_the_dependencies_need() -> None:
    lowest = _lowest_python()
    checked = []
    for line in PROJECT["dependencies"] + PROJECT["optional-dependencies"]["study"]:
        req = Requirement(line)
        bound = _lowest(req)
        try:
            dist = metadata.metadata(req.name)
        except metadata.PackageNotFoundError:
            continue
        installed = Version(dist["Version"])
        needs = dist.get("Requires-Python")
        # the installed release speaks for the lower bound only when it is of the same series
        if bound is None or needs is None or installed.release[:2] != bound.release[:2]:
            continue
        assert SpecifierSet(needs).contains(lowest), f"{req.name} {installed} needs {needs}"
        checked.append(req.name)
    assert "numpy" in checked  # numpy 2.4 needs Python 3.11
    assert lowest >= Version("3.11")
    assert PYPROJECT["tool"]["ruff"]["target-version"] == f"py{lowest.major}{lowest.minor}"
    assert PYPROJECT["tool"]["mypy"]["python_version"] == f"{lowest.major}.{lowest.minor}"


def test_license_is_an_spdx_string() -> None:
    licenses = pytest.importorskip("packaging.licenses")
    assert isinstance(PROJECT["license"], str)
    assert licenses.canonicalize_license_expression(PROJECT["license"]) == "BSD-3-Clause"
    setuptools = [Requirement(r) for r in PYPROJECT["build-system"]["requires"]]
    bound = next(_lowest(r) for r in setuptools if r.name == "setuptools")
    assert bound is not None and bound >= Version("77")  # PEP 639 license strings


def _help(argv: list[str]) -> str:
    from cgactl.cli import main

    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            code = main(argv)
    except SystemExit as stop:  # argparse's --help
        code = stop.code
    assert code == 0
    return out.getvalue()


def test_study_help_shows_the_defaults() -> None:
    from cgactl.studies.cli import DEFAULT_OUT

    top = " ".join(_help(["study", "--help"]).split())
    assert f"--out {DEFAULT_OUT}" in top and "--jobs 2" in top
    run = " ".join(_help(["study", "run", "--help"]).split())
    assert f"output directory (default: {DEFAULT_OUT})" in run
    assert "parallel processes (default: 2)" in run
    assert "(default: cgactl.studies.cases:run_case)" in run


@pytest.mark.parametrize(
    "argv", [["study"], ["study", "run"], ["check"], ["demo"], ["robot"], ["ik-benchmark"]]
)
def test_help_is_plain_text(argv: list[str]) -> None:
    text = _help([*argv, "--help"])
    assert not REST_MARKUP.search(text), text


def test_command_list_is_plain_text(capsys: pytest.CaptureFixture[str]) -> None:
    from cgactl.cli import main

    assert main([]) == 0
    assert not REST_MARKUP.search(capsys.readouterr().out)
