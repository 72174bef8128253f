"""The report's overview: every study × method with the key metrics at a glance.

:func:`overview_rows` reads each study's ``summary.csv`` (the numbers of its table, so the
overview cannot disagree with it); :func:`overview_figure` draws them as a heatmap PNG and
:func:`overview_html` as an HTML table, each cell coloured by how the method compares with
the best of its study for that metric (the ratio value / best, on a log scale: green = the
best, red = :data:`WORST_RATIO` times worse or more) and linked to the study's section.
Units come from the metric registry (:data:`studies.metrics.METRICS`).
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import quote

from cgactl.reports.tables import PATH, format_value
from cgactl.studies.metrics import unit_label

#: The overview's metrics and which way is better ("low": smaller is better).
KEY_METRICS: tuple[tuple[str, str], ...] = (
    ("position_max_ss", "low"),
    ("peak_qdot", "low"),
    ("min_h", "high"),
    ("compute_time_median", "low"),
)
#: The ratio to the study's best drawn fully red (and any worse).
WORST_RATIO = 10.0
#: The colour of a cell without a comparable number.
EMPTY_COLOUR = "#f0f0f0"


@dataclass(frozen=True)
class OverviewRow:
    """One study's method: its values by metric (NaN: not measured), its loop path, and each
    value's ratio to the study's best (1 = the best, > 1 worse; NaN: no comparison)."""

    study: str
    title: str
    case: str
    length_unit: str
    values: Mapping[str, float]
    path: str
    ratios: Mapping[str, float]


def overview_rows(studies: Sequence[tuple[str, str, str, Path]]) -> list[OverviewRow]:
    """Rows of every ``(name, title, length unit, summary.csv path)``, in order; a study's
    failed cases (empty metric cells) are kept with NaN values."""
    import pandas as pd

    rows: list[OverviewRow] = []
    for name, title, unit, csv in studies:
        frame = pd.read_csv(csv, index_col="case", keep_default_na=True)
        values: dict[str, dict[str, float]] = {}
        for case in frame.index:
            values[str(case)] = {
                m: float(frame.at[case, m]) if m in frame.columns else math.nan
                for m, _ in KEY_METRICS
            }
        best = {m: _best([v[m] for v in values.values()], better) for m, better in KEY_METRICS}
        for case, row in values.items():
            path = frame.at[case, PATH] if PATH in frame.columns else ""
            rows.append(OverviewRow(
                name, title, case, unit, row,
                "" if isinstance(path, float) else str(path),
                {m: _ratio(row[m], best[m], better) for m, better in KEY_METRICS},
            ))  # fmt: skip
    return rows


def _best(values: list[float], better: str) -> float:
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return math.nan
    return min(finite) if better == "low" else max(finite)


def _ratio(value: float, best: float, better: str) -> float:
    """How many times worse than the study's best (1 = the best; NaN: no comparison)."""
    if not (math.isfinite(value) and math.isfinite(best)):
        return math.nan
    if value == best:
        return 1.0
    worse, good = (value, best) if better == "low" else (best, value)
    if good <= 0.0:
        return math.inf
    return worse / good


def ratio_colour(ratio: float) -> str:
    """The cell colour of a ratio to the best: green (1) through yellow to red (≥ WORST)."""
    from matplotlib import colormaps
    from matplotlib.colors import to_hex

    if math.isnan(ratio):
        return EMPTY_COLOUR
    share = 1.0 if math.isinf(ratio) else min(math.log(ratio) / math.log(WORST_RATIO), 1.0)
    return str(to_hex(colormaps["RdYlGn_r"](0.1 + 0.8 * share)))


def _header(metric: str, unit: str) -> str:
    return f"{metric} [{unit_label(metric, unit)}]"


def _units(rows: Sequence[OverviewRow]) -> str:
    units = sorted({r.length_unit for r in rows})
    return units[0] if len(units) == 1 else "length"


