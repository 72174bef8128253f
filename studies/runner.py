"""Run a study's cases in parallel local processes, resumably, showing their progress.

``run_study(study, out_dir, case_fn=...)`` expands the study into cases, skips every case whose
finished record (same fingerprint) is already on disk unless ``force`` (a recorded failure
counts as finished unless ``retry_failed``), runs the rest on a
:class:`studies.local_pool.LocalPool` (``jobs`` processes that die with the run; in-process
for ``jobs == 1``) and writes each result atomically as soon as it finishes (see
:mod:`studies.results`), holding the output directory's lock (:mod:`studies.run_lock`). A case
function that raises ends only that case: its readable reason is written like a result, with
its cause: a failure of the environment (OSError, MemoryError) is retried by the next run, a
failure of the method only with ``retry_failed``. A case whose files on disk do not verify
(unreadable record, arrays missing or not matching their checksum) is recomputed, and the
reason is printed. A case whose result could not be written stays missing, with the reason in
:attr:`StudyOutcome.unwritten`.

``case_fn(case, progress) -> CaseResult`` must be a picklable top-level function;
``progress(fraction)`` reports 0..1. Runs are deterministic: no randomness is used.

``side_tasks`` (:class:`SideTask`) is other work of the same command (the paper's IK short run)
put on the same pool after the cases, so that no worker idles between the two and no second
pool starts; each task's ``done(result)`` runs in this process as it finishes. ``study_done``
(:data:`StudyHook`) is called in this process as soon as every case of a study is on disk, its
records read; the side tasks it returns go to the same pool at once (the report's figures and
replays of that study, while the other studies' cases still run), or run in this process
after the cases with ``jobs <= 1`` or an ``executor``.
"""

from __future__ import annotations

import sys
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cgactl.studies.case_order import spread_families
from cgactl.studies.local_pool import LocalPool, progress_channel
from cgactl.studies.progress_display import ProgressDisplay
from cgactl.studies.results import (
    ENVIRONMENT_ERRORS,
    CaseRecord,
    CaseResult,
    add_checksum,
    append_log,
    inspect_case,
    remove_stale_temporaries,
    write_case,
)
from cgactl.studies.run_lock import output_lock
from cgactl.studies.side_tasks import SideTask as SideTask  # the runner's public name for it
from cgactl.studies.side_tasks import run_side_serially, side_failed, submit_side
from cgactl.studies.spec import CaseSpec, StudySpec, expand_cases

ProgressFn = Callable[[float], None]
CaseFn = Callable[[CaseSpec, ProgressFn], CaseResult]
#: A pending case: the case, its ``cases`` directory and the outcome it belongs to.
PendingCase = tuple[CaseSpec, Path, "StudyOutcome"]
#: ``run(todo, case_fn, bars)``: computes and writes every pending case, then per finished case
#: calls ``bars.close("<study>/<case>", status)`` and appends its name to ``outcome.computed``
#: (implementations in :mod:`studies.executors`; None: :func:`run_local`).
CaseExecutor = Callable[[list[PendingCase], CaseFn, Any], None]
#: ``study_done(outcome) -> side tasks``: called once per study, its records complete.
StudyHook = Callable[["StudyOutcome"], Sequence[SideTask]]


@dataclass
class StudyOutcome:
    """What :func:`run_study` did: records of every case, and which ones it computed now."""

    study: StudySpec
    study_dir: Path
    records: dict[str, CaseRecord] = field(default_factory=dict)
    computed: list[str] = field(default_factory=list)
    reused: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    unusable: dict[str, str] = field(default_factory=dict)  # recomputed: why the old one was bad
    unwritten: dict[str, str] = field(default_factory=dict)  # missing: why it was not written


def case_info(case: CaseSpec) -> dict[str, Any]:
    """What every record carries about its case: method name, kind and swept values."""
    return {"method": case.method.name, "kind": case.method.kind, "variant": dict(case.variant)}


def execute_case(
    case: CaseSpec, case_fn: CaseFn, cases_dir: Path, progress: ProgressFn
) -> tuple[str, str, float]:
    """Run one case and write its result or its failure; return ``(name, status, seconds)``."""
    start = time.perf_counter()
    failure = None
    result = None
    cause = "method"
    try:
        result = case_fn(case, progress)
    except Exception as exc:  # a failing case is recorded, the others go on
        failure = (type(exc).__name__, str(exc) or repr(exc), traceback.format_exc(limit=8))
        cause = "environment" if isinstance(exc, ENVIRONMENT_ERRORS) else "method"
    elapsed = time.perf_counter() - start
    write_case(
        cases_dir, case.name, case.fingerprint(), elapsed, result, failure, case_info(case),
        cause,
    )  # fmt: skip
    status = "ok" if failure is None else "failed"
    append_log(cases_dir.parent, f"computed {case.name} {status} {elapsed:.3f}")
    return case.name, status, elapsed


