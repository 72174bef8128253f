"""Other work of a study run on the cases' pool: :class:`SideTask` (the paper add-ons' tasks,
the report's figures and replays), put on the pool or run in this process without one."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Future
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from cgactl.studies.local_pool import LocalPool


@dataclass(frozen=True)
class SideTask:
    """``fn(*args)`` run on a worker (both picklable; in this process for ``jobs <= 1``), then
    ``done(result)`` here. An exception of either is raised after every case has finished;
    with ``failed``, an exception of ``fn`` (or of a pool that broke) goes to it instead."""

    fn: Callable[..., Any]
    args: tuple[Any, ...]
    done: Callable[[Any], None]
    failed: Callable[[BaseException], None] | None = None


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
