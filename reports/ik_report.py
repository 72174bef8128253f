"""The IK benchmark's report page: ``index.html`` with the protocol, the TRAC-IK-style table
(chains as rows; per method the solve rate, the rate within the timeout and the mean time per
solve, for the mid-range and the random seed; "n/a" with the reason where a method cannot
handle a chain), cga's mean time over each peer's per chain, a solve-time CDF per method (all
chains) and per chain, and histograms of the final position and rotation errors (PNG figures
beside it)."""

from __future__ import annotations

import html
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from cgactl.reports.figure_layout import save_figure
from cgactl.studies.ik_benchmark.protocol import SEED_KINDS, TOLERANCE, protocol_text
from cgactl.studies.ik_benchmark.summary import ERROR_BINS, RATIO_METHODS, TIME_BINS, Aggregates
from cgactl.studies.paper_addons import AddonResult

CSS = """
body { font-family: sans-serif; max-width: 1400px; margin: 1em auto; padding: 0 1em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }
td.text, th.text { text-align: left; } .low { color: #a00; } .note { color: #555; }
img { max-width: 49%; border: 1px solid #ddd; margin: 2px; }
"""


def _e(text: Any) -> str:
    return html.escape(str(text))


def _pct(value: float) -> str:
    return "–" if math.isnan(value) else f"{100.0 * value:.2f}"


def _ms(value: float) -> str:
    return "–" if math.isnan(value) else f"{value:.3f}"


def _targets(row: Mapping[str, Any]) -> str:
    return str(row.get("targets", "pose"))


def _families(rows: list[dict[str, Any]]) -> bool:
    """Whether the run has target families other than full poses (the table shows them)."""
    return any(_targets(r) != "pose" for r in rows)


def _table(rows: list[dict[str, Any]], methods: list[str], kind: str) -> str:
    """Chains (and target families) as rows; per method: solved %, within the timeout %, mean
    time [ms]."""
    cells = {(r["chain"], _targets(r), r["method"]): r for r in rows if r["seed_kind"] == kind}
    keys = list(dict.fromkeys((r["chain"], _targets(r)) for r in rows))
    family = _families(rows)
    head = "".join(f"<th colspan=3>{_e(m)}</th>" for m in methods)
    sub = "<th>solved %</th><th>≤ T %</th><th>mean ms</th>" * len(methods)
    body = []
    for chain, targets in keys:
        dof = next(r["dof"] for r in rows if r["chain"] == chain)
        tds = []
        for m in methods:
            r = cells.get((chain, targets, m))
            if r is None:
                tds.append("<td>–</td>" * 3)
                continue
            if str(r.get("note", "")).startswith("n/a"):
                tds.append(f"<td colspan=3 class=note title='{_e(r['note'])}'>n/a</td>")
                continue
            low = ' class="low"' if r["within_timeout_rate"] < 0.995 else ""
            tds.append(
                f"<td>{_pct(r['solve_rate'])}</td><td{low}>"
                f"{_pct(r['within_timeout_rate'])}</td><td>{_ms(r['mean_time_ms'])}</td>"
            )
        what = f"<td class=text>{_e(targets)}</td>" if family else ""
        body.append(f"<tr><td class=text>{_e(chain)}</td><td>{dof}</td>{what}{''.join(tds)}</tr>")
    what_head = "<th class=text rowspan=2>targets</th>" if family else ""
    return (
        f"<table><tr><th class=text rowspan=2>chain</th><th rowspan=2>dof</th>{what_head}"
        f"{head}</tr><tr>{sub}</tr>{''.join(body)}</table>"
    )


def _ratio_table(rows: list[dict[str, Any]], kind: str) -> str:
    """Chains (and target families) as rows; per peer (and nlp) in the run: cga's mean time
    per solve over theirs."""
    cga = [r for r in rows if r["method"] == "cga" and r["seed_kind"] == kind]
    present = {r["method"] for r in rows}
    peers = [p for p in RATIO_METHODS if p in present]
    if not cga or not peers:
        return ""
    family = _families(rows)
    head = "".join(f"<th>cga / {_e(p)}</th>" for p in peers)
    body = "".join(
        f"<tr><td class=text>{_e(r['chain'])}</td>"
        + (f"<td class=text>{_e(_targets(r))}</td>" if family else "")
        + "".join(
            "<td>–</td>"
            if math.isnan(float(r.get(f"cga_over_{p}", math.nan)))
            else f"<td>{float(r[f'cga_over_{p}']):.3f}</td>"
            for p in peers
        )
        + "</tr>"
        for r in cga
    )
    what_head = "<th class=text>targets</th>" if family else ""
    return f"<table><tr><th class=text>chain</th>{what_head}{head}</tr>{body}</table>"


