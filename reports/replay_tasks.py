"""The report's replay tasks: a study's comparison replay (every method in one scene,
:mod:`reports.comparison_replay`) and, for ``replay = "per-method"``, one replay per case
(:mod:`reports.replay`), each a pool task returning ``(relative path or None, problem,
seconds)``."""

from __future__ import annotations

import os
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

from cgactl.studies.runner import StudyOutcome

#: the file name of a study's comparison replay, in the study's directory
COMPARISON_FILE = "replay_comparison.html"


def _kept_run(outcome: StudyOutcome, case: str, entry: Any) -> dict[str, Any]:
    """A case's arrays at the animation's kept frames: ``t`` [s], ``q``, ``roots``, and its
    first chain's reference and tool paths [m] (all samples) and the reference at the frames."""
    from cgactl.reports.replay import MAX_FPS, frame_indices

    record = outcome.records[case]
    arrays = record.arrays()
    chains = list(record.info["chains"])
    # only the samples the animation keeps (it keeps every one of them again): the robot's
    # configuration and root are built for those alone
    kept = frame_indices(np.asarray(arrays["t"], dtype=float), MAX_FPS)
    frames = [{c: arrays[f"{c}.q"][k] for c in chains} for k in kept]
    return {
        "t": arrays["t"][kept],
        "q": np.array([entry.configuration(f) for f in frames]),
        "roots": np.array([entry.root_in_world(f) for f in frames]),
        "reference": arrays[f"{chains[0]}.ref_position"],
        "trace": arrays[f"{chains[0]}.position"],
        "target": arrays[f"{chains[0]}.ref_position"][kept],
        "entities": record.info.get("tasks"),
    }


def _replay(outcome: StudyOutcome, case: str, path: Path) -> None:
    from cgactl.reports.replay import MAX_FPS, write_replay
    from cgactl.studies.robot_spec import load_robot

    entry = load_robot(outcome.study)
    run = _kept_run(outcome, case, entry)
    write_replay(
        path, entry.model, entry.visual_model, run["t"], run["q"],
        root_placements=run["roots"],
        reference_path=run["reference"],
        ee_trace=run["trace"],
        target=run["target"],
        entities=run["entities"],
        up_axis=entry.up_axis,
        title=f"{outcome.study.title} — {case}",
        fps=MAX_FPS,
    )  # fmt: skip


def _comparison(outcome: StudyOutcome, cases: list[str], path: Path) -> None:
    from matplotlib.colors import to_rgb

    from cgactl.reports.comparison_replay import MethodTrack, write_comparison
    from cgactl.reports.figure_style import case_styles
    from cgactl.reports.meshcat_commands import hex_color
    from cgactl.studies.robot_spec import load_robot

    entry = load_robot(outcome.study)
    ok = [c for c, r in outcome.records.items() if r.status == "ok"]  # the figures' cases
    styles = case_styles({c: outcome.records[c].info.get("variant") or {} for c in ok})
    runs = {case: _kept_run(outcome, case, entry) for case in cases}
    tracks = [
        MethodTrack(case, hex_color(np.array(to_rgb(styles[case].colour))), run["t"], run["q"],
                    roots=run["roots"], trace=run["trace"])
        for case, run in runs.items()
    ]  # fmt: skip
    first = runs[cases[0]]
    write_comparison(
        path, entry.model, entry.visual_model, tracks,
        reference_path=first["reference"], target_times=first["t"], target=first["target"],
        entities=first["entities"], up_axis=entry.up_axis,
        title=f"{outcome.study.title} — {', '.join(cases)}",
    )  # fmt: skip


def comparison_cases(outcome: StudyOutcome) -> list[str]:
    """The cases in a study's comparison replay: every ok, un-swept case (none when the
    study's ``replay`` is ``"none"``)."""
    if outcome.study.replay == "none":
        return []
    return [c for c, r in outcome.records.items() if r.status == "ok" and not r.info.get("variant")]


def replay_cases(outcome: StudyOutcome) -> list[str]:
    """The cases that get their own replay: those of the comparison, when the study's
    ``replay`` is ``"per-method"``."""
    return comparison_cases(outcome) if outcome.study.replay == "per-method" else []


def comparison_task(outcome: StudyOutcome, out_dir: Path) -> tuple[str | None, str, float]:
    """The comparison replay of one study (a pool task): ``(relative path or None, problem,
    seconds)``; ``(None, "", 0)`` for a study without one."""
    start = time.perf_counter()
    cases = comparison_cases(outcome)
    if not cases:
        return None, "", 0.0
    path = outcome.study_dir / COMPARISON_FILE
    try:
        _comparison(outcome, cases, path)
    except Exception as exc:
        trace = traceback.format_exc(limit=3)
        problem = f"comparison replay: {type(exc).__name__}: {exc}\n{trace}"
        return None, problem, time.perf_counter() - start
    return os.path.relpath(path, out_dir), "", time.perf_counter() - start


def replay_task(outcome: StudyOutcome, case: str, out_dir: Path) -> tuple[str | None, str, float]:
    """The replay of one case (a pool task): ``(relative path or None, problem, seconds)``."""
    start = time.perf_counter()
    path = outcome.study_dir / f"replay_{case}.html"
    try:
        _replay(outcome, case, path)
    except Exception as exc:
        trace = traceback.format_exc(limit=3)
        problem = f"replay {case}: {type(exc).__name__}: {exc}\n{trace}"
        return None, problem, time.perf_counter() - start
    return os.path.relpath(path, out_dir), "", time.perf_counter() - start
