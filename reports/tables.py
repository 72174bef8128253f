"""Per-study summary tables (rows: cases/methods, columns: the study's metrics) via pandas.

``summary_frame(outcome)`` builds the table from the case records on disk; ``write_tables``
saves it as ``summary.csv`` (columns named by the metric keys, for programs),
``summary.md`` and ``summary.html`` (headers with units, ``position_max_ss [m]``, and a legend
under the table defining every column once, from the metric registry's docs). A failed case
is a row with its reason in ``status`` and empty metric cells.

``max_q_diff_vs_cga`` is the largest joint difference [rad] over the stored samples from the
``cga`` case that runs the same law (gains, combination, orientation mode and pseudo-inverse:
``pinocchio_dls`` is compared with ``cga_dls``, never with ``cga_plain``). A kind without a
pseudo-inverse (qp) is compared with the ``cga`` case of the same gains and combination,
preferring a damped (DLS) one: an undamped run through a singularity is no reference. The
legend names the reference case of every row. It is the closed-loop cross-validation of the
Pinocchio baseline; qp differs by design where its limits or its regularisation act.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from cgactl.studies.methods import METHODS, PinvSpec
from cgactl.studies.metrics import METRICS, unit_label
from cgactl.studies.runner import StudyOutcome
from cgactl.studies.spec import expand_cases

Q_DIFF = "max_q_diff_vs_cga"
#: the definition of the report's own column (the others are in :data:`studies.metrics.METRICS`)
Q_DIFF_DOC = (
    "largest |q − q_ref| over the stored samples and joints, where q_ref is the run of the "
    "cga case with the same law (for qp, which has no pseudo-inverse: the same gains and "
    "combination, preferring a damped cga case)"
)
PATH = "path"
#: the definition of the column saying which loop ran each case
PATH_DOC = (
    "which loop ran the case: compiled (the whole closed loop in one compiled call), "
    "compiled-step (a Python loop around the provider's or solver's calls and one compiled "
    "call per step) or python (the readable reference objects, with the reason when the "
    "compiled loop was not possible); the tests hold the paths' trajectories equal to 1e-12 "
    "rad, or for qp to the QP's conditioning times rounding"
)
_NOT_LAW: dict[str, Any] = {"name": "", "kind": "", "description": "", "options": ()}


def reference_cases(outcome: StudyOutcome) -> dict[str, str]:
    """Case name → name of the ``cga`` case with the same law (cases without one left out)."""
    cases = expand_cases(outcome.study)
    law = {c.name: replace(c.method, **_NOT_LAW) for c in cases}
    no_pinv = {n: replace(m, pinv=PinvSpec()) for n, m in law.items()}  # e.g. the qp
    cga = [c.name for c in cases if c.method.kind == "cga"]
    damped = {c.name for c in cases if c.method.pinv.type != "plain"}
    out = {}
    for case in cases:
        same = [n for n in cga if law[n] == law[case.name]]
        if not same and not METHODS.get(case.method.kind).uses_pinv:
            like = [n for n in cga if no_pinv[n] == no_pinv[case.name]]
            same = [n for n in like if n in damped] or like
        if same:
            out[case.name] = case.name if case.name in same else same[0]
    return out


def loop_path(info: Mapping[str, Any]) -> str:
    """The case's loop path(s) from its record (``python (reason)`` when a reason is given)."""
    paths = info.get("path") or []
    text = "+".join(str(p) for p in paths)
    reasons = info.get("path_reason") or []
    return f"{text} ({'; '.join(map(str, reasons))})" if reasons else text


def _q_diff(outcome: StudyOutcome, name: str, reference: dict[str, Any] | None) -> float:
    if reference is None:
        return math.nan
    arrays = outcome.records[name].arrays()
    keys = [k for k in reference if k.endswith(".q")]
    if not keys or any(k not in arrays or arrays[k].shape != reference[k].shape for k in keys):
        return math.nan
    return float(max(np.abs(arrays[k] - reference[k]).max() for k in keys))


def summary_frame(outcome: StudyOutcome) -> Any:
    """The study's summary as a pandas DataFrame indexed by case name."""
    import pandas as pd

    study = outcome.study
    references = reference_cases(outcome)
    rows = []
    for name, record in outcome.records.items():
        row: dict[str, Any] = {
            "case": name,
            "kind": record.info.get("kind", ""),
            "status": "ok" if record.status == "ok" else record.reason,
            "path": loop_path(record.info),
        }
        for metric in study.metrics:
            value = record.metrics.get(metric)
            row[metric] = math.nan if value is None else float(value)
        ref_record = outcome.records.get(references.get(name, ""))
        ok = record.status == "ok" and ref_record is not None and ref_record.status == "ok"
        reference = ref_record.arrays() if ok and ref_record is not None else None
        row[Q_DIFF] = _q_diff(outcome, name, reference) if ok else math.nan
        rows.append(row)
    for name in outcome.missing:
        rows.append({"case": name, "status": "missing (not computed: rerun the study)"})
    columns = ["case", "kind", "status", "path", *study.metrics, Q_DIFF]
    return pd.DataFrame(rows, columns=columns).set_index("case")


