"""The report's tasks on the cases' pool (reports.report_plan): a study's figures and replays
start as soon as its own cases are on disk, and the report they make is the one a single
process writes after every case (tables, figures and replays byte-equal, the same links)."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import pytest

from cgactl.reports.comparison_page import decode_scene
from cgactl.reports.index import replay_task, write_report
from cgactl.reports.replay import MAX_FPS, decode_commands
from cgactl.reports.report_plan import ReportPlan
from cgactl.studies.results import CaseResult
from cgactl.studies.runner import ProgressFn, SideTask, StudyOutcome, run_studies
from cgactl.studies.spec import CaseSpec, StudySpec, expand_cases, load_study
from tests.study_fixtures import standin_case, write_study

#: [s] of the stand-in study whose cases finish first, and of the one still running then
FAST, SLOW = 0.2, 2.4


def _studies(directory: Path) -> list[StudySpec]:
    """A fast stand-in study with its comparison replay and one replay per method (the paper
    arm), a slow one with its comparison replay, and a fast one without replays."""
    specs = []
    for name, duration, replay in (
        ("fast", FAST, '"per-method"'),
        ("slow", SLOW, '"comparison"'),
        ("plain", FAST, ""),
    ):
        path = write_study(directory, name=name, duration=duration)
        if replay:
            path.write_text(path.read_text().replace("replay = false", f"replay = {replay}"))
        specs.append(load_study(path))
    return specs


def _files(out: Path) -> dict[str, bytes]:
    """Every report file under ``out`` but the page and the cases' own files (their timings)."""
    skip = ("index.html", "run.log")
    return {
        p.relative_to(out).as_posix(): p.read_bytes()
        for p in sorted(out.rglob("*"))
        if p.is_file() and p.name not in skip and "cases" not in p.relative_to(out).parts
        and not p.name.startswith(".")
    }  # fmt: skip


