"""A whole benchmark run: plan the chunks, skip those already on disk, execute the rest
(serially or on Dask), then write ``ik_summary.csv`` and the report (``index.html``, by the
writer registered as ``ik-benchmark`` in the entry-point group ``cgactl.report_writers``).

:func:`run_benchmark` is what the command line calls; :func:`run_short_benchmark` is the short
run of the paper report (N = 200 per chain, N = 20 for ``nlp``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cgactl.errors import InvalidInputError
from cgactl.registry import Registry
from cgactl.studies.ik_benchmark.chains import arm_names, arm_spec
from cgactl.studies.ik_benchmark.chunk_plan import Chunk, plan_chunks
from cgactl.studies.ik_benchmark.execute import Columns, run_dask, run_serial
from cgactl.studies.ik_benchmark.methods import METHODS
from cgactl.studies.ik_benchmark.primitives import TARGET_KINDS
from cgactl.studies.ik_benchmark.progress import Progress
from cgactl.studies.ik_benchmark.store import (
    missing_chunks,
    partition_path,
    remove_temporaries,
    results_dir,
    write_partition,
)
from cgactl.studies.ik_benchmark.summary import Aggregates, aggregate, write_summary_csv

DEFAULT_OUT = Path("reports") / "out" / "ik"
#: ``write(out, facts, aggregates, wall_s) -> index path``: the page of a run, found through the
#: entry-point group ``cgactl.report_writers`` under this name (reports.ik_report; the study
#: side never imports the report side).
REPORT_WRITER = "ik-benchmark"
REPORT_WRITERS: Registry[Callable[..., Path]] = Registry("report writer", "cgactl.report_writers")
EXECUTORS = ("dask", "serial")
#: The executor of a run whose chunks go to a pool the caller owns (the study cases' local
#: pool): :func:`plan_benchmark`, then :meth:`PlannedRun.done` per chunk, never run_benchmark.
POOL = "pool"
#: How the report names an executor that is not a Dask cluster.
EXECUTOR_TEXT = {"serial": "serial", POOL: "the study cases' local process pool"}
#: Seconds to wait for a remote scheduler (the command answers well within 10 s).
SCHEDULER_TIMEOUT = 5.0


@dataclass(frozen=True)
class BenchmarkConfig:
    """Everything a run depends on (the command line's options).

    Attributes:
        robots: chain names (default every chain of :mod:`studies.ik_benchmark.arms`).
        methods: method names (default every registered method).
        samples: N per chain; ``samples_by_method`` overrides it per method.
        robots_by_method: per method, the subset of ``robots`` it runs on (default all).
        options_by_method: per method, option overrides (``(key, value)`` pairs) applied to
            the registry's defaults.
        seed: protocol seed. timeout_s: wall-time limit of ``within_timeout`` [s].
        executor: ``"dask"``, ``"serial"`` or :data:`POOL`; ``scheduler``: address of a running Dask
            scheduler (None: a local cluster of ``workers`` processes).
        out: output directory.
        targets: ``"pose"`` (the protocol's full poses) or ``"primitives"`` (the target
            families of :mod:`studies.ik_benchmark.primitives`).
    """

    robots: tuple[str, ...] = field(default_factory=lambda: tuple(arm_names()))
    methods: tuple[str, ...] = field(default_factory=lambda: tuple(METHODS.names()))
    samples: int = 10_000
    samples_by_method: tuple[tuple[str, int], ...] = ()
    robots_by_method: tuple[tuple[str, tuple[str, ...]], ...] = ()
    options_by_method: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...] = ()
    seed: int = 0
    timeout_s: float = 5e-3
    executor: str = "dask"
    scheduler: str | None = None
    workers: int = 2
    out: Path = DEFAULT_OUT
    targets: str = "pose"

    def validate(self) -> None:
        """Raise :class:`cgactl.errors.InvalidInputError` (or UnknownNameError) on bad input."""
        if not self.robots:
            raise InvalidInputError("give at least one robot")
        for name in self.robots:
            arm_spec(name)
        if not self.methods:
            raise InvalidInputError("give at least one method")
        for name in self.methods:
            METHODS.get(name)
        for method, _ in self.samples_by_method:
            METHODS.get(method)
        counts = [self.samples, *(n for _, n in self.samples_by_method)]
        if any(isinstance(n, bool) or not isinstance(n, int) or n <= 0 for n in counts):
            raise InvalidInputError(
                f"the number of samples must be a whole number > 0, got {counts}"
            )
        if not (self.timeout_s > 0.0 and self.timeout_s < float("inf")):
            raise InvalidInputError(f"the timeout must be > 0, got {self.timeout_s * 1e3:g} ms")
        if self.executor not in (*EXECUTORS, POOL):
            raise InvalidInputError(f"executor must be one of {EXECUTORS}, got {self.executor!r}")
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1:
            raise InvalidInputError(f"workers must be a whole number >= 1, got {self.workers!r}")
        if len(set(self.robots)) != len(self.robots) or len(set(self.methods)) != len(self.methods):
            raise InvalidInputError("robots and methods must not repeat")
        for method, subset in self.robots_by_method:
            METHODS.get(method)
            extra = sorted(set(subset) - set(self.robots))
            if not subset or extra:
                raise InvalidInputError(
                    f"the chains of {method!r} must be a non-empty subset of the robots, "
                    f"got {list(subset)}"
                )
        for method, _ in self.options_by_method:
            self.options_for(method)  # an unknown method, key or a bad value raises
        for method in self.methods:  # a missing optional package: one line naming the extra
            preflight = METHODS.get(method).preflight
            if preflight is not None:
                preflight()
        if self.targets not in TARGET_KINDS:
            raise InvalidInputError(f"targets must be one of {TARGET_KINDS}, got {self.targets!r}")

    def options_for(self, method: str) -> dict[str, Any]:
        """The resolved options of ``method`` (defaults with this run's overrides)."""
        return METHODS.get(method).resolved(dict(dict(self.options_by_method).get(method, ())))

    def samples_for(self, method: str) -> int:
        return dict(self.samples_by_method).get(method, self.samples)

    def robots_for(self, method: str) -> tuple[str, ...]:
        return dict(self.robots_by_method).get(method, self.robots)

    def chunks(self) -> list[Chunk]:
        samples = {m: self.samples_for(m) for m in self.methods}
        overrides = {m: dict(o) for m, o in self.options_by_method}
        chunks = plan_chunks(
            list(self.robots), list(self.methods), samples, self.seed, self.timeout_s, overrides,
            self.targets,
        )  # fmt: skip
        skip = {(m, c) for m, c, _ in self.not_applicable()}
        return [
            c
            for c in chunks
            if c.chain in self.robots_for(c.method) and (c.method, c.chain) not in skip
        ]

    def not_applicable(self) -> list[tuple[str, str, str]]:
        """``(method, chain, reason)`` of every chain a method of this run cannot handle (its
        cells are "n/a"; no chunk runs)."""
        found = []
        for method in self.methods:
            test = METHODS.get(method).not_applicable
            if test is None:
                continue
            for chain in self.robots_for(method):
                reason = test(chain)
                if reason is not None:
                    found.append((method, chain, reason))
        return found


@dataclass
class BenchmarkOutcome:
    """What a run did: ``chunks`` planned, ``computed`` now, the ``aggregates``, the report's
    ``index`` and ``summary_csv`` paths, ``wall_s`` [s]."""

    config: BenchmarkConfig
    chunks: list[Chunk]
    computed: list[Chunk]
    aggregates: Aggregates
    index: Path
    summary_csv: Path
    wall_s: float


@dataclass
class PlannedRun:
    """A run planned on disk: ``chunks`` of the config, ``todo`` (those without a partition),
    ``done(chunk, columns, elapsed)`` writes one computed chunk, :meth:`finish` the outputs."""

    config: BenchmarkConfig
    chunks: list[Chunk]
    todo: list[Chunk]
    start: float
    bar: Progress
    on_chunk: Callable[[Chunk], None] | None = None

    def done(self, chunk: Chunk, columns: Columns, elapsed: float) -> None:
        write_partition(Path(self.config.out), chunk, columns, elapsed)
        self.bar.update(chunk.solves)
        if self.on_chunk is not None:
            self.on_chunk(chunk)

    def finish(self, report: bool = True) -> BenchmarkOutcome:
        """Summary CSV and (``report``) the page, from the partitions of :attr:`chunks`."""
        self.bar.close()
        out = Path(self.config.out)
        _drop_stale_partitions(out, self.chunks)
        aggregates = aggregate(out, self.chunks, self.config.not_applicable())
        summary_csv = out / "ik_summary.csv"
        write_summary_csv(summary_csv, aggregates.rows)
        wall = time.perf_counter() - self.start
        index = out / "index.html"
        if report:
            writer = REPORT_WRITERS.get(REPORT_WRITER)
            facts = {**config_facts(self.config), "chunks_planned": len(self.chunks),
                     "chunks_computed": len(self.todo)}  # fmt: skip
            index = writer(out, facts, aggregates, wall)
        return BenchmarkOutcome(
            self.config, self.chunks, self.todo, aggregates, index, summary_csv, wall
        )


def plan_benchmark(
    config: BenchmarkConfig,
    *,
    progress: bool = True,
    on_chunk: Callable[[Chunk], None] | None = None,
) -> PlannedRun:
    """Validate ``config``, prepare ``config.out`` and find the chunks still to compute."""
    config.validate()
    start = time.perf_counter()
    out = Path(config.out)
    results_dir(out).mkdir(parents=True, exist_ok=True)
    remove_temporaries(out)
    chunks = config.chunks()
    todo = missing_chunks(out, chunks)
    bar = Progress(len(chunks), done=len(chunks) - len(todo), enabled=progress)
    return PlannedRun(config, chunks, todo, start, bar, on_chunk)


def run_benchmark(
    config: BenchmarkConfig,
    *,
    progress: bool = True,
    on_chunk: Callable[[Chunk], None] | None = None,
    report: bool = True,
) -> BenchmarkOutcome:
    """Run (or resume) the benchmark of ``config`` and write its outputs into ``config.out``.

    ``on_chunk(chunk)`` is called after each computed chunk's partition is written (a hook for
    tests and embedding programs). Raises InvalidInputError/UnknownNameError on bad input and
    :class:`studies.errors.SchedulerUnreachableError` for a dead scheduler address."""
    if config.executor == POOL:
        raise InvalidInputError("a run on the caller's pool goes through plan_benchmark")
    run = plan_benchmark(config, progress=progress, on_chunk=on_chunk)
    try:
        if run.todo and config.executor == "serial":
            run_serial(run.todo, run.done)
        elif run.todo:
            from cgactl.studies.dask_cluster import dask_client

            log = Path(config.out) / "dask.log"  # Dask's own log, not the terminal
            with dask_client(config.scheduler, config.workers, SCHEDULER_TIMEOUT, log) as client:
                run_dask(client, run.todo, run.done)
    finally:
        run.bar.close()
    return run.finish(report)


def _drop_stale_partitions(out: Path, chunks: list[Chunk]) -> None:
    """Remove partitions of other settings, so ``ik_results.parquet`` is exactly this run."""
    keep = {partition_path(out, c).name for c in chunks}
    for path in results_dir(out).glob("*.parquet"):
        if path.name not in keep:
            path.unlink()


def config_facts(config: BenchmarkConfig) -> dict[str, Any]:
    """The settings the report prints: seed, timeout, samples, methods with docs and options."""
    return {
        "seed": config.seed,
        "targets": config.targets,
        "timeout_s": config.timeout_s,
        "samples": {m: config.samples_for(m) for m in config.methods},
        "chains": {m: list(config.robots_for(m)) for m in config.methods},
        "robots": [(r, arm_spec(r).description) for r in config.robots],
        "methods": [
            (m, METHODS.get(m).doc_for(config.targets), config.options_for(m))
            for m in config.methods
        ],
        "not_applicable": config.not_applicable(),
        "executor": EXECUTOR_TEXT.get(config.executor)
        or (config.scheduler or f"dask LocalCluster, {config.workers} workers"),
    }


def short_config(
    out: Path,
    *,
    samples: int = 200,
    nlp_samples: int = 20,
    workers: int = 2,
    executor: str = "dask",
    robots: tuple[str, ...] | None = None,
    samples_by_method: dict[str, int] | None = None,
    robots_by_method: dict[str, tuple[str, ...]] | None = None,
    scheduler: str | None = None,
    methods: tuple[str, ...] | None = None,
    options_by_method: dict[str, dict[str, Any]] | None = None,
) -> BenchmarkConfig:
    """The config of a short run (see :func:`run_short_benchmark` for the arguments)."""
    counts = {"nlp": nlp_samples} if "nlp" in (methods or METHODS.names()) else {}
    counts.update(samples_by_method or {})
    return BenchmarkConfig(
        robots=tuple(arm_names()) if robots is None else robots,
        methods=tuple(METHODS.names()) if methods is None else methods,
        samples=samples,
        samples_by_method=tuple(sorted(counts.items())),
        robots_by_method=tuple(sorted((robots_by_method or {}).items())),
        options_by_method=tuple(
            (m, tuple(sorted(o.items()))) for m, o in sorted((options_by_method or {}).items())
        ),
        executor=executor,
        scheduler=scheduler,
        workers=workers,
        out=Path(out),
    )


def run_short_benchmark(
    out: Path,
    *,
    progress: bool = False,
    report: bool = True,
    **settings: Any,
) -> BenchmarkOutcome:
    """The paper report's short run: every method on ``robots`` (default every chain; a method
    of ``robots_by_method`` on its own subset), ``samples`` per chain (``nlp_samples`` for
    ``nlp``; ``samples_by_method`` overrides any method), into ``out``, on a local cluster of
    ``workers`` or the running ``scheduler``; ``methods`` default every method
    (``settings``: the keywords of :func:`short_config`).
    ``outcome.index`` is its index.html and ``outcome.aggregates.rows`` the summary table (also
    ik_summary.csv)."""
    return run_benchmark(short_config(out, **settings), progress=progress, report=report)
