"""The suite imports the project as an installed wheel does: every module under ``cgactl``.

In the repository the folders ``baselines/``, ``robots/``, ``studies/`` and ``reports/`` sit at
the top level, so ``import studies`` would find them and load a second copy of each module
under another name (two classes for every error type). The guard below refuses those four
top-level names while the tests run, as a fresh environment with only the wheel would.
"""

from __future__ import annotations

import importlib.abc
import sys
from collections.abc import Sequence
from importlib.machinery import ModuleSpec
from types import ModuleType

import pytest

PROJECT_FOLDERS = frozenset({"baselines", "robots", "studies", "reports"})


class TopLevelGuard(importlib.abc.MetaPathFinder):
    """Refuse the project folders' names as top-level modules."""

    def find_spec(
        self, name: str, path: Sequence[str] | None = None, target: ModuleType | None = None
    ) -> ModuleSpec | None:
        if name in PROJECT_FOLDERS:
            raise ModuleNotFoundError(
                f"No module named {name!r}: the project's modules live under cgactl "
                f"(import cgactl.{name})",
                name=name,
            )
        return None


if not any(isinstance(finder, TopLevelGuard) for finder in sys.meta_path):
    sys.meta_path.insert(0, TopLevelGuard())


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Under pytest-xdist, start the long tests (marked ``slow`` or ``processes``) first, in
    their collected order. ``make test`` schedules with ``--dist loadgroup``: a worker is sent
    the next test (or the next ``xdist_group``, which keeps the tests sharing an expensive
    fixture on one worker) when it has two or fewer left, so long tests taken first leave the
    short ones to even the two cores out at the end."""
    if getattr(config, "workerinput", None) is None:
        return
    long = [item for item in items if item.get_closest_marker("slow") or
            item.get_closest_marker("processes")]  # fmt: skip
    ids = {id(item) for item in long}
    items[:] = long + [item for item in items if id(item) not in ids]
