"""Figures of a task study: ``residuals.png``, one panel per task, every method's residual
over time.

Equality tasks show the largest |residual row| on a log scale (a task a method does not control
is drawn dashed: it was only recorded); inequality tasks show their value h (the clearance, in
the length unit) on a linear scale with h = 0, the boundary, marked. Time series are the stored
(subsampled) samples of the first chain.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from cgactl.reports.figure_layout import save_figure
from cgactl.reports.figure_style import legend_outside
from cgactl.studies.runner import StudyOutcome

LOG_FLOOR = 1e-16
RESIDUAL = ".residual:"


def _task_cases(outcome: StudyOutcome) -> list[tuple[str, dict[str, Any], Any]]:
    out = []
    for name, record in outcome.records.items():
        if record.status == "ok" and record.info.get("task_kinds"):
            out.append((name, record.arrays(), record.info))
    return out


def write_task_figures(
    outcome: StudyOutcome, directory: Path, length_unit: str = "m"
) -> list[Path]:
    """Write ``residuals.png`` for a study whose cases recorded task residuals (else nothing)."""
    cases = _task_cases(outcome)
    if not cases:
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds: dict[str, str] = {}
    units: dict[str, str] = {}  # per group of rows, e.g. "m | rad" for a pose
    for _, _, info in cases:
        kinds.update(info["task_kinds"])
        units.update(info.get("task_units", {}))
    order = [*(("position", "orientation") if outcome.study.reference_given else ()),
             *(t.name for t in outcome.study.tasks)]  # fmt: skip
    names = sorted(kinds, key=lambda n: order.index(n) if n in order else len(order))
    fig, axes = plt.subplots(len(names), 1, figsize=(9, 2.0 * len(names)), sharex=True,
                             squeeze=False)  # fmt: skip
    for ax, task in zip(axes[:, 0], names, strict=True):
        for case, arrays, info in cases:
            chain = info["chains"][0]
            key = f"{chain}{RESIDUAL}{task}"
            if key not in arrays:
                continue
            series = arrays[key]
            style = "-" if task in info.get("controlled_tasks", ()) else "--"
            if kinds[task] == "inequality":
                ax.plot(arrays["t"], series[:, 0], style, lw=1.0, label=case)
            else:
                size = np.abs(series).max(axis=1)
                ax.semilogy(arrays["t"], np.maximum(size, LOG_FLOOR), style, lw=1.0, label=case)
        unit = units.get(task, "").replace("length", length_unit).replace(", ", " | ")
        if kinds[task] == "inequality":
            ax.axhline(0.0, color="k", lw=0.8)
            ax.set_ylabel(f"{task}\nh [{unit or length_unit}]", fontsize=8)
        else:
            ax.set_ylabel(f"{task}\nmax |e| [{unit}]" if unit else f"{task}\nmax |e|", fontsize=8)
        ax.grid(alpha=0.3, which="both")
    legend_outside(axes[0, 0])
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(f"{outcome.study.title}: residual per task (dashed: recorded only)", fontsize=10)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / "residuals.png"
    save_figure(fig, path)
    plt.close(fig)
    return [path]
