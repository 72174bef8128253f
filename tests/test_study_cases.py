"""Real study cases: stored series against closed forms and Pinocchio, failures with reasons."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cgactl import robots
from cgactl.reports.index import build_study_report
from cgactl.studies.cases import run_case
from cgactl.studies.runner import run_study
from cgactl.studies.spec import expand_cases, load_study

CONVENTIONS = 'conventions = "step k sees ref(t_k); the feed-forward enters inside the law"\n'


def study_file(tmp_path: Path, body: str, name: str = "s") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(f'name = "{name}"\n{CONVENTIONS}{body}')
    return path


ARM = """
robot = "paper_arm"
dt = 0.001
duration = 1.0
transient = 0.5
store_every = 50
metrics = ["position_max", "limit_violation_steps"]
{extra}
[reference]
type = "circle"

[[methods]]
name = "cga"
kind = "cga"

[[methods]]
name = "pinocchio"
kind = "pinocchio"

[[methods]]
name = "qp"
kind = "qp"
"""


def test_arm_case_series_match_eq46_and_pinocchio(tmp_path: Path) -> None:
    study = load_study(study_file(tmp_path, ARM.format(extra="")))
    cases = {c.name: c for c in expand_cases(study)}
    results = {name: run_case(case, lambda f: None) for name, case in cases.items()}
    a = results["cga"].arrays
    t = a["t"]
    np.testing.assert_array_equal(t, np.arange(0, 1001, 50) * 1e-3)
    eq46 = np.stack([np.full_like(t, 0.75), 0.45 * np.cos(2 * t), 0.75 + 0.45 * np.sin(2 * t)], 1)
    np.testing.assert_allclose(a["arm.ref_position"], eq46, rtol=0, atol=1e-15)
    entry = robots.load("paper_arm")
    for k in (0, 7, 20):  # the stored tool point is Pinocchio's at the stored q
        tool = entry.frame_placement({"arm": a["arm.q"][k]}, "tool")
        np.testing.assert_allclose(a["arm.position"][k], tool[:3, 3], rtol=0, atol=1e-12)
        np.testing.assert_allclose(a["arm.direction"][k], tool[:3, 2], rtol=0, atol=1e-12)
    error = np.linalg.norm(a["arm.position"] - a["arm.ref_position"], axis=1)
    np.testing.assert_allclose(a["arm.position_error"], error, rtol=0, atol=1e-15)
    q_pin = results["pinocchio"].arrays["arm.q"]
    assert np.abs(a["arm.q"] - q_pin).max() <= 1e-9
    assert results["cga"].metrics["pose_discrepancy_max"] <= 1e-12
    assert results["cga"].metrics["position_max"] == pytest.approx(error.max(), abs=1e-3)
    assert results["qp"].info["kind"] == "qp"


def test_limit_override_makes_clik_violate_and_qp_hold(tmp_path: Path) -> None:
    path = study_file(tmp_path, ARM.format(extra="[limits.upper]\njoint3 = 0.4\n"))
    out = run_study(load_study(path), tmp_path / "out", case_fn=run_case, jobs=1, progress=False)
    metrics = {name: r.metrics for name, r in out.records.items()}
    assert metrics["cga"]["limit_violation_steps"] > 0
    assert metrics["qp"]["limit_violation_steps"] == 0.0
    q3 = out.records["qp"].arrays()["arm.q"][:, 2]
    assert 0.39 < q3.max() <= 0.4 + 1e-9  # held at the limit


def test_diverging_and_unreachable_cases_record_their_reasons(tmp_path: Path) -> None:
    body = ARM.format(extra="").replace('name = "pinocchio"\nkind = "pinocchio"',
                                        'name = "wild"\nkind = "cga"\nk1 = 3000.0')  # fmt: skip
    out = run_study(load_study(study_file(tmp_path, body)), tmp_path / "out", case_fn=run_case,
                    jobs=1, progress=False)  # fmt: skip
    wild = out.records["wild"]
    assert wild.status == "failed"
    assert wild.reason.startswith("SimulationError: simulation stopped at step")
    assert "diverged" in wild.reason and "passed 1000 rad" in wild.reason
    assert out.records["cga"].status == out.records["qp"].status == "ok"

    far = body.replace('type = "circle"', 'type = "circle"\ncentre = [3.0, 0.0, 0.75]')
    out = run_study(load_study(study_file(tmp_path, far, "far")), tmp_path / "out",
                    case_fn=run_case, jobs=1, progress=False)  # fmt: skip
    for record in out.records.values():
        assert record.status == "failed"
        assert record.reason.startswith("UnreachableReferenceError: unreachable reference")
        assert "paper_arm chain 'arm' reaches at most 1.9" in record.reason


def test_qp_start_outside_the_limits_is_a_recorded_failure(tmp_path: Path) -> None:
    extra = '[initial]\nconfiguration = "explicit"\nq = [0.0, 0.0, 0.0, 0.0, 0.5, 0.0]\n'
    extra += "[limits.upper]\njoint5 = 0.3\n"
    out = run_study(load_study(study_file(tmp_path, ARM.format(extra=extra))), tmp_path / "out",
                    case_fn=run_case, jobs=1, progress=False)  # fmt: skip
    assert out.records["cga"].status == "ok"
    qp = out.records["qp"]
    assert qp.status == "failed"
    assert qp.reason.startswith("JointLimitError: configuration outside the joint limits at joint5")


def test_biped_case_stores_both_legs_and_the_closure_error(tmp_path: Path) -> None:
    body = """