def _chain_cdfs(out: Path, aggregates: Aggregates, timeout_s: float) -> list[str]:
    """One solve-time CDF per chain with every method that ran on it."""
    names = []
    for chain, hists in aggregates.chain_time_hist.items():
        curves = {m: (TIME_BINS[1:], np.cumsum(c) / max(int(c.sum()), 1)) for m, c in hists.items()}
        names.append(
            _figure(
                out / f"ik_time_cdf_{chain}.png",
                f"{chain}: solve time, both seeds; dashed: the timeout",
                "time per solve [s]",
                "fraction of solves",
                curves,
                vline=timeout_s,
            )
        )
    return names


def _figure(
    path: Path,
    title: str,
    xlabel: str,
    ylabel: str,
    curves: Mapping[str, Any],
    vline: float | None = None,
    step: bool = False,
) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for label, (x, y) in curves.items():
        if step:
            ax.step(x, y, where="post", label=label)
        else:
            ax.plot(x, y, label=label)
    if vline is not None:
        ax.axvline(vline, color="k", linestyle="--", linewidth=0.8)
    ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)
    plt.close(fig)
    return path.name


def _figures(out: Path, aggregates: Aggregates, timeout_s: float) -> list[str]:
    cdf = {}
    for method, counts in aggregates.time_hist.items():
        total = max(int(counts.sum()), 1)
        cdf[method] = (TIME_BINS[1:], np.cumsum(counts) / total)
    names = [
        _figure(
            out / "ik_time_cdf.png",
            "solve time, every solve (all chains, both seeds); dashed: the timeout",
            "time per solve [s]",
            "fraction of solves",
            cdf,
            vline=timeout_s,
        )
    ]
    for key, hist, unit in (("pos", aggregates.pos_hist, "m"), ("rot", aggregates.rot_hist, "rad")):
        curves = {m: (ERROR_BINS[:-1], c / max(int(c.sum()), 1)) for m, c in hist.items()}
        names.append(
            _figure(
                out / f"ik_{key}_error_hist.png",
                f"final {'position' if key == 'pos' else 'rotation'} error, max over axes; dashed: "
                f"the tolerance {TOLERANCE:g} {unit}",
                f"error [{unit}]",
                "fraction of solves",
                curves,
                vline=TOLERANCE,
                step=True,
            )
        )
    return names