UUID = re.compile(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")


def _plain(value: Any) -> Any:
    """Decoded msgpack with its extension objects as ``(code, bytes)``."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if hasattr(value, "type") and hasattr(value, "data") and isinstance(value.data, bytes):
        return ("ext", value.type, value.data)
    return value


def _replay_text(page: bytes) -> str:
    """A replay's commands with MeshCat's random object ids numbered by first appearance."""
    html = page.decode("utf-8")
    commands = decode_scene(html)[0] if "replay-tracks" in html else decode_commands(html)
    text = repr(_plain(commands))
    ids: dict[str, str] = {}
    return UUID.sub(lambda m: ids.setdefault(m.group(0), f"id{len(ids)}"), text)


def _sections(index: Path) -> str:
    """The page without its timing line."""
    return re.sub(r"<p>\d+ studies;.*?</p>", "", index.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def studies(tmp_path_factory: pytest.TempPathFactory) -> list[StudySpec]:
    return _studies(tmp_path_factory.mktemp("plan-studies"))


@pytest.mark.processes
def test_pooled_report_equals_the_one_process_report(
    studies: list[StudySpec], tmp_path: Path
) -> None:
    pooled_out, single_out = tmp_path / "pooled", tmp_path / "single"
    plan = ReportPlan(pooled_out)
    called: list[tuple[str, list[str]]] = []  # study, and the slow study's cases on disk then

    def hook(outcome: StudyOutcome) -> list[SideTask]:
        written = sorted(p.stem for p in (pooled_out / "slow" / "cases").glob("*.json"))
        called.append((outcome.study.name, written))
        return plan.tasks(outcome)

    pooled = run_studies(
        studies, pooled_out, case_fn=standin_case, jobs=2, progress=False, study_done=hook
    )
    write_report(pooled_out, pooled, [], jobs=2, plan=plan)
    single = run_studies(studies, single_out, case_fn=standin_case, jobs=1, progress=False)
    write_report(single_out, single, [], jobs=1)

    assert sorted(name for name, _ in called) == ["fast", "plain", "slow"]
    slow_cases = [c.name for c in expand_cases(studies[1])]
    fast_written = dict(called)["fast"]
    assert fast_written != sorted(slow_cases)  # the fast study's report began before
    assert len(plan.figures) == 3 and len(plan.replays) == 3  # the fast study's 3 ok cases
    assert sorted(plan.comparisons) == ["fast", "slow"]

    pooled_files, single_files = _files(pooled_out), _files(single_out)
    assert sorted(pooled_files) == sorted(single_files)
    assert any(name.endswith(".png") for name in pooled_files)
    replays = sorted(name for name in pooled_files if "/replay_" in name)
    assert replays == [
        "fast/replay_cga.html", "fast/replay_comparison.html", "fast/replay_pinocchio.html",
        "fast/replay_qp.html", "slow/replay_comparison.html",
    ]  # fmt: skip
    for name, content in single_files.items():
        if name.endswith(".html") and "/replay_" in name:  # equal but for MeshCat's uuid4 ids
            assert _replay_text(pooled_files[name]) == _replay_text(content), name
            if name.endswith("comparison.html"):
                pooled_tracks = decode_scene(pooled_files[name].decode("utf-8"))[1]
                assert pooled_tracks == decode_scene(content.decode("utf-8"))[1], name
        else:
            assert pooled_files[name] == content, name
    assert _sections(pooled_out / "index.html") == _sections(single_out / "index.html")


def test_plan_builds_a_study_whose_tasks_did_not_come_back(
    studies: list[StudySpec], tmp_path: Path
) -> None:
    outcomes = run_studies(studies[2:], tmp_path, case_fn=standin_case, jobs=1, progress=False)
    plan = ReportPlan(tmp_path)
    plan.tasks(outcomes[0])  # planned, never run
    reports = plan.reports(outcomes)
    assert [Path(f).name for f in reports[0].figures][:2] == ["position.png", "orientation.png"]
    assert sorted(reports[0].tables) == ["csv", "html", "md"]


def test_one_process_runs_the_hook_tasks_after_the_cases(
    studies: list[StudySpec], tmp_path: Path
) -> None:
    plan = ReportPlan(tmp_path)
    outcomes = run_studies(
        studies[:1], tmp_path, case_fn=standin_case, jobs=1, progress=False, study_done=plan.tasks
    )
    assert list(plan.figures) == ["fast"]
    assert sorted(case for _, case in plan.replays) == sorted(outcomes[0].records)


def test_replay_of_the_kept_samples_equals_the_replay_of_every_sample(
    studies: list[StudySpec], tmp_path: Path
) -> None:
    import numpy as np

    from cgactl.reports.replay import write_replay
    from cgactl.studies.robot_spec import load_robot

    outcome = run_studies(studies[1:2], tmp_path, case_fn=standin_case, jobs=1, progress=False)[0]
    entry = load_robot(outcome.study)
    for case, record in outcome.records.items():
        path, problem, _ = replay_task(outcome, case, tmp_path)
        assert path is not None and not problem
        arrays = record.arrays()
        assert arrays["t"].size > 1.5 * SLOW * MAX_FPS  # 50 Hz samples: the replay drops some
        frames = [{"arm": q} for q in arrays["arm.q"]]  # every sample, as the replay once did
        reference = write_replay(
            tmp_path / "every.html", entry.model, entry.visual_model, arrays["t"],
            np.array([entry.configuration(f) for f in frames]),
            root_placements=np.array([entry.root_in_world(f) for f in frames]),
            reference_path=arrays["arm.ref_position"], ee_trace=arrays["arm.position"],
            target=arrays["arm.ref_position"], entities=record.info.get("tasks"),
            up_axis=entry.up_axis, title=f"{outcome.study.title} — {case}",
        )  # fmt: skip
        mine = (tmp_path / path).read_bytes()
        assert _replay_text(mine) == _replay_text(reference.read_bytes())


def dies_on_slow_qp(case: CaseSpec, progress: ProgressFn) -> CaseResult:
    """The stand-in case, but the worker running ``slow/qp`` dies (as if killed)."""
    if (case.study.name, case.name) == ("slow", "qp"):
        os._exit(1)
    result: CaseResult = standin_case(case, progress)
    return result


@pytest.mark.processes
def test_a_dead_worker_leaves_its_cases_missing_and_the_report_whole(
    studies: list[StudySpec], tmp_path: Path
) -> None:
    plan = ReportPlan(tmp_path)
    outcomes = run_studies(studies, tmp_path, case_fn=dies_on_slow_qp, jobs=2, progress=False,
                           study_done=plan.tasks)  # fmt: skip
    assert "qp" in outcomes[1].missing
    index = write_report(tmp_path, outcomes, [], jobs=2, plan=plan)
    assert plan.failed  # the broken pool took no more tasks: those studies were built here
    page = index.read_text(encoding="utf-8")
    assert "case qp is missing" in page
    for outcome in outcomes:
        if any(r.status == "ok" for r in outcome.records.values()):
            assert (outcome.study_dir / "figures" / "position.png").exists()
            assert f"{outcome.study.name}/figures/position.png" in page