def format_value(value: Any) -> str:
    """Cells as text: 4 significant digits, '—' for a missing value, 'inf' kept."""
    if isinstance(value, float | np.floating):
        if math.isnan(value):
            return "—"
        return f"{value:.4g}"
    return "" if value is None else str(value)


def length_unit(outcome: StudyOutcome) -> str:
    """The robot's length unit as its case records state it (``m`` when none does)."""
    units = (r.info.get("length_unit") for r in outcome.records.values())
    return next((str(u) for u in units if u), "m")


def column_label(column: str, unit: str = "m") -> str:
    """A column header with its unit: ``position_max_ss [m]``; other columns as they are."""
    if column == Q_DIFF:
        return f"{Q_DIFF} [rad]"
    if column.partition(":")[0] in METRICS:
        return f"{column} [{unit_label(column, unit)}]"
    return column


def labelled(frame: Any, unit: str = "m") -> Any:
    """The frame with every metric column renamed to its header with the unit."""
    return frame.rename(columns={c: column_label(c, unit) for c in frame.columns})


def legend(
    columns: list[str], unit: str = "m", references: dict[str, str] | None = None
) -> list[tuple[str, str]]:
    """``(header, definition)`` of every metric column, once each, in the table's order."""
    out = []
    for column in dict.fromkeys(columns):
        family, _, task = column.partition(":")
        if column == PATH:
            out.append((PATH, PATH_DOC))
            continue
        if column == Q_DIFF:
            doc = Q_DIFF_DOC
            pairs = [f"{c} vs {r}" for c, r in (references or {}).items() if c != r]
            if pairs:
                doc += "; here " + ", ".join(pairs)
        elif family in METRICS:
            doc = METRICS.get(family).doc + (f" (task {task})" if task else "")
        else:
            continue
        out.append((column_label(column, unit), doc))
    return out


def to_markdown(frame: Any, notes: list[tuple[str, str]] | None = None) -> str:
    """A GitHub Markdown table (pandas' own needs the optional 'tabulate' package), and a
    legend of ``notes`` (header, definition) under it."""
    header = [frame.index.name or "", *map(str, frame.columns)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for index, row in frame.iterrows():
        cells = [str(index), *(format_value(v).replace("|", "\\|") for v in row)]
        lines.append("| " + " | ".join(cells) + " |")
    if notes:
        lines += ["", *(f"- `{label}`: {doc}" for label, doc in notes)]
    return "\n".join(lines) + "\n"


def to_html(frame: Any, notes: list[tuple[str, str]] | None = None) -> str:
    """The table as an HTML fragment: a box that scrolls sideways on its own
    (``div.table-box``) around the table (class ``summary``), and the legend (``dl.legend``)."""
    import html

    table: str = frame.to_html(
        classes="summary", border=0, na_rep="—", float_format=lambda v: f"{v:.4g}"
    )
    text = f'<div class="table-box" style="overflow-x: auto; max-width: 100%">\n{table}\n</div>'
    if notes:
        items = "".join(
            f"<dt>{html.escape(label)}</dt><dd>{html.escape(doc)}</dd>" for label, doc in notes
        )
        text += f'\n<dl class="legend">{items}</dl>'
    return text


def study_table(outcome: StudyOutcome, frame: Any = None) -> tuple[Any, list[tuple[str, str]]]:
    """The labelled summary frame of a study and its legend, ready to print (``frame``: its
    :func:`summary_frame` if already built)."""
    frame = summary_frame(outcome) if frame is None else frame
    unit = length_unit(outcome)
    notes = legend(list(frame.columns), unit, reference_cases(outcome))
    return labelled(frame, unit), notes


def write_tables(outcome: StudyOutcome, directory: Path) -> dict[str, Path]:
    """Write ``summary.csv``, ``summary.md``, ``summary.html``; return them by format."""
    directory.mkdir(parents=True, exist_ok=True)
    frame = summary_frame(outcome)
    shown, notes = study_table(outcome, frame)
    paths = {fmt: directory / f"summary.{fmt}" for fmt in ("csv", "md", "html")}
    frame.to_csv(paths["csv"])
    paths["md"].write_text(to_markdown(shown, notes), encoding="utf-8")
    paths["html"].write_text(to_html(shown, notes), encoding="utf-8")
    return paths
