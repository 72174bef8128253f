"""Side tasks of a study run (studies.runner.SideTask): other work of the same command run on
the cases' pool after the cases, each result handed back to this process; a side task that
raises ends the run only after every case is written."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from cgactl.studies.runner import SideTask, StudyOutcome, run_studies, run_study
from cgactl.studies.spec import expand_cases, load_study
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


@pytest.mark.parametrize("jobs", [1, 2])
def test_study_done_tasks_run_once_per_study_with_its_records(tmp_path: Path, jobs: int) -> None:
    fast = load_study(write_study(tmp_path, name="fast", duration=0.2))
    slow = load_study(write_study(tmp_path, name="slow", duration=1.2))
    got: dict[str, tuple[int, int]] = {}
    seen: list[tuple[str, list[str]]] = []

    def hook(outcome: StudyOutcome) -> list[SideTask]:
        seen.append((outcome.study.name, sorted(outcome.records)))
        count = len(outcome.records)
        return [
            SideTask(square_and_pid, (count,), lambda r: got.__setitem__(outcome.study.name, r))
        ]

    outcomes = run_studies([fast, slow], tmp_path / "out", case_fn=standin_case, jobs=jobs,
                           progress=False, study_done=hook)  # fmt: skip
    names = sorted(c.name for c in expand_cases(fast))
    assert sorted(seen) == [("fast", names), ("slow", names)]  # each once, records complete
    assert {s: r[0] for s, r in got.items()} == {"fast": 9, "slow": 9}
    pids = {r[1] for r in got.values()}
    assert (pids == {os.getpid()}) if jobs == 1 else (os.getpid() not in pids)
    assert [sorted(o.records) for o in outcomes] == [names, names]
    if jobs == 2:
        assert [name for name, _ in seen] == ["fast", "slow"]  # as each study's cases finish


def test_a_pooled_addon_finishes_when_its_last_task_is_back() -> None:
    from cgactl.studies.cli import _Finishing
    from cgactl.studies.paper_addons import AddonResult, AddonWork

    results: list[tuple[int, int]] = []
    finished: list[AddonResult] = []

    def finish() -> AddonResult:
        finished.append(AddonResult(name="x", title="x", index=None))
        return finished[-1]

    work = _Finishing(AddonWork([(abs, (1,)), (abs, (2,))], lambda i, r: results.append((i, r)),
                                finish))  # fmt: skip
    work.done(1, 2)
    assert not finished
    work.done(0, 1)
    assert len(finished) == 1 and results == [(1, 2), (0, 1)]
    assert work.finish() is finished[0] and len(finished) == 1
