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
