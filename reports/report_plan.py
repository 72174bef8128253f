"""The report's figures and replays on the cases' pool, each study's as soon as its cases are on
disk, so that the report overlaps the studies still running instead of following every case.

``plan = ReportPlan(out_dir)``; ``plan.prepare()`` imports what the tasks need before the pool
forks its workers; the study runner calls ``plan.tasks(outcome)`` (its ``study_done`` hook)
once a study's records are complete and runs the returned side tasks, costliest first; then
``write_report(..., plan=plan)`` takes every study's :class:`reports.index.StudyReport` from
:meth:`ReportPlan.reports`. Every task writes its own files and its result is filed under its
study and case, so the report does not depend on the order the tasks finish in nor on the
number of workers; a study whose tasks did not all come back is built in this process.
"""

from __future__ import annotations

import functools
from pathlib import Path

from cgactl.reports.index import (
    FIGURE_COST,
    REPLAY_COST,
    StudyReport,
    add_comparison,
    add_replay,
    build_study_report,
    comparison_cases,
    comparison_task,
    figures_task,
    replay_cases,
    replay_task,
    warm_imports,
)
from cgactl.studies.runner import SideTask, StudyOutcome

ReplayResult = tuple[str | None, str, float]


class ReportPlan:
    """The report's tasks, study by study, and their results (see the module docstring)."""

    def __init__(self, out_dir: str | Path) -> None:
        self.out_dir = Path(out_dir)
        self.figures: dict[str, StudyReport] = {}
        self.replays: dict[tuple[str, str], ReplayResult] = {}
        self.comparisons: dict[str, ReplayResult] = {}  # study → its comparison replay
        self.planned: dict[str, list[str]] = {}  # study → its replayed cases
        self.task_seconds = 0.0  # the tasks' time, summed over the pool's processes [s]
        self.failed: dict[str, str] = {}  # study → why one of its tasks did not come back

    def prepare(self) -> None:
        """Import matplotlib, MeshCat and Pinocchio here, before the pool forks its workers."""
        warm_imports()

    def tasks(self, outcome: StudyOutcome) -> list[SideTask]:
        """The figure task, the comparison replay task and the replay tasks of a study whose
        cases are all on disk, costliest first (a task's rough cost: its figures' curves, or
        a replay per method shown)."""
        name = outcome.study.name
        cases = replay_cases(outcome)
        self.planned[name] = cases
        failed = functools.partial(self._failed, name)
        costed = [(FIGURE_COST * (1 + len(outcome.records)), SideTask(
            figures_task, (outcome, self.out_dir), functools.partial(self._figures_done, name),
            failed,
        ))]  # fmt: skip
        compared = comparison_cases(outcome)
        if compared:
            costed.append((REPLAY_COST * len(compared), SideTask(
                comparison_task, (outcome, self.out_dir),
                functools.partial(self._comparison_done, name), failed,
            )))  # fmt: skip
        costed += [
            (REPLAY_COST, SideTask(replay_task, (outcome, case, self.out_dir),
                                   functools.partial(self._replay_done, name, case), failed))
            for case in cases
        ]  # fmt: skip
        costed.sort(key=lambda item: -item[0])  # stable: equal costs keep the records' order
        return [task for _, task in costed]

    def _figures_done(self, study: str, report: StudyReport) -> None:
        self.figures[study] = report
        self.task_seconds += report.seconds

    def _failed(self, study: str, exc: BaseException) -> None:
        """A task of ``study`` did not run (its worker died): :meth:`reports` builds it here."""
        self.failed[study] = f"{type(exc).__name__}: {exc}"

    def _replay_done(self, study: str, case: str, result: ReplayResult) -> None:
        self.replays[study, case] = result
        self.task_seconds += result[2]

    def _comparison_done(self, study: str, result: ReplayResult) -> None:
        self.comparisons[study] = result
        self.task_seconds += result[2]

    def reports(self, outcomes: list[StudyOutcome]) -> list[StudyReport]:
        """Every study's report, as one process builds it: the figures' report, the comparison
        replay, then the replays in the records' order; a study not complete here is built
        now."""
        out = []
        for outcome in outcomes:
            name = outcome.study.name
            cases = self.planned.get(name)
            done = cases is not None and name in self.figures
            compared = bool(comparison_cases(outcome))
            if (not done or any((name, c) not in self.replays for c in cases or [])
                    or (compared and name not in self.comparisons)):  # fmt: skip
                out.append(build_study_report(outcome, self.out_dir))
                continue
            report = self.figures[name]
            if compared:
                add_comparison(report, self.comparisons[name])
            for case in cases or []:
                add_replay(report, case, self.replays[name, case])
            out.append(report)
        return out
