"""The "paper vs reproduction" section: each section-7 claim and each result-changing erratum
next to what this run measured.

``paper_claims(outcomes)`` takes the study outcomes by name and returns :class:`Claim` rows;
a claim whose study or case is not in the run says so instead of guessing, and every claim
names the cases (``study/case``) its measurement and verdict rest on. A verdict generalises
no further than those cases: one gain does not show a condition on the gain.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from cgactl.studies.runner import StudyOutcome


@dataclass(frozen=True)
class Claim:
    """One row: where it comes from, what the paper says, what was measured, the verdict, and
    the cases (``study/case``) the measurement rests on."""

    source: str
    paper: str
    measured: str
    verdict: str
    cases: tuple[str, ...] = ()


NOT_RUN = "not in this run"
#: share of q̇'s spectral energy above 10 Hz that counts as "high-frequency components"
CHATTER_THRESHOLD = 0.01
#: relative tolerance on a fitted decay rate against its prediction (position, direction)
RATE_TOLERANCE_K1 = 0.01
RATE_TOLERANCE_K2 = 0.02


class _Look:
    """Metric and array lookup that returns None for anything missing or failed."""

    def __init__(self, outcomes: Mapping[str, StudyOutcome]) -> None:
        self.outcomes = outcomes
        self.used: list[str] = []  # every ok case looked at, in order

    def record(self, study: str, case: str) -> Any:
        outcome = self.outcomes.get(study)
        record = outcome.records.get(case) if outcome else None
        if record is None or record.status != "ok":
            return None
        self.used.append(f"{study}/{case}")
        return record

    def metric(self, study: str, case: str, key: str) -> float | None:
        record = self.record(study, case)
        value = record.metrics.get(key) if record else None
        return None if value is None else float(value)


def _f(value: float | None, digits: int = 3) -> str:
    return "n/a" if value is None else f"{value:.{digits}g}"


def _tracking(
    look: _Look, study: str, label: str, source: str, paper: str, key: str = "position_max_ss"
) -> Claim:
    err = look.metric(study, "cga", "position_max_ss")
    final = look.metric(study, "cga", "position_final")
    ang = look.metric(study, "cga", "orientation_max_ss")
    closure = look.metric(study, "cga", "closure_angle_max")
    if err is None:
        return Claim(source, paper, NOT_RUN, NOT_RUN)
    outcome = look.outcomes[study]
    text = (
        f"{label}: max |e_p| after the {outcome.study.transient:g} s transient = {_f(err)}, "
        f"max direction error = {_f(ang)} rad, final |e_p| = {_f(final)}"
    )
    if closure is not None:
        text += f"; closure error between the legs' pelvis frames ≤ {_f(closure)} rad"
    judged = err if key == "position_max_ss" else ang
    ok = judged is not None and judged < 1e-2
    return Claim(source, paper, text, "reproduced" if ok else "not reproduced")


def _chatter(look: _Look) -> Claim:
    source, paper = (
        "§7.1, Fig. 6; §8",
        (
            "the control signals show high-frequency components, due to the adaptive "
            "pseudo-inverse of eq. 43"
        ),
    )
    circle = look.metric("paper_arm_circle", "cga", "chatter_index")
    if circle is None:
        return Claim(source, paper, NOT_RUN, NOT_RUN)
    share = look.metric("paper_arm_circle", "cga", "damping_share")
    text = (
        f"eq. 46 circle: share of q̇ energy above 10 Hz = {_f(circle)}, DLS damping active on "
        f"{_f(share)} of the steps (h stays above h_s)"
    )
    plain = look.metric("singularity", "cga_plain", "chatter_index")
    dls = look.metric("singularity", "cga_dls", "chatter_index")
    if plain is not None and dls is not None:
        text += (
            f"; past full reach: plain pseudo-inverse {_f(plain)}, adaptive DLS {_f(dls)} "
            f"(peak |q̇| {_f(look.metric('singularity', 'cga_plain', 'peak_qdot'))} vs "
            f"{_f(look.metric('singularity', 'cga_dls', 'peak_qdot'))} rad/s)"
        )
    if circle >= CHATTER_THRESHOLD:
        verdict = f"reproduced: more than {CHATTER_THRESHOLD:g} of the energy is above 10 Hz"
    elif plain is not None and dls is not None and plain >= CHATTER_THRESHOLD and dls < 0.1 * plain:
        verdict = (
            "not reproduced: the signals are smooth away from singularities; chattering comes "
            f"from the undamped inverse at a singularity, and DLS cuts it {plain / dls:.3g}×"
        )
    else:
        verdict = "not reproduced: the signals are smooth on the circle"
    return Claim(source, paper, text, verdict)


def _eq31(look: _Look) -> Claim:
    source = "ERRATA eq. 31"
    paper = "u₁ from −[(ẋ_ref ∧ k₁ε_p)·e∞] (as printed)"
    record = look.record("paper_arm_circle", "cga")
    if record is None:
        return Claim(source, paper, NOT_RUN, NOT_RUN)
    from cgactl.control.task_errors import position_command_cga, printed_eq31_command

    a = record.arrays()
    k1 = float(np.max(look.outcomes["paper_arm_circle"].study.methods[0].k1))
    samples = range(0, a["t"].size, max(1, a["t"].size // 50))
    printed = corrected = 0.0
    for k in samples:
        args = (a["arm.position"][k], a["arm.ref_position"][k], a["arm.ref_velocity"][k], k1)
        printed = max(printed, float(np.linalg.norm(printed_eq31_command(*args))))
        corrected = max(corrected, float(np.linalg.norm(position_command_cga(*args))))
    text = (
        f"on {len(samples)} samples of the eq. 46 run: max ‖printed eq. 31‖ = {printed:.3g} "
        f"m/s, max ‖corrected command ẋ_ref − k₁ε_p‖ = {corrected:.3g} m/s"
    )
    if printed == 0.0 and corrected > 0.0:
        verdict = "erratum confirmed: the printed law gives u ≡ 0"
    else:
        verdict = f"erratum not confirmed: the printed law gave up to {printed:.3g} m/s"
    return Claim(source, paper, text, verdict)


def _gain_list(values: list[float]) -> str:
    return ", ".join(f"{v:g}" for v in sorted(set(values)))


def _decay_k1(look: _Look) -> Claim:
    source = "ERRATA eq. 34 and the k₁ > 1 condition"
    paper = "eq. 34: ε̇ = (1 − k₁)ε, stable only for k₁ > 1 (the paper simulates k₁ = 1)"
    rows, misses, gains = [], [], []
    for k1 in (0.5, 1.0, 2.0, 10.0):
        rate = look.metric("gain_sweep", f"cga-k1_{k1:g}", "decay_rate")
        if rate is not None:
            gains.append(k1)
            rows.append(f"k₁ = {k1:g}: decay rate {rate:.4g} 1/s (eq. 34 predicts {k1 - 1:g})")
            if not abs(rate - k1) <= RATE_TOLERANCE_K1 * k1:
                misses.append(f"k₁ = {k1:g}")
    circle = look.metric("paper_arm_circle", "cga", "decay_rate")
    if circle is not None:
        gains.append(1.0)
        rows.append(f"paper arm circle, k₁ = 1: fitted rate {circle:.4g} 1/s")
        if not abs(circle - 1.0) <= RATE_TOLERANCE_K1:
            misses.append("the circle run")
    n = len(rows)
    on = f"{n} case{'s' * (n != 1)} (k₁ = {_gain_list(gains)})"
    if not rows:
        verdict = NOT_RUN
    elif misses:
        verdict = f"on {on}: rate not within {RATE_TOLERANCE_K1:.0%} of k₁ for {', '.join(misses)}"
    elif min(gains) < 1.0 < max(gains):
        verdict = (
            f"erratum confirmed on {on}: each fitted rate is within {RATE_TOLERANCE_K1:.0%} of "
            f"k₁ (ε̇ = −k₁ε), and k₁ = {min(gains):g} < 1 converges where eq. 34 predicts "
            "divergence"
        )
    else:
        verdict = (
            f"consistent with the erratum on {on} only: each rate is within "
            f"{RATE_TOLERANCE_K1:.0%} of k₁; no gain below 1 was run, so this does not test "
            "the stability condition (run the gain_sweep study)"
        )
    return Claim(source, paper, "; ".join(rows) or NOT_RUN, verdict)


def _decay_k2(look: _Look) -> Claim:
    rows, misses, gains = [], [], []
    for k2 in (1.0, 2.0, 4.0):
        rate = look.metric("gain_sweep", f"cga-k2_{k2:g}", "orientation_decay_rate")
        if rate is not None:
            gains.append(k2)
            rows.append(f"k₂ = {k2:g}: direction-angle decay {rate:.4g} 1/s")
            if not abs(rate - k2) <= RATE_TOLERANCE_K2 * k2:
                misses.append(f"k₂ = {k2:g}")
    n = len(rows)
    on = f"{n} case{'s' * (n != 1)} (k₂ = {_gain_list(gains)})"
    if not rows:
        verdict = NOT_RUN
    elif misses:
        verdict = f"on {on}: rate not within {RATE_TOLERANCE_K2:.0%} of k₂ for {', '.join(misses)}"
    else:
        verdict = f"erratum confirmed on {on}: local rate within {RATE_TOLERANCE_K2:.0%} of k₂"
        if min(gains) <= 1.0:
            verdict += f", and k₂ = {min(gains):g} (not > 1) converges"
    return Claim(
        "ERRATA eq. 41/42 and the k₂ > 1 condition",
        "V̇ = −k₂ε_L², negative definite for k₂ > 1",
        "; ".join(rows) or NOT_RUN,
        verdict,
    )


def _rank(look: _Look) -> Claim:
    source = "ERRATA eq. 43 (Rank)"
    paper = "α from h = sqrt(det(J Jᵀ)) of J_x and J_L"
    record = look.record("paper_arm_circle", "cga")
    if record is None:
        return Claim(source, paper, NOT_RUN, NOT_RUN)
    from cgactl import robots
    from cgactl.control import manipulability

    chain = robots.load("paper_arm").cga_chain("arm")
    q = record.arrays()["arm.q"]
    h_L, h_x = [], []
    for qk in q[:: max(1, q.shape[0] // 50)]:
        kin = chain.kinematics(qk)
        h_L.append(manipulability(kin.J_L))
        h_x.append(manipulability(kin.J_x))
    text = (
        f"along the eq. 46 run: max h(J_L, 6 Plücker rows) = {max(h_L):.3g}, "
        f"min h(J_x, 3 rows) = {min(h_x):.3g}"
    )
    if max(h_L) < 1e-12 < min(h_x):
        verdict = "erratum confirmed: h(J_L) ≡ 0, so h must be measured on J_x"
    else:
        verdict = "erratum not confirmed on this run"
    return Claim(source, paper, text, verdict)


def _combination(look: _Look) -> Claim:
    source = "ERRATA §7 (combination)"
    paper = "u₁ and u₂ are computed separately; how they combine is not stated"
    stacked = look.metric("paper_arm_circle", "cga", "position_max_ss")
    priority = look.metric("paper_arm_circle", "cga_priority", "position_max_ss")
    if stacked is None or priority is None:
        return Claim(source, paper, NOT_RUN, NOT_RUN)
    text = f"max |e_p| after the transient: stacked {_f(stacked)} m, priority {_f(priority)} m"
    if max(stacked, priority) < 1e-2:
        verdict = "both combinations track; the studies use 'stacked'"
    else:
        verdict = "a combination does not track (max |e_p| ≥ 1 cm after the transient)"
    return Claim(source, paper, text, verdict)


def _closure(look: _Look) -> Claim:
    source = "ERRATA §7.2 (closed chain)"
    paper = "the two legs are controlled independently"
    rows, worst = [], 0.0
    for study in ("paper_biped_vertical", "paper_biped_lateral", "paper_biped_elliptical",
                  "talos_legs_vertical"):  # fmt: skip
        pos = look.metric(study, "cga", "closure_position_max")
        ang = look.metric(study, "cga", "closure_angle_max")
        if pos is not None:
            rows.append(f"{study}: {_f(pos)} apart, {_f(ang)} rad")
            worst = max(worst, ang or 0.0)
    verdict = NOT_RUN if not rows else (
        f"reported: the independent legs disagree on the pelvis orientation by up to "
        f"{worst:.3g} rad ({np.degrees(worst):.3g}°) where the reference does not fix it; "
        "from bent knees they stay close (ERRATA saw 27° from straight legs)"
    )  # fmt: skip
    return Claim(source, paper, "; ".join(rows) or NOT_RUN, verdict)


def _cross_validation(look: _Look) -> Claim:
    source = "design: closed-loop cross-validation"
    paper = "(not in the paper) CGA kinematics equal Pinocchio's"
    rows = []
    for study in ("paper_arm_circle", "paper_biped_vertical", "paper_biped_lateral",
                  "paper_biped_elliptical", "ur5_circle", "panda_circle"):  # fmt: skip
        a, b = look.record(study, "cga"), look.record(study, "pinocchio")
        if a is None or b is None:
            continue
        qa, qb = a.arrays(), b.arrays()
        diff = max(float(np.abs(qa[k] - qb[k]).max()) for k in qa if k.endswith(".q"))
        rows.append(f"{study}: max |q_cga − q_pinocchio| = {diff:.2g} rad")
    worst = max((float(r.rsplit("= ", 1)[1].split()[0]) for r in rows), default=None)
    verdict = NOT_RUN if worst is None else (
        "same joint trajectories" if worst <= 1e-9 else "trajectories differ by more than 1e-9"
    )  # fmt: skip
    return Claim(source, paper, "; ".join(rows) or NOT_RUN, verdict)


def paper_claims(outcomes: Mapping[str, StudyOutcome]) -> list[Claim]:
    """Every claim row, in the order of the paper, each with the cases it rests on."""
    look = _Look(outcomes)
    rows: list[Callable[[], Claim]] = [
        lambda: _tracking(look, "paper_arm_circle", "eq. 46 circle", "§7.1, Fig. 4",
                  "position tracking of the circle: 'the objective of control is fulfilled'"),
        lambda: _tracking(look, "paper_arm_circle", "tool direction [0, 0, -1]", "§7.1, Fig. 5",
                  "orientation tracking of L_ref = [0, 0, -1]", "orientation_max_ss"),
        lambda: _chatter(look),
        lambda: _tracking(look, "paper_biped_vertical", "x_ref (raise/lower)", "§7.2, Figs. 8-11",
                  "the biped raises and lowers its centre of mass: objective fulfilled"),
        lambda: _tracking(look, "paper_biped_lateral", "x_ref1 (lateral)", "§7.2, Fig. 12",
                  "lateral motion x_ref1 is tracked"),
        lambda: _tracking(look, "paper_biped_elliptical", "x_ref2 (elliptical)", "§7.2, Fig. 13",
                  "elliptical motion x_ref2 is tracked"),
        lambda: _eq31(look),
        lambda: _decay_k1(look),
        lambda: _decay_k2(look),
        lambda: _rank(look),
        lambda: _combination(look),
        lambda: _closure(look),
        lambda: _cross_validation(look),
    ]  # fmt: skip
    claims = []
    for row in rows:
        look.used = []
        claim = row()
        claims.append(replace(claim, cases=tuple(dict.fromkeys(look.used))))
    return claims
