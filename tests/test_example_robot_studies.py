"""The shipped studies on robots that are not in robots/: studies/xarm7_circle.toml (an arm
named by its example-robot-data model) and studies/solo12_foot_circle.toml (a legged, floating
model: the foot chain starts at the trunk). Every method tracks; CGA and Pinocchio give the same
joint trajectory; the decay rate is the gain k1 (the corrected eq. 34)."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
import pytest

from cgactl.studies import STUDIES_DIR
from cgactl.studies.cases import run_case
from cgactl.studies.spec import expand_cases, load_study


def _run(job: tuple[str, int]) -> tuple[str, dict[str, Any], np.ndarray]:
    file, index = job
    case = expand_cases(load_study(file))[index]
    result = run_case(case, lambda fraction: None)
    chain = result.info["chains"][0]
    return case.method.kind, dict(result.metrics), result.arrays[f"{chain}.q"]


def _runs(name: str) -> dict[str, tuple[dict[str, Any], np.ndarray]]:
    """The study's cases (cga, pinocchio, qp) on two processes: each test runs only its own
    study, so on two pytest-xdist workers the two studies run side by side, once each."""
    file = str(STUDIES_DIR / f"{name}.toml")
    jobs = [(file, i) for i in range(len(expand_cases(load_study(file))))]
    with ProcessPoolExecutor(2) as pool:
        return {kind: (metrics, q) for kind, metrics, q in pool.map(_run, jobs)}


@pytest.mark.slow
@pytest.mark.parametrize(
    ("study", "k1", "position_ss", "orientation_ss"),
    [("xarm7_circle", 1.0, 5e-3, 1e-3), ("solo12_foot_circle", 2.0, 2e-4, None)],
)
def test_example_robot_studies_track(study, k1, position_ss, orientation_ss):
    cases = _runs(study)
    assert set(cases) == {"cga", "pinocchio", "qp"}
    q_cga, q_pin = cases["cga"][1], cases["pinocchio"][1]
    assert float(np.abs(q_cga - q_pin).max()) <= 1e-9
    for kind, (metrics, _) in cases.items():
        print(
            f"\n{study} {kind}: "
            + ", ".join(
                f"{k} {v:.4g}"
                for k, v in metrics.items()
                if k
                in ("position_max_ss", "decay_rate", "orientation_max_ss", "min_h", "peak_qdot")
            )
        )
        assert metrics["position_max_ss"] < position_ss, kind
        assert abs(metrics["decay_rate"] - k1) < 0.02 * k1, kind
        assert metrics["limit_violation_steps"] == 0
        if orientation_ss is not None:
            assert metrics["orientation_max_ss"] < orientation_ss, kind
    assert cases["cga"][0]["pose_discrepancy_max"] <= 1e-12