def write_failed(
    case: CaseSpec, cases_dir: Path, exc: BaseException, outcome: StudyOutcome
) -> None:
    """Record that writing ``case``'s result raised ``exc`` (an environment failure, retried by
    the next run); if even that cannot be written the case stays missing, with the reason."""
    failure = (type(exc).__name__, str(exc), traceback.format_exc(limit=8))
    try:
        write_case(
            cases_dir, case.name, case.fingerprint(), 0.0, None, failure, case_info(case),
            "environment",
        )  # fmt: skip
    except OSError:
        outcome.unwritten[case.name] = f"its result could not be written: {failure[0]}: {exc}"


class _QueueProgress:
    """Picklable progress callback that sends ``(case, fraction)`` through the pool's queue."""

    def __init__(self, channel: Any, name: str) -> None:
        self.channel, self.name, self.last = channel, name, -1.0

    def __call__(self, fraction: float) -> None:
        if fraction - self.last >= 0.01 or fraction >= 1.0:
            self.last = fraction
            self.channel.put((self.name, float(fraction)))


def _worker(case: CaseSpec, case_fn: CaseFn, cases_dir: Path) -> tuple[str, str, float]:
    key = f"{case.study.name}/{case.name}"
    return execute_case(case, case_fn, cases_dir, _QueueProgress(progress_channel(), key))


def _pending(
    outcome: StudyOutcome, cases: list[CaseSpec], force: bool, retry_failed: bool
) -> Iterator[CaseSpec]:
    """The cases to compute; the others' verified records go into ``outcome.records``."""
    for case in cases:
        record, problem = inspect_case(outcome.study_dir / "cases", case.name)
        if problem is not None:
            outcome.unusable[case.name] = problem
            message = f"recomputing {outcome.study.name}/{case.name}: {problem}"
            print(message, file=sys.stderr, flush=True)
            append_log(outcome.study_dir, message)
        elif record is not None and record.status == "ok" and not record.digest:
            record = add_checksum(outcome.study_dir / "cases", record)
        if (
            force
            or record is None
            or record.fingerprint != case.fingerprint()
            or (record.status != "ok" and (retry_failed or record.retryable))
        ):
            yield case
        else:
            outcome.records[case.name] = record


def run_study(
    study: StudySpec,
    out_dir: str | Path,
    *,
    case_fn: CaseFn,
    jobs: int = 2,
    force: bool = False,
    retry_failed: bool = False,
    progress: bool = True,
    executor: CaseExecutor | None = None,
    side_tasks: Sequence[SideTask] = (),
    study_done: StudyHook | None = None,
) -> StudyOutcome:
    """Run (or resume) every case of ``study`` into ``out_dir/<study.name>/`` (then the
    ``side_tasks``, see :func:`run_studies`)."""
    outcomes = run_studies(
        [study], out_dir, case_fn=case_fn, jobs=jobs, force=force, retry_failed=retry_failed,
        progress=progress, executor=executor, side_tasks=side_tasks, study_done=study_done,
    )  # fmt: skip
    return outcomes[0]


def run_studies(
    studies: list[StudySpec],
    out_dir: str | Path,
    *,
    case_fn: CaseFn,
    jobs: int = 2,
    force: bool = False,
    retry_failed: bool = False,
    progress: bool = True,
    executor: CaseExecutor | None = None,
    side_tasks: Sequence[SideTask] = (),
    study_done: StudyHook | None = None,
) -> list[StudyOutcome]:
    """Run (or resume) the cases of several studies on one pool of ``jobs`` processes
    (or on ``executor``), then ``side_tasks`` on the same pool (in this process with an
    ``executor``), and each study's ``study_done`` tasks once its cases are on disk, holding
    the lock on ``out_dir``."""
    with output_lock(out_dir) as out:
        return _run_locked(
            studies, out, case_fn, jobs, force, retry_failed, progress, executor,
            list(side_tasks), study_done,
        )  # fmt: skip


def _run_locked(
    studies: list[StudySpec],
    out_dir: Path,
    case_fn: CaseFn,
    jobs: int,
    force: bool,
    retry_failed: bool,
    progress: bool,
    executor: CaseExecutor | None,
    side_tasks: list[SideTask],
    study_done: StudyHook | None,
) -> list[StudyOutcome]:
    outcomes, todo = [], []
    for study in studies:
        outcome = StudyOutcome(study, out_dir / study.name)
        cases_dir = outcome.study_dir / "cases"
        cases_dir.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(cases_dir)
        cases = expand_cases(study)
        pending = list(_pending(outcome, cases, force, retry_failed))
        outcome.reused = [c.name for c in cases if c.name in outcome.records]
        todo += [(case, cases_dir, outcome) for case in pending]
        outcomes.append(outcome)
    bars = ProgressDisplay(len(todo), enabled=progress)
    errors: list[BaseException] = []
    pooled = executor is None and jobs > 1 and study_done is not None
    if executor is not None:
        if todo:
            executor(todo, case_fn, bars)
        run_side_serially(side_tasks, errors)
    elif todo or side_tasks or pooled:
        ready = StudiesReady(outcomes, todo, study_done if pooled else None)
        run_local(todo, case_fn, jobs, bars, side_tasks, errors, ready)
    bars.close()
    for outcome in outcomes:
        collect_records(outcome)
        if study_done is not None and not pooled:
            run_side_serially(study_done(outcome), errors)
    if errors:
        raise errors[0]
    return outcomes


