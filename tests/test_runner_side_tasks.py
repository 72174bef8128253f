"""Side tasks of a study run (studies.runner.SideTask): other work of the same command run on
the cases' pool after the cases, each result handed back to this process; a side task that
raises ends the run only after every case is written."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from studies.runner import SideTask, run_study
from studies.spec import expand_cases, load_study
from tests.study_fixtures import standin_case, write_study


def square_and_pid(x: int) -> tuple[int, int]:
    """A picklable side task: ``x²`` and the id of the process that computed it."""
    return x * x, os.getpid()


def broken(x: int) -> int:
    raise ValueError(f"side task {x} is broken")


@pytest.mark.parametrize("jobs", [1, 2])
def test_side_tasks_run_on_the_pool_after_the_cases(tmp_path: Path, jobs: int) -> None:
    study = load_study(write_study(tmp_path, duration=0.2))
    got: dict[int, tuple[int, int]] = {}
    tasks = [SideTask(square_and_pid, (x,), lambda r, x=x: got.__setitem__(x, r)) for x in range(5)]
    outcome = run_study(study, tmp_path / "out", case_fn=standin_case, jobs=jobs, progress=False,
                        side_tasks=tasks)  # fmt: skip
    assert sorted(outcome.computed) == sorted(c.name for c in expand_cases(study))
    assert {x: r[0] for x, r in got.items()} == {x: x * x for x in range(5)}
    pids = {r[1] for r in got.values()}
    assert (pids == {os.getpid()}) if jobs == 1 else (os.getpid() not in pids)


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_raising_side_task_ends_the_run_after_every_case_is_written(
    tmp_path: Path, jobs: int
) -> None:
    study = load_study(write_study(tmp_path, duration=0.2))
    got: list[int] = []
    tasks = [SideTask(broken, (1,), got.append), SideTask(square_and_pid, (3,), got.append)]
    with pytest.raises(ValueError, match="side task 1 is broken"):
        run_study(study, tmp_path / "out", case_fn=standin_case, jobs=jobs, progress=False,
                  side_tasks=tasks)  # fmt: skip
    cases = tmp_path / "out" / study.name / "cases"
    assert sorted(p.stem for p in cases.glob("*.json")) == sorted(
        c.name for c in expand_cases(study)
    )
    assert len(got) == 1  # the other side task still ran
