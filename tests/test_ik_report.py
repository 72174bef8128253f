"""reports.ik_report: the page's TRAC-IK-style table holds the numbers of ik_summary.csv (chains
as rows), the protocol is printed, and the figures are real PNG files."""

from __future__ import annotations

import html
import re
from pathlib import Path

import pandas as pd

from cgactl.studies.ik_benchmark.run import BenchmarkConfig, run_benchmark


def test_table_protocol_and_figures(tmp_path: Path) -> None:
    config = BenchmarkConfig(
        robots=("so100", "ur5"),
        methods=("cga", "qp"),
        samples=20,
        seed=3,
        executor="serial",
        out=tmp_path,
    )
    outcome = run_benchmark(config, progress=False)
    page = outcome.index.read_text(encoding="utf-8")
    summary = pd.read_csv(outcome.summary_csv)
    tables = re.findall(r"<table>.*?</table>", page, flags=re.S)
    assert len(tables) == 2  # mid-range seed, random seed
    for table, kind in zip(tables, ("mid", "random"), strict=True):
        rows = re.findall(r"<tr><td class=text>(.*?)</td>(.*?)</tr>", table)
        assert [html.unescape(name) for name, _ in rows] == ["so100", "ur5"]
        for name, cells in rows:
            values = re.findall(r"<td[^>]*>([^<]*)</td>", cells)
            of_chain = summary[summary["chain"] == html.unescape(name)]
            expected = [str(int(of_chain["dof"].iloc[0]))]
            for method in ("cga", "qp"):
                row = of_chain[(of_chain["method"] == method) & (of_chain["seed_kind"] == kind)]
                expected += [
                    f"{100 * row['solve_rate'].iloc[0]:.2f}",
                    f"{100 * row['within_timeout_rate'].iloc[0]:.2f}",
                    f"{row['mean_time_ms'].iloc[0]:.3f}",
                ]
            assert values == expected
    assert "PCG64(3)" in page and "1e-05 m" in page and "1e-05 rad" in page
    for figure in ("ik_time_cdf.png", "ik_pos_error_hist.png", "ik_rot_error_hist.png"):
        assert f"src='{figure}'" in page
        assert (tmp_path / figure).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
