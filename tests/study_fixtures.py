"""Stand-in case functions and small study files for the runner and report tests.

``standin_case`` needs no robot: its "run" is the closed-form first-order loop
e(t) = e0 exp(-k1 t) sampled at dt, so results are deterministic and checkable exactly.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from cgactl.errors import SimulationError
from cgactl.studies.results import CaseResult
from cgactl.studies.spec import CaseSpec

STUDY_TOML = """
name = "{name}"
title = "stand-in study"
description = "closed-form first-order loops"
conventions = "step k sees the reference at t_k = k dt; feed-forward inside the law (ZOH)"
robot = "paper_arm"
dt = 0.01
duration = {duration}
transient = 0.1
store_every = 2
metrics = ["position_max", "position_rms_ss", "decay_rate", "peak_qdot"]
replay = false

[reference]
type = "circle"

[[methods]]
name = "cga"
kind = "cga"
k1 = 1.0

[[methods]]
name = "pinocchio"
kind = "pinocchio"
k1 = 2.0

[[methods]]
name = "qp"
kind = "qp"
k1 = 3.0
{extra}
"""


def write_study(directory: Path, name: str = "standin", duration: float = 2.0,
                extra: str = "") -> Path:  # fmt: skip
    """Write a stand-in study file and return its path."""
    path = directory / f"{name}.toml"
    path.write_text(STUDY_TOML.format(name=name, duration=duration, extra=extra))
    return path


def standin_arrays(case: CaseSpec) -> dict[str, np.ndarray]:
    """The exact arrays :func:`standin_case` saves for ``case``."""
    study = case.study
    k1 = float(np.max(case.method.k1))
    t = np.arange(0.0, study.duration + 0.5 * study.dt, study.dt)
    e = 0.1 * np.exp(-k1 * t)
    ref = np.stack([np.cos(t), np.sin(t), np.zeros_like(t)], axis=1)
    pos = ref + e[:, None] * np.array([1.0, 0.0, 0.0])
    qdot = np.stack([np.sin(k1 * t + j) for j in range(6)], axis=1)
    idx = np.arange(0, t.size, study.store_every)
    return {
        "t": t[idx],
        "arm.position": pos[idx],
        "arm.ref_position": ref[idx],
        "arm.direction": np.tile([0.0, 0.0, -1.0], (idx.size, 1)),
        "arm.ref_direction": np.tile([0.0, 0.0, -1.0], (idx.size, 1)),
        "arm.qdot": qdot[idx],
        # a pinocchio case is offset by 1e-12 rad: the table's cross-validation column sees it
        "arm.q": np.cumsum(qdot, axis=0)[idx] * study.dt
        + (1e-12 if case.method.kind == "pinocchio" else 0.0),
        "arm.position_error": e[idx],
        "arm.orientation_angle": np.zeros(idx.size),
        "arm.alpha": np.zeros(idx.size),
        "arm.h": np.full(idx.size, 0.5),
        "arm.sigma_min": np.full(idx.size, 0.2),
    }


def standin_case(case: CaseSpec, progress) -> CaseResult:  # type: ignore[no-untyped-def]
    """A deterministic fake run that takes ~``duration/4`` s; method 'broken' fails."""
    if case.method.name == "broken":
        raise SimulationError(7, 0.07, "q̇ became NaN (stand-in failure)")
    steps = 20
    for k in range(steps):
        time.sleep(case.study.duration / 4 / steps)
        progress((k + 1) / steps)
    arrays = standin_arrays(case)
    k1 = float(np.max(case.method.k1))
    metrics: dict[str, float | None] = {
        "position_max": 0.1,
        "position_rms_ss": float(np.sqrt(np.mean(arrays["arm.position_error"][5:] ** 2))),
        "decay_rate": k1,
        "peak_qdot": 1.0,
        "convergence_time": float("inf"),
    }
    info = {"chains": ["arm"], "kind": case.method.kind, "path": ["compiled"], "path_reason": []}
    if case.method.kind == "pinocchio":  # as a provider without a compiled form would record
        info |= {"path": ["python"], "path_reason": ["no kinematics feed"]}
    return CaseResult(arrays, metrics, info)
