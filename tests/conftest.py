"""The suite imports the project as an installed wheel does: every module under ``cgactl``.

In the repository the folders ``baselines/``, ``robots/``, ``studies/`` and ``reports/`` sit at
the top level, so ``import studies`` would find them and load a second copy of each module
under another name (two classes for every error type). The guard below refuses those four
top-level names while the tests run, as a fresh environment with only the wheel would.
"""

from __future__ import annotations

import importlib.abc
import sys
import zlib
from collections.abc import Sequence
from importlib.machinery import ModuleSpec
from types import ModuleType

import numpy as np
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
    """Under pytest-xdist, start the long tests first, each group in its collected order: the
    closed-loop studies (``slow``) in the workers' own processes, then the tests that start
    more processes (``processes``: Dask clusters, killed workers), then the rest. ``make test``
    schedules with ``--dist loadgroup --no-loadscope-reorder``: a worker is sent the next test
    (or the next ``xdist_group``, the tests sharing an expensive fixture) when it has two or
    fewer left. On a cold numba cache the in-process studies fill the cache first, so that the
    clusters' and pools' processes load the kernels instead of each compiling them at once
    (four compiling processes on two cores); the short tests even the cores out at the end."""
    if getattr(config, "workerinput", None) is None:
        return

    def rank(item: pytest.Item) -> int:
        if item.get_closest_marker("processes"):
            return 1
        return 0 if item.get_closest_marker("slow") else 2

    items.sort(key=rank)  # stable: the collected order within each rank


@pytest.fixture(autouse=True)
def _module_rng_per_test(request: pytest.FixtureRequest) -> None:
    """A test module's seeded ``RNG`` restarts for each test from the module's seed and the
    test's name: what a test draws does not depend on which tests ran before it on its worker
    (pytest-xdist sends them out one at a time, in an order set by timing)."""
    module = request.module
    rng = getattr(module, "RNG", None)
    if isinstance(rng, np.random.Generator):
        seed = getattr(module, "_RNG_SEED", None)
        if seed is None:  # the module's own seed, kept before the first test draws
            seed = rng.bit_generator.seed_seq.entropy  # type: ignore[attr-defined]
            module._RNG_SEED = seed
        name = zlib.crc32(request.node.name.encode())
        module.RNG = np.random.default_rng([seed, name])
