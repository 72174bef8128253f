"""Where study cases run: a small registry of executors, picked by ``--executor``.

- ``local``: the runner's own pool (:func:`studies.runner.run_local`): ``jobs`` processes,
  in this process for ``jobs == 1``, one progress bar per case (percent of simulated time).
- ``dask``: ``dask.distributed`` (:func:`studies.dask_cluster.dask_client`): a
  ``LocalCluster`` of ``workers`` processes started and stopped for the run, or an existing
  scheduler at ``scheduler``. A worker runs the case function and returns the result; this
  process writes it (atomically, :func:`studies.results.write_case`), so the workers need no
  shared disk. Progress: one line per finished case. A worker that dies has its case rerun by
  the scheduler; a case that keeps killing workers is left missing (a rerun computes it). A
  lost scheduler stops the run with :class:`studies.errors.SchedulerLostError` (the cases not
  finished are left missing); Dask's own log goes to ``log_file`` (``<out>/dask.log``).

Every executor writes the same results for the same cases: the case functions are
deterministic and do not depend on where, or in which order, they run.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Any

from cgactl.errors import InvalidInputError
from cgactl.registry import Registry
from cgactl.studies.errors import SchedulerLostError
from cgactl.studies.results import CaseResult, append_log, write_case
from cgactl.studies.runner import CaseExecutor, CaseFn, PendingCase, case_info, run_local
from cgactl.studies.spec import CaseSpec

#: Seconds to wait for a remote scheduler (the command answers well within 10 s).
SCHEDULER_TIMEOUT = 5.0

Failure = tuple[str, str, str]


@dataclass(frozen=True)
class ExecutorOptions:
    """``jobs``: local processes; ``scheduler``: a running Dask scheduler's address (None: a
    local cluster); ``workers``: processes of that local cluster (None: ``jobs``);
    ``log_file``: where Dask's own log goes (None: the terminal)."""

    jobs: int = 2
    scheduler: str | None = None
    workers: int | None = None
    log_file: str | None = None


@dataclass(frozen=True)
class ExecutorEntry:
    """``make(options)`` returns the function that runs the pending cases; ``doc`` says how;
    ``uses``: the :class:`ExecutorOptions` fields it reads beyond ``jobs`` (the command
    refuses the others' flags instead of ignoring them)."""

    doc: str
    make: Callable[[ExecutorOptions], CaseExecutor]
    uses: tuple[str, ...] = ()


def unused_options(name: str, options: ExecutorOptions) -> list[str]:
    """The fields of ``options`` set (not None) that the executor ``name`` does not read."""
    entry = EXECUTORS.get(name)
    return [
        key
        for key in ("scheduler", "workers")
        if getattr(options, key) is not None and key not in entry.uses
    ]


EXECUTORS: Registry[ExecutorEntry] = Registry("executor", "cgactl.study_executors")


def make_executor(name: str, options: ExecutorOptions) -> CaseExecutor:
    """The executor ``name`` bound to ``options`` (UnknownNameError for an unknown name)."""
    return EXECUTORS.get(name).make(options)


@contextmanager
def executor_session(name: str, options: ExecutorOptions) -> Iterator[ExecutorOptions]:
    """The options for a whole command: for ``dask`` without a scheduler, one local cluster
    started here serves every run of the command (its address in ``scheduler``), so the study
    cases and the paper add-ons share warm workers; otherwise ``options`` unchanged."""
    EXECUTORS.get(name)
    if name != "dask" or options.scheduler is not None:
        yield options
        return
    from cgactl.studies.dask_cluster import dask_client

    workers = options.jobs if options.workers is None else options.workers
    with dask_client(None, workers, SCHEDULER_TIMEOUT, options.log_file) as client:
        yield replace(options, scheduler=str(client.scheduler.address), workers=workers)


def _compute(case: CaseSpec, case_fn: CaseFn) -> tuple[CaseResult | None, Failure | None, float]:
    """Run one case on a worker: ``(result, failure, seconds)``; a raising case is a failure."""
    start = time.perf_counter()
    try:
        return case_fn(case, _no_progress), None, time.perf_counter() - start
    except Exception as exc:  # a failing case is recorded, the others go on
        failure = (type(exc).__name__, str(exc) or repr(exc), traceback.format_exc(limit=8))
        return None, failure, time.perf_counter() - start


def _no_progress(fraction: float) -> None:
    """Workers report no partial progress; the driver reports each finished case."""


def _write(pending: PendingCase, result: CaseResult | None, failure: Failure | None,
           elapsed: float) -> str:  # fmt: skip
    case, cases_dir, _ = pending
    write_case(cases_dir, case.name, case.fingerprint(), elapsed, result, failure, case_info(case))
    status = "ok" if failure is None else "failed"
    append_log(cases_dir.parent, f"computed {case.name} {status} {elapsed:.3f}")
    return status


def run_dask(client: Any, todo: list[PendingCase], case_fn: CaseFn, bars: Any) -> None:
    """Every pending case on the client's cluster; each result is written as it arrives.
    SchedulerLostError when the scheduler goes away (the unfinished cases are not written)."""
    from distributed import as_completed

    from cgactl.studies.dask_cluster import scheduler_lost

    futures = {
        client.submit(_compute, case, case_fn, key=f"case-{case.study.name}-{case.name}",
                      pure=False): (case, cases_dir, outcome)
        for case, cases_dir, outcome in todo
    }  # fmt: skip
    for future in as_completed(futures):
        pending = futures[future]
        case, _, outcome = pending
        elapsed = None
        try:
            result, failure, elapsed = future.result()
            status = _write(pending, result, failure, elapsed)
        except Exception as exc:  # KilledWorker (left missing) or a result that cannot be written
            if scheduler_lost(exc):
                raise SchedulerLostError(str(client.scheduler.address)) from None
            status = "worker died" if type(exc).__name__ == "KilledWorker" else "failed"
            if status == "failed":
                failure = (type(exc).__name__, str(exc), traceback.format_exc(limit=8))
                _write(pending, None, failure, 0.0)
        future.release()
        bars.finish(f"{case.study.name}/{case.name}", status, elapsed)
        outcome.computed.append(case.name)


def _dask(options: ExecutorOptions) -> CaseExecutor:
    workers = options.jobs if options.workers is None else options.workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InvalidInputError(f"workers must be a whole number >= 1, got {workers!r}")

    def run(todo: list[PendingCase], case_fn: CaseFn, bars: Any) -> None:
        from cgactl.studies.dask_cluster import dask_client

        log = options.log_file
        with dask_client(options.scheduler, workers, SCHEDULER_TIMEOUT, log) as client:
            run_dask(client, todo, case_fn, bars)

    return run


def _local(options: ExecutorOptions) -> CaseExecutor:
    def run(todo: list[PendingCase], case_fn: CaseFn, bars: Any) -> None:
        run_local(todo, case_fn, options.jobs, bars)

    return run


EXECUTORS.register(
    "local", ExecutorEntry("a pool of --jobs local processes, a progress bar per case", _local)
)
EXECUTORS.register(
    "dask",
    ExecutorEntry(
        "dask.distributed: a local cluster of --workers processes, or --scheduler ADDRESS",
        _dask,
        uses=("scheduler", "workers"),
    ),
)