def collect_records(outcome: StudyOutcome) -> None:
    """Read the records of the cases that ran (once): missing ones go to ``outcome.missing``."""
    for case in expand_cases(outcome.study):
        if case.name in outcome.records or case.name in outcome.missing:
            continue
        record, problem = inspect_case(outcome.study_dir / "cases", case.name)
        if record is None:
            outcome.missing.append(case.name)
            if problem and case.name not in outcome.unwritten:
                outcome.unwritten[case.name] = problem
        else:
            outcome.records[case.name] = record


class StudiesReady:
    """Counts each study's unfinished cases; when none is left, reads its records and returns
    the hook's side tasks (no hook: nothing)."""

    def __init__(
        self, outcomes: list[StudyOutcome], todo: list[PendingCase], hook: StudyHook | None
    ) -> None:
        self.hook = hook
        self.left = {id(o): 0 for o in outcomes}
        for _, _, outcome in todo:
            self.left[id(outcome)] += 1
        self.first = [o for o in outcomes if self.left[id(o)] == 0]

    def _ready(self, outcome: StudyOutcome) -> list[SideTask]:
        if self.hook is None:
            return []
        collect_records(outcome)
        return list(self.hook(outcome))

    def initial(self) -> list[SideTask]:
        """The tasks of the studies with no case to run."""
        return [t for o in self.first for t in self._ready(o)]

    def finished(self, outcome: StudyOutcome) -> list[SideTask]:
        """One case of ``outcome`` finished: the study's tasks if it was the last one."""
        self.left[id(outcome)] -= 1
        return self._ready(outcome) if self.left[id(outcome)] == 0 else []


def run_local(
    todo: list[PendingCase],
    case_fn: CaseFn,
    jobs: int,
    bars: ProgressDisplay,
    side_tasks: Sequence[SideTask] = (),
    errors: list[BaseException] | None = None,
    ready: StudiesReady | None = None,
) -> None:
    """The local executor: in this process for ``jobs <= 1``, else a pool of ``jobs``; the
    ``side_tasks`` after the cases, their exceptions appended to ``errors`` (raised if None);
    with ``jobs > 1``, ``ready``'s tasks of each study as soon as its cases are done."""
    caught: list[BaseException] = [] if errors is None else errors
    if jobs > 1:
        _run_parallel(todo, case_fn, jobs, bars, side_tasks, caught, ready)
    else:
        _run_serial(todo, case_fn, bars)
        run_side_serially(side_tasks, caught)
    if errors is None and caught:
        raise caught[0]


def _run_serial(todo: list[PendingCase], case_fn: CaseFn, bars: ProgressDisplay) -> None:
    for case, cases_dir, outcome in todo:
        key = f"{case.study.name}/{case.name}"
        seconds: float | None = None
        try:
            _, status, seconds = execute_case(case, case_fn, cases_dir, bars.callback(key))
        except OSError as exc:  # the result could not be written (disk full, ...)
            status = "failed"
            write_failed(case, cases_dir, exc, outcome)
        bars.finish(key, status, seconds)
        outcome.computed.append(case.name)


def _run_parallel(
    todo: list[tuple[CaseSpec, Path, StudyOutcome]],
    case_fn: CaseFn,
    jobs: int,
    bars: ProgressDisplay,
    side_tasks: Sequence[SideTask],
    errors: list[BaseException],
    ready: StudiesReady | None,
) -> None:
    with LocalPool(jobs) as pool:
        futures: dict[Future[tuple[str, str, float]], tuple[CaseSpec, Path, StudyOutcome]] = {
            pool.submit(_worker, case, case_fn, cases_dir): (case, cases_dir, outcome)
            for case, cases_dir, outcome in spread_families(todo)
        }
        side: dict[Future[Any], SideTask] = {pool.submit(t.fn, *t.args): t for t in side_tasks}
        if ready is not None:
            submit_side(pool, side, ready.initial(), errors)
        while futures or side:
            for key, fraction in pool.messages(timeout=0.05):
                bars.update(key, fraction)
            for done in [f for f in side if f.done()]:
                task = side.pop(done)
                problem = done.exception()
                if problem is not None:
                    side_failed(task, problem, errors)
                    continue
                try:
                    task.done(done.result())
                except Exception as exc:  # raised once the cases are safe on disk
                    errors.append(exc)
            for future in [f for f in futures if f.done()]:
                case, cases_dir, outcome = futures.pop(future)
                seconds = None
                try:
                    _, status, seconds = future.result()
                except BrokenProcessPool:
                    status = "worker died"  # left missing: a rerun computes it
                except Exception as exc:  # the write itself failed: record it if we can
                    status = "failed"
                    write_failed(case, cases_dir, exc, outcome)
                bars.finish(f"{case.study.name}/{case.name}", status, seconds)
                outcome.computed.append(case.name)
                if ready is not None:
                    submit_side(pool, side, ready.finished(outcome), errors)
