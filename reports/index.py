"""The run's report: per-study tables, figures and replays, and one ``index.html`` linking them.

``write_report(out_dir, outcomes, invalid, jobs=2)`` builds each study's files in parallel
(``jobs`` processes), then writes ``out_dir/index.html``: the overview of every study ×
method (:mod:`reports.overview`, figure and table first), the "paper vs reproduction"
section, and per study its conventions, its comparison replay and figures, then its summary
table, failed cases with their reasons and any per-method replays
(:mod:`reports.replay_tasks`). A problem while building one study's report is listed on the page;
it does not stop the others.
"""

from __future__ import annotations

import html
import multiprocessing
import os
import time
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol
from urllib.parse import quote

from cgactl.reports.figures import write_figures
from cgactl.reports.ik_report import paper_section
from cgactl.reports.overview import write_overview
from cgactl.reports.paper_claims import paper_claims
from cgactl.reports.provenance import provenance_html
from cgactl.reports.replay_tasks import (
    COMPARISON_FILE,
    comparison_cases,
    comparison_task,
    replay_cases,
    replay_task,
)
from cgactl.reports.tables import length_unit, study_table, to_html, write_tables
from cgactl.studies.paper_addons import AddonResult
from cgactl.studies.results import temporary_path
from cgactl.studies.runner import StudyOutcome

__all__ = [
    "COMPARISON_FILE", "FIGURE_COST", "REPLAY_COST", "StudyReport", "add_comparison",
    "add_replay", "build_reports", "build_study_report", "comparison_cases", "comparison_task",
    "figures_task", "replay_cases", "replay_task", "warm_imports", "write_report",
]  # fmt: skip

CSS = """
body { font-family: sans-serif; max-width: 1200px; margin: 1em auto; padding: 0 1em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; vertical-align: top; }
td.text, table.claims td { text-align: left; }
.failed { color: #a00; } .note { color: #555; font-size: 0.9em; white-space: pre-wrap; }
img { max-width: 48%; border: 1px solid #ddd; margin: 2px; }
img.overview { max-width: 100%; }
table.overview td a { color: inherit; text-decoration: none; display: block; }
.table-box { overflow-x: auto; max-width: 100%; }
dl.legend { font-size: 0.85em; color: #333; margin: 0.3em 0 1em; }
dl.legend dt { font-family: monospace; float: left; clear: left; margin-right: 0.5em; }
dl.legend dd { margin: 0 0 0.2em 0; }
dl.legend dd::before { content: "— "; }
"""


#: Rough cost of one study's figure task per case, and of one replay [s of one core]: only
#: their order matters (the costliest tasks go first).
FIGURE_COST = 0.25
REPLAY_COST = 1.0

#: The section renderer of each paper add-on, by the add-on's name.
ADDON_SECTIONS = {"ik-benchmark": paper_section}


@dataclass
class StudyReport:
    """Files written for one study (paths relative to the output directory) and any problems."""

    name: str
    tables: dict[str, str] = field(default_factory=dict)
    figures: list[str] = field(default_factory=list)
    replays: dict[str, str] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)
    seconds: float = 0.0
    table_html: str = ""  # the summary table's HTML fragment (the page's copy of summary.html)
    comparison: str = ""  # the comparison replay (every method in one scene), if any


class PlannedReports(Protocol):
    """Study reports whose files were written elsewhere (:class:`reports.report_plan.ReportPlan`:
    on the cases' pool): ``reports(outcomes)`` in the outcomes' order, and ``task_seconds``, the
    tasks' time summed over the processes [s]."""

    task_seconds: float

    def reports(self, outcomes: list[StudyOutcome]) -> list[StudyReport]: ...


def add_comparison(report: StudyReport, result: tuple[str | None, str, float]) -> None:
    """File a :func:`comparison_task` result in the study's report."""
    path, problem, seconds = result
    report.comparison = path or ""
    if problem:
        report.problems.append(problem)
    report.seconds += seconds


def figures_task(outcome: StudyOutcome, out_dir: Path) -> StudyReport:
    """The tables and figures of one study (a pool task; no replays)."""
    start = time.perf_counter()
    report = StudyReport(outcome.study.name)
    directory = outcome.study_dir

    def rel(path: Path) -> str:
        return os.path.relpath(path, out_dir)

    try:
        tables = write_tables(outcome, directory)
        report.tables = {k: rel(p) for k, p in tables.items()}
        report.table_html = tables["html"].read_text(encoding="utf-8")
        unit = next(iter(r.info.get("length_unit", "m") for r in outcome.records.values()), "m")
        report.figures = [rel(p) for p in write_figures(outcome, directory / "figures", unit)]
    except Exception as exc:  # one study's report problem must not stop the others
        report.problems.append(f"tables/figures: {type(exc).__name__}: {exc}")
    report.seconds = time.perf_counter() - start
    return report


