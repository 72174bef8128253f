"""The layers, read from the source: each package imports only the layers below it, and every
import of the project goes through ``cgactl`` (no top-level ``baselines``, ``robots``, ``studies``
or ``reports``), in the sources, the tests, the benchmarks and the documentation's code.

Layers: ``cgactl`` (the library: numpy and numba) → ``cgactl.robots``, ``cgactl.baselines`` →
``cgactl.studies`` → ``cgactl.reports``. A lazy import inside a function counts like any other.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from tests.source_modules import ROOT, STUDY_SIDE, source_modules

LAYER = {"cgactl": 0, "robots": 1, "baselines": 1, "studies": 2, "reports": 3}
#: an import of a folder's old top-level name: on a line of its own, or inside a string of code
#: (after a newline escape, a quote or a semicolon), also as one name of several
OLD_IMPORT = re.compile(
    r"(?:^|\\n|[;\"'])\s*(?:from\s+(?:baselines|robots|studies|reports)[\s.]"
    r"|import\s+(?:[\w.]+(?:\s+as\s+\w+)?\s*,\s*)*(?:baselines|robots|studies|reports)\b)",
    re.M,
)


def _layer(module: str) -> int | None:
    parts = module.split(".")
    if parts[0] != "cgactl":
        return None
    return LAYER[parts[1]] if len(parts) > 1 and parts[1] in STUDY_SIDE else LAYER["cgactl"]


def _imported(file: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(file.read_text(), str(file))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def test_the_study_side_folders_are_linked_under_cgactl() -> None:
    for name in STUDY_SIDE:
        link = ROOT / "cgactl" / name
        assert link.is_symlink() and link.resolve() == (ROOT / name).resolve(), link


def test_every_source_file_is_found_once() -> None:
    modules = list(source_modules())
    assert len(modules) == len(set(modules))
    assert {"cgactl.control", "cgactl.baselines.qp", "cgactl.studies.runner"} <= set(modules)
    assert "cgactl.reports.index" in modules and "cgactl.robots.build" in modules


def test_a_module_imports_only_its_layer_and_below() -> None:
    offenders = []
    for module, file in source_modules().items():
        own = _layer(module)
        above = sorted(n for n in _imported(file) if (_layer(n) or 0) > (own or 0))
        offenders += [f"{module} (layer {own}) imports {name}" for name in above]
    assert not offenders, offenders


def test_the_library_does_not_name_the_study_side() -> None:
    """Not even as a string in a dispatcher: the study side registers through entry points."""
    named = re.compile(r"cgactl\.(robots|baselines|studies|reports)\b")
    for module, file in source_modules().items():
        if _layer(module) == 0:
            assert not named.search(file.read_text()), f"{file} names the study side"


def test_nothing_imports_the_old_top_level_names() -> None:
    files = list(source_modules().values())
    files += sorted((ROOT / "tests").rglob("*.py")) + sorted((ROOT / "benchmarks").rglob("*.py"))
    files += [*sorted((ROOT / "docs").rglob("*.md")), ROOT / "README.md"]
    offenders = [str(f.relative_to(ROOT)) for f in files if OLD_IMPORT.search(f.read_text())]
    assert not offenders, offenders


def test_the_guard_refuses_a_top_level_project_folder() -> None:
    """conftest's guard: in the repository, ``import studies`` fails as it does for a wheel."""
    with pytest.raises(ModuleNotFoundError, match=r"cgactl\.studies"):
        __import__("studies")
