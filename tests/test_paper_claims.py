"""cgactl.reports.paper_claims: each verdict follows from the measured numbers, not fixed text."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

from cgactl.reports.paper_claims import NOT_RUN, Claim, _chatter, _decay_k1, _decay_k2, _Look


def _decay(look: _Look) -> list[Claim]:
    return [_decay_k1(look), _decay_k2(look)]


def outcomes(metrics: dict[str, dict[str, dict[str, float]]]) -> dict[str, Any]:
    """Stand-in study outcomes: {study: {case: {metric: value}}}, every case 'ok'."""
    return {
        study: SimpleNamespace(
            records={
                case: SimpleNamespace(status="ok", metrics=values) for case, values in cases.items()
            }
        )
        for study, cases in metrics.items()
    }


def sweep(k1_rates: dict[float, float], k2_rates: dict[float, float]) -> dict[str, Any]:
    cases = {f"cga-k1_{k:g}": {"decay_rate": r} for k, r in k1_rates.items()}
    cases |= {f"cga-k2_{k:g}": {"orientation_decay_rate": r} for k, r in k2_rates.items()}
    return outcomes({"gain_sweep": cases})


def test_decay_verdicts_follow_the_rates() -> None:
    good = _decay(_Look(sweep({0.5: 0.4989, 1.0: 1.0, 10.0: 10.05}, {2.0: 2.001})))
    assert good[0].verdict.startswith("erratum confirmed")
    assert good[1].verdict.startswith("erratum confirmed")
    # a 3 % miss at k1 = 1 and an unstable-looking k2 run must not read as confirmed
    bad = _decay(_Look(sweep({0.5: 0.4989, 1.0: 1.03}, {2.0: 1.5})))
    assert bad[0].verdict.endswith(": rate not within 1% of k₁ for k₁ = 1")
    assert bad[1].verdict.endswith(": rate not within 2% of k₂ for k₂ = 2")
    assert _decay(_Look({}))[0].verdict == NOT_RUN


def test_chatter_verdict_follows_the_spectral_share() -> None:
    def claim(circle: float, plain: float, dls: float) -> str:
        look = _Look(
            outcomes(
                {
                    "paper_arm_circle": {"cga": {"chatter_index": circle, "damping_share": 0.0}},
                    "singularity": {
                        "cga_plain": {"chatter_index": plain, "peak_qdot": 700.0},
                        "cga_dls": {"chatter_index": dls, "peak_qdot": 6.0},
                    },
                }
            )
        )
        return _chatter(look).verdict

    assert claim(1e-12, 0.98, 0.03).startswith("not reproduced: the signals are smooth away")
    assert claim(0.2, 0.98, 0.03).startswith("reproduced")
    assert claim(1e-12, 0.005, 0.003) == "not reproduced: the signals are smooth on the circle"
