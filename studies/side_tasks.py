"""Other work of a study run on the cases' pool: :class:`SideTask` (the paper add-ons' tasks,
the report's figures and replays), run in this process without a pool, and
:class:`StudiesReady`, which hands out each study's ``study_done`` tasks once its cases are done.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Future
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from cgactl.studies.local_pool import LocalPool

if TYPE_CHECKING:
    from cgactl.studies.runner import PendingCase, StudyHook, StudyOutcome


@dataclass(frozen=True)
class SideTask:
    """``fn(*args)`` run on a worker (both picklable; in this process for ``jobs <= 1``), then
    ``done(result)`` here. An exception of either is raised after every case has finished;
    with ``failed``, an exception of ``fn`` (or of a pool that broke) goes to it instead."""

    fn: Callable[..., Any]
    args: tuple[Any, ...]
    done: Callable[[Any], None]
    failed: Callable[[BaseException], None] | None = None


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
        from cgactl.studies.runner import collect_records

        collect_records(outcome)
        return list(self.hook(outcome))

    def initial(self) -> list[SideTask]:
        """The tasks of the studies with no case to run."""
        return [t for o in self.first for t in self._ready(o)]

    def finished(self, outcome: StudyOutcome) -> list[SideTask]:
        """One case of ``outcome`` finished: the study's tasks if it was the last one."""
        self.left[id(outcome)] -= 1
        return self._ready(outcome) if self.left[id(outcome)] == 0 else []


def run_side_serially(tasks: Sequence[SideTask], errors: list[BaseException]) -> None:
    for task in tasks:
        try:
            result = task.fn(*task.args)
        except Exception as exc:
            side_failed(task, exc, errors)
            continue
        try:
            task.done(result)
        except Exception as exc:  # raised once the cases are safe on disk
            errors.append(exc)


def side_failed(task: SideTask, exc: BaseException, errors: list[BaseException]) -> None:
    """``fn`` of ``task`` raised ``exc``: to its ``failed``, else raised at the end."""
    if task.failed is None:
        errors.append(exc)
    else:
        task.failed(exc)


def submit_side(
    pool: LocalPool,
    side: dict[Future[Any], SideTask],
    tasks: Sequence[SideTask],
    errors: list[BaseException],
) -> None:
    """Put ``tasks`` on the pool (one that broke meanwhile: each task's ``failed``, else the
    error is raised at the end)."""
    for task in tasks:
        try:
            side[pool.submit(task.fn, *task.args)] = task
        except (BrokenProcessPool, RuntimeError) as exc:
            side_failed(task, exc, errors)
