"""How the study figures draw their cases and axes (matplotlib).

- :func:`case_styles`: one colour and label per case. A swept case takes a shade of the
  sequential colour map of its swept parameter (light = smallest value), one map per
  parameter; the other cases take distinct qualitative colours.
- :func:`legend_outside`: the legend right of the axes, never over the curves (the axes are
  placed by :func:`reports.figure_layout.fit_layout`).
- :func:`round_off_axis`: a component whose whole range is below :data:`ROUND_OFF` (a
  constant drawn to rounding, e.g. a spread of 1e-13) gets a fixed range symmetric about its
  value and a note with the spread, instead of matplotlib's offset label (``1e−13−1``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

#: a component whose max − min is below this is a constant up to rounding
ROUND_OFF = 1e-9
#: half-width of the fixed range of such a component, relative to max(|value|, 1)
ROUND_OFF_HALF_WIDTH = 0.1
SEQUENTIAL_MAPS = ("Blues", "Oranges", "Greens", "Purples", "Reds", "Greys")
QUALITATIVE = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
               "tab:pink", "tab:olive", "tab:cyan", "tab:gray")  # fmt: skip
#: the colours of the un-swept cases of a swept study (none of the sequential maps' hues)
BESIDE_SWEEP = ("black", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")


@dataclass(frozen=True)
class CaseStyle:
    """Colour and legend label of one case."""

    colour: Any
    label: str


def case_styles(variants: Mapping[str, Mapping[str, float]]) -> dict[str, CaseStyle]:
    """Style of every case from its swept values (``{}`` for an un-swept case), in order."""
    from matplotlib import colormaps

    groups: dict[tuple[str, ...], list[str]] = {}
    for name, variant in variants.items():
        if variant:
            groups.setdefault(tuple(sorted(variant)), []).append(name)
    out: dict[str, CaseStyle] = {}
    for k, (keys, names) in enumerate(groups.items()):
        cmap = colormaps[SEQUENTIAL_MAPS[k % len(SEQUENTIAL_MAPS)]]
        ordered = sorted(names, key=lambda n: tuple(float(variants[n][key]) for key in keys))
        for i, name in enumerate(ordered):
            shade = 0.4 + 0.55 * (i / (len(ordered) - 1) if len(ordered) > 1 else 1.0)
            values = ", ".join(f"{key} = {variants[name][key]:g}" for key in keys)
            out[name] = CaseStyle(cmap(shade), f"{name} ({values})")
    others = [n for n in variants if n not in out]
    palette = BESIDE_SWEEP if groups else QUALITATIVE
    for i, name in enumerate(others):
        out[name] = CaseStyle(palette[i % len(palette)], name)
    return {name: out[name] for name in variants}


def legend_outside(ax: Any, fontsize: float = 7) -> Any:
    """The legend of ``ax`` as a figure legend in one column at the right edge of the canvas,
    centred vertically (None without labels); :func:`reports.figure_layout.fit_layout` keeps
    every axes left of it."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    figure = ax.figure
    return figure.legend(
        handles, labels, fontsize=fontsize, loc="center right", bbox_to_anchor=(1.0, 0.5),
        bbox_transform=figure.transFigure, frameon=False,
    )  # fmt: skip


def round_off_axis(ax: Any, values: list[np.ndarray]) -> bool:
    """Fix the y range of ``ax`` if every value is the same up to :data:`ROUND_OFF`; say so
    in a note on the axes and return True (else leave the axes alone, no offset label)."""
    ax.ticklabel_format(axis="y", useOffset=False)
    finite = np.concatenate([np.asarray(v, dtype=float).ravel() for v in values])
    finite = finite[np.isfinite(finite)]
    if finite.size == 0:
        return False
    low, high = float(finite.min()), float(finite.max())
    if high - low >= ROUND_OFF:
        return False
    centre = 0.5 * (low + high)
    centre = 0.0 if abs(centre) < ROUND_OFF else centre
    half = ROUND_OFF_HALF_WIDTH * max(abs(centre), 1.0)
    ax.set_ylim(centre - half, centre + half)
    ax.text(
        0.01, 0.05, f"constant {centre:.6g} to round-off: spread {high - low:.1e} < {ROUND_OFF:g}",
        transform=ax.transAxes, fontsize=7, color="#444",
    )  # fmt: skip
    return True