def write_ik_report(
    out: Path, facts: Mapping[str, Any], aggregates: Aggregates, wall_s: float
) -> Path:
    """Write ``out/index.html`` and its figures; returns the page's path."""
    methods = [m for m, _, _ in facts["methods"]]
    rows = aggregates.rows
    figures = _figures(out, aggregates, float(facts["timeout_s"]))
    means = {m: [r["mean_time_ms"] for r in rows if r["method"] == m] for m in methods}
    ratios = [
        f"{a} / {b} = {sum(means[a]) / sum(means[b]):.3f}"
        for a, b in (("cga", "pink"), ("cga", "pinocchio"))
        if means.get(a) and means.get(b)
    ]
    samples = ", ".join(f"{m}: {n}" for m, n in facts["samples"].items())
    timed = [(float(r.get("mean_time_ms", "nan")), int(r.get("solves", 0) or 0)) for r in rows]
    solving = sum(ms * n for ms, n in timed if ms == ms) * 1e-3  # n/a rows have NaN
    wall = f"wall time of this invocation {wall_s:.1f} s"
    if "chunks_planned" in facts:
        wall += (f" ({facts['chunks_computed']} of {facts['chunks_planned']} chunks computed "
                 "now, the others reused from earlier invocations)")  # fmt: skip
    wall += f"; the solves' own time, summed over every row: {solving:.1f} s"
    body = [
        "<h1>IK benchmark (TRAC-IK protocol)</h1>",
        f"<p>N per chain: {_e(samples)}; seed {facts['seed']}; timeout "
        f"{float(facts['timeout_s']) * 1e3:g} ms; executor: {_e(facts['executor'])}; "
        f"{_e(wall)}. Files: <a href='ik_results.parquet'>ik_results.parquet</a> "
        "(one row per solve), <a href='ik_summary.csv'>ik_summary.csv</a>.</p>",
        "<h2>Protocol</h2><ul>"
        + "".join(
            f"<li>{_e(t)}</li>"
            for t in protocol_text(int(facts["seed"]), float(facts["timeout_s"]))
        )
        + "</ul>",
        "<h2>Methods</h2><ul>"
        + "".join(
            f"<li><b>{_e(m)}</b>: {_e(doc)}; budget {_e(opts)}</li>"
            for m, doc, opts in facts["methods"]
        )
        + "</ul>",
    ]
    for kind in SEED_KINDS:
        title = "mid-range seed (TRAC-IK's)" if kind == "mid" else "random seed"
        body.append(f"<h2>Results, {title}</h2>" + _table(rows, methods, kind))
        ratio_table = _ratio_table(rows, kind)
        if ratio_table:
            body.append(
                "<p>cga's mean time per solve over each peer's and nlp's, per chain (this "
                "seed; cga_over_&lt;method&gt; in ik_summary.csv):</p>" + ratio_table
            )
    unsupported = facts.get("not_applicable", [])
    if unsupported:
        body.append(
            "<p class=note>n/a: "
            + _e("; ".join(f"{m} on {c}: {why}" for m, c, why in unsupported))
            + ".</p>"
        )
    if ratios:
        body.append(
            "<p>Mean time per solve over the chains (both seeds), same run: "
            + _e("; ".join(ratios))
            + ".</p>"
        )
    body.append(
        "<p class=note>≤ T: solved within the timeout (wall time, load-sensitive; "
        "red below 99.5 %). The solve rate itself does not depend on the load"
        + (
            ", except tracik's: TRAC-IK restarts until its wall-time budget runs out, so its "
            "solve rate and its time depend on the machine's speed and load"
            if "tracik" in methods
            else ""
        )
        + ".</p>"
    )
    body.append("<h2>Figures</h2>" + "".join(f"<img src='{_e(f)}' alt='{_e(f)}'>" for f in figures))
    per_chain = _chain_cdfs(out, aggregates, float(facts["timeout_s"]))
    body.append(
        "<h3>Solve time per chain, every method</h3>"
        + "".join(f"<img src='{_e(f)}' alt='{_e(f)}'>" for f in per_chain)
    )
    body.append(
        "<h2>Chains</h2><ul>"
        + "".join(f"<li><b>{_e(n)}</b>: {_e(d)}</li>" for n, d in facts["robots"])
        + "</ul>"
    )
    page = out / "index.html"
    page.write_text(
        "<!doctype html><html><head><meta charset='utf-8'><title>IK benchmark"
        f"</title><style>{CSS}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n",
        encoding="utf-8",
    )
    return page


def paper_section(result: AddonResult, out_dir: Path) -> str:
    """The paper index's section of the IK short run: N and chains per method and why, the
    mid-range-seed table, and links to the short run's page and to the full run's, if any."""
    facts = result.facts
    methods = list(facts.get("samples", {}))
    every = len({r["chain"] for r in result.rows})
    spent = {m: sum(r["solves"] * r["mean_time_ms"] for r in result.rows if r["method"] == m)
             for m in methods}  # fmt: skip
    plan = "".join(
        f"<li><b>{_e(m)}</b>: N = {n} per chain on "
        f"{_e(', '.join(facts['chains'][m])) if len(facts['chains'][m]) < every else 'every chain'}"
        f" — {_e(facts['why'].get(m, ''))}; measured: {spent[m] * 1e-3:.1f} s of "
        "solves</li>"
        for m, n in facts["samples"].items()
    )
    links = []
    if result.index is not None:
        links.append(f"<a href='{_e(os.path.relpath(result.index, out_dir))}'>short run's page</a>")
    for label, path in result.links.items():
        links.append(f"<a href='{_e(os.path.relpath(path, out_dir))}'>{_e(label)}</a>")
    where = " of worker time, on the study cases' pool" if facts.get("shared_pool") else ""
    if "full benchmark" not in result.links:
        links.append("full benchmark: not run under this output root (cgactl ik-benchmark)")
    return "\n".join(
        [
            '<h2 id="ik-benchmark">' + _e(result.title) + "</h2>",
            f"<p>{result.computed} chunks computed in this run, {result.reused} reused; "
            f"{result.seconds:.1f} s{where}. N per method is chosen from its cost per solve"
            " (estimates below, for this 2-core machine unloaded; measured times grow with the"
            " load) so that the short run stays a small part of the paper command's "
            f"{float(facts['budget_s']):g} s budget; timeout "
            f"{float(facts['timeout_s']) * 1e3:g} ms.</p>",
            f"<ul>{plan}</ul>",
            "<h3>Mid-range seed (TRAC-IK's)</h3>" + _table(result.rows, methods, "mid"),
            "<p>" + " · ".join(links) + "</p>",
        ]
    )
