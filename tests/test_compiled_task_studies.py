"""Every shipped task-list study's CGA-kinematics cases (method kind ``cga``: a TaskController
over the CGA chain) through the compiled loop and through the Python loop: the same joint
trajectories (≤ 1e-12 rad at every step), the same residuals and the same metrics. Durations are
capped at CAP seconds as in ``test_compiled_studies.py`` (whose metric comparison is used).

One metric is not compared where it is rounding noise: ``max_condition`` when the independent
rows are rank deficient by construction (``ur5_pen_on_plane``: the pen's row n·J_x lies in the
span of the trace task's J_x, so σ_min is ~1e-17 and σ_max/σ_min ~1e17 on either path, a ratio
no two arithmetics reproduce); the condition is compared whenever σ_min is above rounding.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from inner_loop import inner_loop
from test_compiled_studies import CAP, TOL, _departure, _same_metric

from cgactl.studies import STUDIES_DIR
from cgactl.studies.cases import run_case
from cgactl.studies.spec import CaseSpec, expand_cases, load_study

#: [m] σ_min below this is a rank deficiency: the condition number is a ratio of noise.
RANK_DEFICIENT = 1e-10


def _cases() -> list[object]:
    params = []
    for file in sorted(STUDIES_DIR.glob("*.toml")):
        study = load_study(file)
        if not study.uses_tasks:
            continue
        short = replace(
            study,
            duration=min(study.duration, CAP),
            transient=min(study.transient, 0.5 * CAP),
            store_every=1,
        )
        for case in expand_cases(short):
            if case.method.kind == "cga":
                params.append(pytest.param(case, id=f"{study.name}/{case.name}"))
    return inner_loop(params)


def _rank_deficient(result: object) -> bool:
    """σ_min of the independent rows at rounding level somewhere in the run (the rows of these
    arms have σ_max of order 1 m, so an absolute level suffices)."""
    arrays = result.arrays  # type: ignore[attr-defined]
    return any(float(np.min(v)) < RANK_DEFICIENT for k, v in arrays.items()
               if k.endswith(".sigma_min"))  # fmt: skip


@pytest.mark.parametrize("case", _cases())
def test_compiled_and_python_task_lists_agree(case: CaseSpec) -> None:
    from cgactl.control import use_path

    compiled = run_case(case, lambda fraction: None)
    with use_path("python"):
        python = run_case(case, lambda fraction: None)
    assert compiled.info["path"] == ["compiled"] and python.info["path"] == ["python"]
    departure = _departure(compiled, python)
    assert departure.max() <= TOL, f"compiled departs by {departure.max():.3g} rad"
    residuals = [k for k in python.arrays if ".residual" in k or k.endswith(".nullspace_dim")]
    for key in residuals:
        np.testing.assert_allclose(compiled.arrays[key], python.arrays[key], rtol=0, atol=TOL,
                                   err_msg=key)  # fmt: skip
    noisy = {"max_condition"} if _rank_deficient(python) else set()
    bad = {
        k: (v, compiled.metrics[k])
        for k, v in python.metrics.items()
        if k not in noisy and not _same_metric(k, v, compiled.metrics[k], python)
    }
    assert not bad, bad
