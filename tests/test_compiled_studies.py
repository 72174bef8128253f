"""Every shipped study case on the CGA tracking controller (run through the compiled loop) and
on the Pinocchio one (the compiled step in a Python loop, ``path`` "compiled-step"), against
the Python loop: the same joint trajectories (≤ 1e-12 rad at every step) and the same
metrics. Durations are capped at CAP seconds to keep the suite fast (the cases keep their
reference, gains, start, dt and singular passages; ``singularity`` crosses its singular region
at t ≈ 1.4 s).

A case whose undamped pseudo-inverse chatters through a singularity (``singularity/cga_plain``,
condition numbers ~1e4 and |q̇| up to 1e3 rad/s) is chaotic: the Python loop itself, started
1e-15 rad away, departs from its own trajectory by 1e-3 rad within 50 ms. There the bound is
the Python path's own sensitivity: at every step the compiled path stays within
max(1e-12 rad, SENSITIVITY × the departure of that perturbed Python run), and its metrics are
not compared (no arithmetic reproduces them).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from inner_loop import inner_loop

import cgactl.control
from cgactl.control import use_path
from cgactl.studies import STUDIES_DIR
from cgactl.studies.cases import run_case
from cgactl.studies.spec import CaseSpec, expand_cases, load_study

CAP = 2.5  # [s] longest simulated run here
TOL = 1e-12  # [rad]
PERTURBATION = 1e-15  # [rad] added to q0 for the Python path's own sensitivity
SENSITIVITY = 1e3
#: The fit window of a decay rate ends at the first sample below a level, which a change of
#: 1e-15 in the error can move by one sample: compared to this relative tolerance.
FIT_RTOL = 1e-5
METRIC_RTOL = 1e-9
#: [length or rad] an error this small is rounding: a log-linear fit through it fits noise.
ROUNDING = 1e-10
#: The path each method kind's tracking cases take when the compiled path may run.
PATHS = {"cga": "compiled", "pinocchio": "compiled-step"}
FITTED = {"decay_rate": "position_error", "orientation_decay_rate": "orientation_angle"}


def _cases() -> list[Any]:
    params = []
    for file in sorted(STUDIES_DIR.glob("*.toml")):
        study = load_study(file)
        if study.uses_tasks:
            continue
        short = replace(
            study,
            duration=min(study.duration, CAP),
            transient=min(study.transient, 0.5 * CAP),
            store_every=1,
        )
        for case in expand_cases(short):
            if case.method.kind in PATHS:
                params.append(pytest.param(case, id=f"{study.name}/{case.name}"))
    return inner_loop(params)


def _q(result: Any) -> np.ndarray:
    keys = sorted(k for k in result.arrays if k.endswith(".q"))
    return np.concatenate([result.arrays[k] for k in keys], axis=1)


def _departure(a: Any, b: Any) -> np.ndarray:
    return np.asarray(np.abs(_q(a) - _q(b)).max(axis=1))


def _same_metric(name: str, a: float, b: float, result: Any) -> bool:
    if name.startswith("compute_time"):
        return True  # wall times
    if name in FITTED:
        series = [v for k, v in result.arrays.items() if k.endswith("." + FITTED[name])]
        if min(float(v.min()) for v in series) < ROUNDING:
            return True  # the fit runs through errors at rounding level: a fit of noise
    rtol = FIT_RTOL if name.endswith("decay_rate") else METRIC_RTOL
    return bool(np.isclose(a, b, rtol=rtol, atol=1e-14, equal_nan=True)) or a == b


@pytest.mark.parametrize("case", _cases())
def test_compiled_and_python_paths_agree(case: CaseSpec, monkeypatch: pytest.MonkeyPatch) -> None:
    compiled = run_case(case, lambda fraction: None)
    with use_path("python"):
        python = run_case(case, lambda fraction: None)
    assert compiled.info["path"] == [PATHS[case.method.kind]]
    assert compiled.info["path_reason"] == []
    assert python.info["path"] == ["python"]
    assert python.info["path_reason"] == ["the path in force is 'python'"]
    departure = _departure(compiled, python)
    if departure.max() <= TOL:
        bad = {
            k: (v, compiled.metrics[k])
            for k, v in python.metrics.items()
            if not _same_metric(k, v, compiled.metrics[k], python)
        }
        assert not bad, bad
        return
    original = cgactl.control.simulate

    def nudged(controller: Any, reference: Any, q0: Any, **kwargs: Any) -> Any:
        return original(controller, reference, np.asarray(q0) + PERTURBATION, **kwargs)

    monkeypatch.setattr(cgactl.control, "simulate", nudged)
    with use_path("python"):
        perturbed = run_case(case, lambda fraction: None)
    own = _departure(perturbed, python)
    bound = np.maximum(TOL, SENSITIVITY * own)
    worst = int(np.argmax(departure / bound))
    t = float(python.arrays["t"][worst])
    assert departure[worst] <= bound[worst], (
        f"step {worst} (t = {t:.4g} s): compiled departs by {departure[worst]:.3g} rad, the "
        f"Python path from itself by {own[worst]:.3g} rad"
    )
    assert own.max() > math.sqrt(TOL), "a chaotic case shows it on the Python path too"
