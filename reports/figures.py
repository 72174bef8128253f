"""Per-study figures in the spirit of the paper's Figs. 4-6 and 8-10 (matplotlib, Agg backend).

- ``position.png``: Euclidean components of the end effector (pelvis for the biped) against
  the reference (Figs. 4, 8);
- ``orientation.png``: the tool-direction components against the reference (Figs. 5, 9);
- ``control.png``: the control signals q̇ per method (Figs. 6, 10);
- ``error_log.png``: position error and direction angle on a log scale;
- ``damping.png``: the manipulability h and the DLS damping α over time;
- ``closure.png`` (two-leg robots): the distance and angle between the pelvis poses the legs
  imply;
- ``residuals.png`` (task studies): the residual of every task per method
  (:mod:`reports.task_figures`).

Time series are the stored (subsampled) samples; the first chain stands for a two-leg robot
in the position/orientation plots (both legs track the same pelvis reference). Every figure
shows every ok case, a swept case in a shade of its parameter's sequential colour map, with
the legend outside the axes (:mod:`reports.figure_style`); in a study with swept cases the
control figure has one panel per joint instead of one per method.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cgactl.reports.figure_layout import save_figure
from cgactl.reports.figure_style import CaseStyle, case_styles, legend_outside, round_off_axis
from cgactl.reports.task_figures import write_task_figures
from cgactl.studies.runner import StudyOutcome

MAX_CONTROL_PANELS = 6
LOG_FLOOR = 1e-16


Cases = list[tuple[str, dict[str, Any], list[str]]]


def _ok_cases(outcome: StudyOutcome) -> Cases:
    out = []
    for name, record in outcome.records.items():
        if record.status == "ok":
            arrays = record.arrays()
            chains = list(record.info.get("chains") or [k[:-2] for k in arrays if k.endswith(".q")])
            out.append((name, arrays, chains))
    return out


def _new(rows: int, cols: int = 1, height: float = 2.2) -> tuple[Any, Any]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(rows, cols, figsize=(9, height * rows), sharex=True, squeeze=False)
    return fig, axes


def _save(fig: Any, path: Path, title: str) -> Path:
    import matplotlib.pyplot as plt

    fig.suptitle(title, fontsize=10)
    save_figure(fig, path)
    plt.close(fig)
    return path


def _components(
    cases: Cases, styles: dict[str, CaseStyle], key: str, ref_key: str, labels: Sequence[str],
    unit: str,
) -> Any:  # fmt: skip
    fig, axes = _new(3)
    for i, ax in enumerate(axes[:, 0]):
        for name, arrays, chains in cases:
            style = styles[name]
            ax.plot(arrays["t"], arrays[f"{chains[0]}.{key}"][:, i], lw=1.0, color=style.colour,
                    label=style.label)  # fmt: skip
        name, arrays, chains = cases[0]
        ax.plot(arrays["t"], arrays[f"{chains[0]}.{ref_key}"][:, i], "k--", lw=1.2, label="ref")
        ax.set_ylabel(f"{labels[i]} [{unit}]" if unit else labels[i])
        ax.grid(alpha=0.3)
        round_off_axis(ax, [a[f"{c[0]}.{k}"][:, i] for _, a, c in cases for k in (key, ref_key)])
    legend_outside(axes[0, 0])
    axes[-1, 0].set_xlabel("t [s]")
    return fig


def _qdot(arrays: dict[str, Any], chain: str) -> Any:
    # the peak-hold series keeps the spikes a plain subsample would drop
    return arrays.get(f"{chain}.qdot_peak", arrays[f"{chain}.qdot"])


def _control_per_method(cases: Cases) -> Any:
    base = [c for c in cases if "-" not in c[0]][:MAX_CONTROL_PANELS] or cases[:1]
    fig, axes = _new(len(base), height=1.9)
    for ax, (name, arrays, chains) in zip(axes[:, 0], base, strict=True):
        qdot = _qdot(arrays, chains[0])
        for j in range(qdot.shape[1]):
            ax.plot(arrays["t"], qdot[:, j], lw=0.8, label=rf"$\dot{{q}}_{{{j + 1}}}$")
        ax.set_ylabel(f"{name}\n" + r"$\dot{q}$ [rad/s]", fontsize=8)
        ax.grid(alpha=0.3)
    legend_outside(axes[0, 0])
    axes[-1, 0].set_xlabel("t [s]")
    return fig


def _control_per_joint(cases: Cases, styles: dict[str, CaseStyle]) -> Any:
    dof = max(_qdot(a, c[0]).shape[1] for _, a, c in cases)
    fig, axes = _new(dof, height=1.6)
    for j, ax in enumerate(axes[:, 0]):
        drawn = []
        for name, arrays, chains in cases:
            qdot = _qdot(arrays, chains[0])
            if j < qdot.shape[1]:
                style = styles[name]
                ax.plot(arrays["t"], qdot[:, j], lw=0.8, color=style.colour, label=style.label)
                drawn.append(qdot[:, j])
        ax.set_ylabel(rf"$\dot{{q}}_{{{j + 1}}}$ [rad/s]", fontsize=8)
        ax.grid(alpha=0.3)
        round_off_axis(ax, drawn)
    legend_outside(axes[0, 0])
    axes[-1, 0].set_xlabel("t [s]")
    return fig


def _lines(axes: Any, cases: Cases, styles: dict[str, CaseStyle], series: Any, log: bool) -> None:
    """Draw ``series(arrays, chains) -> (top, bottom)`` of every case on two axes."""
    for name, arrays, chains in cases:
        pair = series(arrays, chains)
        if pair is None:
            continue
        style = styles[name]
        for ax, values in zip(axes[:, 0], pair, strict=True):
            plot = ax.semilogy if log else ax.plot
            y = np.maximum(values, LOG_FLOOR) if log else values
            plot(arrays["t"], y, lw=1.0, color=style.colour, label=style.label)
    for ax in axes[:, 0]:
        ax.grid(alpha=0.3, which="both")
    legend_outside(axes[0, 0])
    axes[-1, 0].set_xlabel("t [s]")


def write_figures(outcome: StudyOutcome, directory: Path, length_unit: str = "m") -> list[Path]:
    """Write the study's figures into ``directory``; return their paths (none without data)."""
    cases = _ok_cases(outcome)
    if not cases:
        return []
    directory.mkdir(parents=True, exist_ok=True)
    styles = case_styles({n: outcome.records[n].info.get("variant") or {} for n, _, _ in cases})
    swept = any(outcome.records[n].info.get("variant") for n, _, _ in cases)
    title = outcome.study.title
    paths = []
    fig = _components(cases, styles, "position", "ref_position", "xyz", length_unit)
    paths.append(_save(fig, directory / "position.png", f"{title}: position vs reference"))
    fig = _components(cases, styles, "direction", "ref_direction", ("n_x", "n_y", "n_z"), "")
    paths.append(_save(fig, directory / "orientation.png", f"{title}: tool direction"))

    chain = cases[0][2][0]
    if swept:
        fig, what = _control_per_joint(cases, styles), f"every case, {chain}"
    else:
        fig, what = _control_per_method(cases), chain
    paths.append(_save(fig, directory / "control.png", f"{title}: control signals ({what})"))

    fig, axes = _new(2)
    _lines(axes, cases, styles, lambda a, chains: (
        np.max([a[f"{c}.position_error"] for c in chains], axis=0),
        np.max([a[f"{c}.orientation_angle"] for c in chains], axis=0),
    ), log=True)  # fmt: skip
    axes[0, 0].set_ylabel(f"|x − x_ref| [{length_unit}]")
    axes[1, 0].set_ylabel("∠(n, n_ref) [rad]")
    paths.append(_save(fig, directory / "error_log.png", f"{title}: errors (log scale)"))

    fig, axes = _new(2)
    _lines(axes, cases, styles, lambda a, chains: (a[f"{chains[0]}.h"], a[f"{chains[0]}.alpha"]),
           log=False)  # fmt: skip
    axes[0, 0].set_ylabel("h = sqrt(det(J Jᵀ))")
    axes[1, 0].set_ylabel("DLS damping α")
    paths.append(_save(fig, directory / "damping.png", f"{title}: manipulability and damping"))

    if any("closure_position" in arrays for _, arrays, _ in cases):
        fig, axes = _new(2)
        _lines(axes, cases, styles, lambda a, _: (
            (a["closure_position"], a["closure_angle"]) if "closure_position" in a else None
        ), log=False)  # fmt: skip
        axes[0, 0].set_ylabel(f"pelvis distance [{length_unit}]")
        axes[1, 0].set_ylabel("pelvis angle [rad]")
        paths.append(_save(fig, directory / "closure.png", f"{title}: closure error of the legs"))
    paths += write_task_figures(outcome, directory, length_unit)  # residual per task
    return paths
