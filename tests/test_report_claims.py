"""Claims rest on named cases and generalise no further: one gain does not show a condition
on the gain (reports.paper_claims)."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

from cgactl.reports.paper_claims import _decay_k1, _Look, paper_claims


def _outcomes(metrics: dict[str, dict[str, dict[str, float]]]) -> dict[str, Any]:
    """Stand-in outcomes {study: {case: {metric: value}}}, every case 'ok'."""
    return {
        study: SimpleNamespace(
            records={c: SimpleNamespace(status="ok", metrics=m) for c, m in cases.items()},
            study=SimpleNamespace(transient=5.0),
        )
        for study, cases in metrics.items()
    }


def _claim(claims: list[Any], source: str) -> Any:
    return next(c for c in claims if c.source.startswith(source))


def test_single_circle_run_does_not_claim_every_k1() -> None:
    look = _Look(_outcomes({"paper_arm_circle": {"cga": {"decay_rate": 0.9994}}}))
    k1 = _decay_k1(look)
    assert look.used == ["paper_arm_circle/cga"]
    assert "every k₁ > 0" not in k1.verdict and "for every" not in k1.verdict
    assert k1.verdict.startswith("consistent with the erratum on 1 case (k₁ = 1) only")
    assert "does not test the stability condition" in k1.verdict


def test_sweep_with_a_gain_below_one_confirms_on_the_named_cases() -> None:
    rates = {"cga-k1_0.5": 0.5004, "cga-k1_1": 1.0002, "cga-k1_10": 10.06}
    sweep = {case: {"decay_rate": rate} for case, rate in rates.items()}
    claims = paper_claims(_outcomes({"gain_sweep": sweep}))
    k1 = _claim(claims, "ERRATA eq. 34")
    assert k1.cases == ("gain_sweep/cga-k1_0.5", "gain_sweep/cga-k1_1", "gain_sweep/cga-k1_10")
    assert k1.verdict.startswith("erratum confirmed on 3 cases (k₁ = 0.5, 1, 10)")
    assert "k₁ = 0.5 < 1 converges" in k1.verdict


def test_k2_verdict_names_its_gains_and_claims_k2_1_only_when_run() -> None:
    sweep = {"cga-k2_2": {"orientation_decay_rate": 2.01}}
    k2 = _claim(paper_claims(_outcomes({"gain_sweep": sweep})), "ERRATA eq. 41")
    assert k2.cases == ("gain_sweep/cga-k2_2",)
    assert k2.verdict == "erratum confirmed on 1 case (k₂ = 2): local rate within 2% of k₂"


def test_every_claim_names_its_cases_or_says_not_run() -> None:
    sweep = {"cga-k1_1": {"decay_rate": 1.0}, "cga-k2_2": {"orientation_decay_rate": 2.0}}
    claims = paper_claims(_outcomes({"gain_sweep": sweep}))
    assert sum(bool(c.cases) for c in claims) == 2
    for claim in claims:
        assert bool(claim.cases) == (claim.measured != "not in this run"), claim.source
