"""The shipped task studies, run in full: cga and pinocchio (the CGA tasks and their Euclidean
twins) give the same joint trajectory to 1e-9 rad at every step; the qp keeps ur5_keep_out's
obstacle under the zero-order hold (constraint_violation_max ≤ 1e-9) while the pseudo-inverse
methods, which only record it, go through it; the pen on the table keeps more manipulability than
the 6-D pose; and the null-space dimensions are dof − rank."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from cgactl.studies import STUDIES_DIR
from cgactl.studies.cases import run_case
from cgactl.studies.spec import expand_cases, load_study

RUNS = {
    "ur5_pen_on_plane": ("cga", "pinocchio", "cga_pose"),
    "panda_look_at": ("cga", "pinocchio"),
    "panda_peg_approach": ("cga", "pinocchio"),
    "ur5_keep_out": ("cga", "pinocchio", "qp"),
    "paper_arm_on_circle": ("cga", "pinocchio"),
}


def _run(job: tuple[str, str]) -> tuple[str, str, np.ndarray, dict[str, Any]]:
    name, case_name = job
    study = replace(load_study(STUDIES_DIR / f"{name}.toml"), store_every=1)
    case = next(c for c in expand_cases(study) if c.name == case_name)
    result = run_case(case, lambda fraction: None)
    return name, case_name, result.arrays["arm.q"], dict(result.metrics)


@pytest.mark.slow
def test_every_task_study_cga_equals_pinocchio_and_the_qp_keeps_clear():
    jobs = [(study, case) for study, cases in RUNS.items() for case in cases]
    with ProcessPoolExecutor(2) as pool:
        runs = {(s, c): (q, m) for s, c, q, m in pool.map(_run, jobs)}
    for study in RUNS:
        q_cga, metrics = runs[(study, "cga")]
        q_pin, _ = runs[(study, "pinocchio")]
        assert q_cga.shape[0] == 10001
        assert float(np.abs(q_cga - q_pin).max()) <= 1e-9, study
        if study != "ur5_keep_out":  # its circle's transient tail: 0.15 m·e^{-5} at t = 5 s
            assert metrics["residual_max_ss"] < 1e-4, (study, metrics["residual_max_ss"])
    keep_out = {c: runs[("ur5_keep_out", c)][1] for c in RUNS["ur5_keep_out"]}
    assert keep_out["qp"]["constraint_violation_max"] <= 1e-9
    assert keep_out["qp"]["clearance_min"] > 0.0
    for case in ("cga", "pinocchio"):  # without the constraint they go through the obstacle
        assert keep_out[case]["constraint_violation_max"] > 0.01
    pen = runs[("ur5_pen_on_plane", "cga")][1]
    pose = runs[("ur5_pen_on_plane", "cga_pose")][1]
    assert pen["min_h"] > pose["min_h"]
    assert pen["residual_max_ss:trace"] < 1e-3 < pose["residual_max_ss:trace"]
    nullspace = {s: runs[(s, "cga")][1]["nullspace_dim"] for s in RUNS}
    assert nullspace == {"ur5_pen_on_plane": 3.0, "panda_look_at": 5.0, "panda_peg_approach": 2.0,
                         "ur5_keep_out": 1.0, "paper_arm_on_circle": 2.0}  # fmt: skip