robot = "paper_biped"
duration = 0.5
transient = 0.2
store_every = 25
metrics = ["position_max", "closure_position_max"]
[reference]
type = "biped_vertical"
[[methods]]
name = "cga"
kind = "cga"
gains = [1.9, 1.9, 1.9, 3.2, 3.2, 3.2]
"""
    case = expand_cases(load_study(study_file(tmp_path, body)))[0]
    result = run_case(case, lambda f: None)
    a = result.arrays
    t = a["t"]
    hip = np.stack([np.full_like(t, 0.3238), 4.2 - 0.3 * np.sin(0.5 * np.pi * t),
                    np.full_like(t, 1.1)], 1)  # fmt: skip
    for leg in ("left_leg", "right_leg"):
        np.testing.assert_allclose(a[f"{leg}.ref_position"], hip, rtol=0, atol=1e-14)
    gap = np.linalg.norm(a["left_leg.position"] - a["right_leg.position"], axis=1)
    np.testing.assert_allclose(a["closure_position"], gap, rtol=0, atol=1e-12)
    assert result.metrics["closure_position_max"] == pytest.approx(gap.max(), abs=1e-9)
    assert result.info["chains"] == ["left_leg", "right_leg"]


@pytest.mark.parametrize("mode", ["comparison", "per-method", "none"])
def test_replays_follow_the_study_replay_key(tmp_path: Path, mode: str) -> None:
    """The default writes one comparison replay with every method; "per-method" adds one file
    per method; "none" writes no replay."""
    extra = "" if mode == "comparison" else f'replay = "{mode}"'
    path = study_file(tmp_path, ARM.format(extra=extra).replace("duration = 1.0", "duration = 0.3")
                      .replace("transient = 0.5", "transient = 0.1"))  # fmt: skip
    out = run_study(load_study(path), tmp_path / "out", case_fn=run_case, jobs=1, progress=False)
    report = build_study_report(out, tmp_path / "out")
    assert report.problems == []
    assert sorted(report.replays) == (["cga", "pinocchio", "qp"] if mode == "per-method" else [])
    written = sorted(p.name for p in (tmp_path / "out").rglob("replay_*.html"))
    expected = {
        "comparison": ["replay_comparison.html"],
        "per-method": ["replay_cga.html", "replay_comparison.html", "replay_pinocchio.html",
                       "replay_qp.html"],
        "none": [],
    }[mode]  # fmt: skip
    assert written == expected
    assert report.comparison == ("" if mode == "none" else "s/replay_comparison.html")
    for rel in [*report.replays.values(), *([report.comparison] if report.comparison else [])]:
        replay = tmp_path / "out" / rel
        assert replay.stat().st_size < 10 * 2**20
        assert replay.read_text().lstrip().lower().startswith("<!doctype html")


def test_peak_hold_keeps_the_spike_a_plain_subsample_drops() -> None:
    from cgactl.studies.cases import peak_hold

    x = np.zeros((100, 2))
    x[37, 0] = 50.0  # a one-step spike between stored samples 30 and 40
    x[55, 1] = -7.0
    idx = np.arange(0, 100, 10)
    held = peak_hold(x, idx)
    assert held.shape == (10, 2)
    assert np.abs(x[idx]).max() == 0.0  # the plain subsample misses both
    assert held[3, 0] == 50.0 and held[5, 1] == -7.0  # sign kept, right window
    assert np.count_nonzero(held) == 2