def overview_html(rows: Sequence[OverviewRow], figure: str | None = None) -> str:
    """The overview section: the heatmap PNG (``figure``, a relative path) and the table,
    each cell a link to its study's section (``#<study name>``)."""
    e = html.escape
    unit = _units(rows)
    head = "".join(f"<th>{e(_header(m, unit))}</th>" for m, _ in KEY_METRICS)
    body = []
    for k, row in enumerate(rows):
        anchor = e(quote(row.study, safe=""))
        first = k == 0 or rows[k - 1].study != row.study
        study = f'<a href="#{anchor}">{e(row.title)}</a>' if first else ""
        cells = "".join(
            f'<td style="background:{ratio_colour(row.ratios[m])}" title="'
            f'{_ratio_text(row.ratios[m])}"><a href="#{anchor}">'
            f"{e(format_value(row.values[m]))}</a></td>"
            for m, _ in KEY_METRICS
        )
        body.append(
            f'<tr><td class="text">{study}</td><td class="text"><a href="#{anchor}">'
            f"{e(row.case)}</a></td>{cells}"
            f'<td class="text"><a href="#{anchor}">{e(row.path)}</a></td></tr>'
        )
    image = (
        f'<a href="{e(figure)}"><img class="overview" src="{e(figure)}" '
        'alt="overview: studies × methods"></a>'
        if figure
        else ""
    )
    return (
        '<h2 id="overview">Overview: every study × method</h2>\n'
        '<p class="note">Each cell is coloured by the ratio of its value to the best of its '
        f"study (green: the best; red: {WORST_RATIO:g}× worse or more; grey: not measured); "
        "smaller is better except for min_h. A click on a row opens its study. Columns in "
        f"[{e(unit)}] are in each robot's length unit (m, or the paper biped's scene units)."
        f"</p>\n{image}\n"
        '<div class="table-box"><table class="overview"><tr><th>study</th><th>case</th>'
        f"{head}<th>{PATH}</th></tr>\n" + "\n".join(body) + "</table></div>"
    )


def _ratio_text(ratio: float) -> str:
    if math.isnan(ratio):
        return "not compared"
    return "the study's best" if ratio == 1.0 else f"{ratio:.3g}× the study's best"


def overview_figure(rows: Sequence[OverviewRow], path: Path) -> Path:
    """The overview heatmap PNG: one row per study × method, one column per key metric,
    each cell its value, coloured as in :func:`overview_html`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_rgb

    from cgactl.reports.figure_layout import DPI, write_png

    unit = _units(rows)
    count = max(len(rows), 1)
    fig, ax = plt.subplots(figsize=(9.5, 0.9 + 0.22 * count), dpi=DPI)
    image = [[to_rgb(ratio_colour(r.ratios[m])) for m, _ in KEY_METRICS] for r in rows]
    ax.imshow(image or [[(1.0, 1.0, 1.0)]], aspect="auto", interpolation="nearest")
    for i, row in enumerate(rows):
        for j, (metric, _) in enumerate(KEY_METRICS):
            ax.text(j, i, format_value(row.values[metric]), ha="center", va="center", fontsize=7)
    ax.set_xticks(range(len(KEY_METRICS)))
    ax.set_xticklabels([_header(m, unit) for m, _ in KEY_METRICS], fontsize=7)
    ax.xaxis.tick_top()
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels([f"{r.study} · {r.case}" for r in rows], fontsize=7)
    for i in range(1, len(rows)):
        if rows[i].study != rows[i - 1].study:
            ax.axhline(i - 0.5, color="white", lw=2)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_png(fig, path, bbox_inches="tight")
    plt.close(fig)
    return path


def write_overview(studies: Sequence[tuple[str, str, str, Path]], out_dir: Path) -> str:
    """Write ``overview.png`` into ``out_dir`` and return the overview's HTML ("" without
    any study)."""
    rows = overview_rows(studies)
    if not rows:
        return ""
    figure = overview_figure(rows, out_dir / "overview.png")
    return overview_html(rows, figure.name)
