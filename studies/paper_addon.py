"""The contract of a paper add-on (see :mod:`studies.paper_addons`, the registry): what it is
told, what it returns for the report, the work it may hand to the study cases' pool, and its
registry entry."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class AddonContext:
    """What an add-on is told: the run's output root, executor settings and flags.

    ``scheduler``: address of a running Dask scheduler to reuse (None: start its own);
    ``workers``: processes; ``report``: whether to write its own page."""

    out: Path
    scheduler: str | None = None
    workers: int = 2
    progress: bool = False
    report: bool = True


@dataclass
class AddonResult:
    """What an add-on did, for the report: ``title``, its own page ``index`` (or None), the
    summary ``rows`` (dicts), ``facts`` it printed (settings), ``links`` (label → path) to
    related pages that exist, ``note`` (why these settings) and ``seconds`` of wall time."""

    name: str
    title: str
    index: Path | None
    rows: list[dict[str, Any]] = field(default_factory=list)
    facts: dict[str, Any] = field(default_factory=dict)
    links: dict[str, Path] = field(default_factory=dict)
    note: str = ""
    seconds: float = 0.0
    computed: int = 0
    reused: int = 0


@dataclass
class AddonWork:
    """An add-on's work for a pool the caller owns: each task ``(fn, args)`` runs on a worker
    (both picklable), its result goes to ``on_result(task_index, result)`` in the calling
    process (in any order); then ``finish()`` gives the :class:`AddonResult`."""

    tasks: list[tuple[Callable[..., Any], tuple[Any, ...]]]
    on_result: Callable[[int, Any], None]
    finish: Callable[[], AddonResult]


@dataclass(frozen=True)
class PaperAddon:
    """``run(context) -> AddonResult``; ``flag``: the command-line switch that skips it;
    ``plan(context) -> AddonWork`` (None: the add-on only runs on its own)."""

    doc: str
    run: Callable[[AddonContext], AddonResult]
    flag: str
    plan: Callable[[AddonContext], AddonWork] | None = None
