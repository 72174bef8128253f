"""Runs that ``cgactl study run paper`` adds beside the study cases, by name.

An add-on is study-side work with its own output directory under the run's ``--out`` (today:
``ik-benchmark``, the short run of the IK benchmark into ``<out>/ik_short/``). It returns an
:class:`AddonResult`, which the report writer (``cgactl.report_writers``: ``html``) renders as a
section of the paper's ``index.html``. Plugins add entries through the entry-point group
``cgactl.paper_addons``; ``--no-ik`` skips the IK one.

An add-on with a ``plan`` can instead hand its work to the study cases' local pool
(:class:`AddonWork`: picklable tasks run after the cases on the same workers, then
``finish()``), so the command starts no second pool and no worker idles between the two.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cgactl.registry import Registry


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


PAPER_ADDONS: Registry[PaperAddon] = Registry("paper add-on", "cgactl.paper_addons")


def _ik_short_run(context: AddonContext) -> AddonResult:
    from cgactl.studies.ik_benchmark.paper import paper_short_run

    return paper_short_run(context)


def _ik_short_work(context: AddonContext) -> AddonWork:
    from cgactl.studies.ik_benchmark.paper import paper_short_work

    return paper_short_work(context)


PAPER_ADDONS.register(
    "ik-benchmark",
    PaperAddon(
        "the IK benchmark's short run (TRAC-IK protocol)",
        _ik_short_run,
        "--no-ik",
        plan=_ik_short_work,
    ),
)
