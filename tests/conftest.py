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
    """Under pytest-xdist, start the long tests (marked ``slow`` or ``processes``) first, shared
    out over the workers: xdist sends each worker a first chunk of consecutive tests (a quarter
    of its share) and the rest one by one as they finish, so a long test collected near the end
    of ``make test`` would start last and leave the other core idle. Each chunk gets every W-th
    long test at its head; the order within each group of tests is kept."""
    workerinput = getattr(config, "workerinput", None)
    if workerinput is None:
        return
    workers = int(workerinput["workercount"])
    chunk = max((len(items) // workers) // 4, 2)  # xdist's LoadScheduling first chunk
    long = [item for item in items if item.get_closest_marker("slow") or
            item.get_closest_marker("processes")]  # fmt: skip
    ids = {id(item) for item in long}
    short = [item for item in items if id(item) not in ids]
    ordered: list[pytest.Item] = []
    for k in range(workers):
        heads = long[k::workers][:chunk]
        ordered += heads + short[: chunk - len(heads)]
        del short[: chunk - len(heads)]
    placed = {id(item) for item in ordered}
    items[:] = ordered + [item for item in long if id(item) not in placed] + short