def build_study_report(outcome: StudyOutcome, out_dir: Path) -> StudyReport:
    """Tables, figures and replays of one study (the comparison replay of every ok,
    un-swept case, and their own replays for ``replay = "per-method"``)."""
    report = figures_task(outcome, out_dir)
    add_comparison(report, comparison_task(outcome, out_dir))
    for case in replay_cases(outcome):
        add_replay(report, case, replay_task(outcome, case, out_dir))
    return report


def add_replay(report: StudyReport, case: str, result: tuple[str | None, str, float]) -> None:
    path, problem, seconds = result
    if path is not None:
        report.replays[case] = path
    if problem:
        report.problems.append(problem)
    report.seconds += seconds


def warm_imports() -> None:
    """Import what every report task needs before the pool forks its workers, so that each
    worker starts with matplotlib, MeshCat and Pinocchio loaded instead of importing them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot
    import meshcat.geometry  # noqa: F401
    import pinocchio  # noqa: F401

    import cgactl.reports.replay  # noqa: F401


def build_reports(outcomes: list[StudyOutcome], out_dir: Path, jobs: int) -> list[StudyReport]:
    """Every study's :class:`StudyReport`: with ``jobs > 1`` on a pool of ``jobs`` processes,
    one task per study's figures, one per comparison replay and one per replay, the costliest
    first (a task's rough cost: its figures' curves, or a replay), so the pool ends together."""
    replays = [(i, c) for i, o in enumerate(outcomes) for c in replay_cases(o)]
    compared = [i for i, o in enumerate(outcomes) if comparison_cases(o)]
    if jobs <= 1 or len(outcomes) + len(replays) + len(compared) <= 1:
        return [build_study_report(o, out_dir) for o in outcomes]
    warm_imports()
    figure_cost = {i: FIGURE_COST * (1 + len(o.records)) for i, o in enumerate(outcomes)}
    # (cost, study, case): case None = the figures, "" = the comparison replay
    tasks: list[tuple[float, int, str | None]] = [(c, i, None) for i, c in figure_cost.items()]
    tasks += [(REPLAY_COST * len(comparison_cases(outcomes[i])), i, "") for i in compared]
    tasks += [(REPLAY_COST, i, case) for i, case in replays]
    tasks.sort(key=lambda t: -t[0])
    context = multiprocessing.get_context("fork") if os.name == "posix" else None
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
        figures: dict[int, Future[StudyReport]] = {}
        replayed: dict[tuple[int, str], Future[tuple[str | None, str, float]]] = {}
        for _, i, case in tasks:
            if case is None:
                figures[i] = pool.submit(figures_task, outcomes[i], out_dir)
            elif case == "":
                replayed[i, case] = pool.submit(comparison_task, outcomes[i], out_dir)
            else:
                replayed[i, case] = pool.submit(replay_task, outcomes[i], case, out_dir)
        reports = [figures[i].result() for i in range(len(outcomes))]
        for i in compared:
            add_comparison(reports[i], replayed[i, ""].result())
        for i, case in replays:  # in the records' order, as in one process
            add_replay(reports[i], case, replayed[i, case].result())
    return reports


def _e(text: Any) -> str:
    return html.escape(str(text))


def _href(relative: str) -> str:
    """A link target: a percent-quoted relative path (never a scheme such as javascript:)."""
    return _e(quote(Path(relative).as_posix().lstrip("/")))


def _anchor(name: str) -> str:
    return _e(quote(name, safe=""))


def _study_section(outcome: StudyOutcome, report: StudyReport) -> str:
    study = outcome.study
    parts = [f'<h2 id="{_anchor(study.name)}">{_e(study.title)}</h2>']
    parts.append(f"<p>{_e(study.description)}</p>")
    parts.append(f'<p class="note"><b>Conventions.</b> {_e(study.conventions)}</p>')
    parts.append(
        f'<p class="note">robot {_e(study.robot)}, dt = {study.dt:g} s, duration = '
        f"{study.duration:g} s, transient = {study.transient:g} s, integrator "
        f"{_e(study.integrator)}, stored every {study.store_every} steps; file "
        f"{_e(os.path.basename(study.file))}</p>"
    )
    if report.comparison:
        parts.append(
            f'<p><b><a href="{_href(report.comparison)}">3-D comparison replay</a></b> (MeshCat, '
            "offline): every method in one scene, each shown, hidden or solo from its legend</p>"
        )
    for fig in report.figures:
        parts.append(f'<a href="{_href(fig)}"><img src="{_href(fig)}" alt="{_e(fig)}"></a>')
    parts.append(report.table_html or to_html(*study_table(outcome)))
    parts.append(provenance_html(outcome.records))
    links = " · ".join(
        f'<a href="{_href(p)}">{fmt.upper()}</a>' for fmt, p in report.tables.items()
    )
    parts.append(f"<p>Table: {links}</p>")
    for name, record in outcome.records.items():
        if record.status != "ok":
            parts.append(f'<p class="failed">case {_e(name)} failed: {_e(record.reason)}</p>')
    for name in outcome.missing:
        parts.append(f'<p class="failed">case {_e(name)} is missing: rerun the study</p>')
    if report.replays:
        replay_links = " · ".join(
            f'<a href="{_href(p)}">{_e(c)}</a>' for c, p in report.replays.items()
        )
        parts.append(f"<p>One replay per method (MeshCat, offline): {replay_links}</p>")
    for problem in report.problems:
        parts.append(f'<p class="failed note">report problem: {_e(problem)}</p>')
    return "\n".join(parts)


def write_report(
    out_dir: str | Path,
    outcomes: list[StudyOutcome],
    invalid: list[tuple[str, str]],
    *,
    jobs: int = 2,
    cases_time: float | None = None,
    addons: list[AddonResult] | None = None,
    plan: PlannedReports | None = None,
) -> Path:
    """Build every study's report files and ``index.html`` (with a section per paper add-on
    result in ``addons``); return the index path. With a ``plan`` whose tasks ran on the
    cases' pool (:mod:`reports.report_plan`), the studies' files are taken from it."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    reports = build_reports(outcomes, out_dir, jobs) if plan is None else plan.reports(outcomes)
    claims = paper_claims({o.study.name: o for o in outcomes})
    try:
        overview = write_overview(
            [(o.study.name, o.study.title, length_unit(o), out_dir / r.tables["csv"])
             for o, r in zip(outcomes, reports, strict=True) if "csv" in r.tables],
            out_dir,
        )  # fmt: skip
    except Exception as exc:  # the overview's problem must not stop the page
        overview = f'<p class="failed">overview: {_e(type(exc).__name__)}: {_e(exc)}</p>'
    report_time = time.perf_counter() - start
    computed = sum(len(o.computed) for o in outcomes)
    reused = sum(len(o.reused) for o in outcomes)
    timing = f"cases {cases_time:.1f} s, " if cases_time is not None else ""
    report = f"report {report_time:.1f} s with {jobs} processes"
    if plan is not None:
        report = (
            f"figures and replays {plan.task_seconds:.1f} s of the processes' time in the "
            f"cases' pool, as each study's cases finished; page {report_time:.1f} s"
        )
    body = [
        "<h1>cgactl: the paper's experiments, reproduced beside the baselines</h1>",
        f"<p>{len(outcomes)} studies; {computed} cases computed in this run, {reused} reused "
        f"from earlier runs; {timing}{report}.</p>",
        overview,
        "<ul>"
        + "".join(
            f'<li><a href="#{_anchor(o.study.name)}">{_e(o.study.title)}</a></li>' for o in outcomes
        )
        + "</ul>",
        '<h2 id="paper-vs-reproduction">Paper vs reproduction</h2>',
        '<table class="claims"><tr><th>source</th><th>the paper</th><th>measured here</th>'
        "<th>verdict</th><th>rests on (study/case)</th></tr>",
        *(
            f"<tr><td>{_e(c.source)}</td><td>{_e(c.paper)}</td><td>{_e(c.measured)}</td>"
            f"<td>{_e(c.verdict)}</td><td>{_e(', '.join(c.cases) or '—')}</td></tr>"
            for c in claims
        ),
        "</table>",
    ]
    if invalid:
        body.append("<h2>Study files that did not validate</h2>")
        body += [f'<p class="failed">{_e(f)}: {_e(msg)}</p>' for f, msg in invalid]
    body += [ADDON_SECTIONS[a.name](a, out_dir) for a in addons or [] if a.name in ADDON_SECTIONS]
    body += [_study_section(o, r) for o, r in zip(outcomes, reports, strict=True)]
    page = (
        '<!DOCTYPE html><html><head><meta charset="utf-8"><title>cgactl study report</title>'
        f"<style>{CSS}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n"
    )
    index = out_dir / "index.html"
    tmp = temporary_path(index)  # unique to this process: concurrent writers never share it
    tmp.write_text(page, encoding="utf-8")
    os.replace(tmp, index)
    return index
