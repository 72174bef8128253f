"""The README's results section, written from the last full run (``make readme``).

``python -m reports.readme_results [--out reports/out]`` copies the numbers the README quotes
from the run's summary tables (``<out>/<study>/summary.csv``) into ``docs/results/<study>.csv``
(a few columns, 4 significant digits, committed), its two figures into ``docs/img/``, and
rewrites the README between :data:`BEGIN` and :data:`END` from those CSV files only
(:func:`render_section`), so a test can check that the README says what the shipped results
say. Where a number depends on rounding (the undamped pseudo-inverse at a singularity), the
section states a robust quantity: its ratio to the damped run, as an order of magnitude.
"""

from __future__ import annotations

import argparse
import csv
import math
import shutil
import sys
import textwrap
from pathlib import Path

from cgactl.errors import CgaError
from cgactl.reports.tables import Q_DIFF, column_label, format_value

ROOT = Path(__file__).resolve().parents[1]
RESULTS_DIR = ROOT / "docs" / "results"
IMG_DIR = ROOT / "docs" / "img"
README = ROOT / "README.md"
BEGIN = "<!-- results:begin (written by `make readme` from docs/results; do not edit) -->"
END = "<!-- results:end -->"
WIDTH = 96  # the README's prose is wrapped at this width
#: the columns the README quotes, per study
RESULTS: dict[str, tuple[str, ...]] = {
    "paper_arm_circle": ("position_max_ss", "decay_rate", "orientation_max_ss", "min_h", Q_DIFF),
    "singularity": ("peak_qdot", "position_max", "position_max_ss", "damping_share", Q_DIFF),
}
#: (study, figure in the run) -> file name under docs/img
FIGURES = {
    ("paper_arm_circle", "position.png"): "paper_arm_circle_position.png",
    ("singularity", "control.png"): "singularity_control.png",
}


class ResultsError(CgaError):
    """A run lacks a table, a case or a column the README quotes (``path``: what is missing)."""

    def __init__(self, message: str, path: Path | None = None) -> None:
        super().__init__(message)
        self.path = path


def _read(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def extract(out_dir: Path, results_dir: Path = RESULTS_DIR, img_dir: Path = IMG_DIR) -> None:
    """Copy the quoted columns and figures of the run in ``out_dir`` into the docs."""
    results_dir.mkdir(parents=True, exist_ok=True)
    for study, columns in RESULTS.items():
        source = out_dir / study / "summary.csv"
        if not source.is_file():
            raise ResultsError(f"{source} is missing: run 'make paper' first", source)
        rows = [r for r in _read(source) if r.get("status") == "ok"]
        if not rows or any(c not in rows[0] for c in columns):
            raise ResultsError(f"{source} has no ok case with the columns {columns}", source)
        with open(results_dir / f"{study}.csv", "w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle, lineterminator="\n")
            writer.writerow(["case", *columns])
            for row in rows:
                cells = [format_value(float(row[c])) if row[c] else "" for c in columns]
                writer.writerow([row["case"], *cells])
    img_dir.mkdir(parents=True, exist_ok=True)
    for (study, figure), name in FIGURES.items():
        shutil.copyfile(out_dir / study / "figures" / figure, img_dir / name)


def _table(rows: list[dict[str, str]], columns: tuple[str, ...]) -> list[str]:
    header = ["case", *(column_label(c) for c in columns)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        cells = [row["case"], *(row[c] or "—" for c in columns)]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _value(rows: list[dict[str, str]], case: str, column: str) -> float:
    for row in rows:
        if row["case"] == case and row[column]:
            return float(row[column])
    raise ResultsError(f"no {column} for case {case!r} in the shipped results")


def render_section(results_dir: Path = RESULTS_DIR) -> str:
    """The README's results section, from the shipped CSV files alone."""
    circle = _read(results_dir / "paper_arm_circle.csv")
    singular = _read(results_dir / "singularity.csv")
    rate = _value(circle, "cga", "decay_rate")
    same = _value(circle, "pinocchio", Q_DIFF)
    plain = _value(singular, "cga_plain", "peak_qdot")
    dls = _value(singular, "cga_dls", "peak_qdot")
    qp = _value(singular, "qp", "peak_qdot")
    tracked = _value(singular, "cga_dls", "position_max_ss")
    ratio = plain / dls
    order = 10 ** math.floor(math.log10(ratio))
    lines = [
        BEGIN,
        "The paper's arm tracking the eq. 46 circle with the tool pointing down (k₁ = 1, "
        "k₂ = 2, stacked position + direction task, adaptive DLS, dt = 1 ms, zero-order hold; "
        "every method sees the same reference sample at t_k and the feed-forward enters inside "
        "the law). The numbers are those of the last full run (`docs/results/`, written by "
        "`make readme`); the columns are defined in the report's legend:",
        "",
        *_table(circle, RESULTS["paper_arm_circle"]),
        "",
        f"The fitted decay rate of the cga case is {rate:.4g} 1/s, i.e. k₁, as the corrected "
        "closed loop ε̇ = −k₁ε predicts; the printed eq. 34, ε̇ = (1 − k₁)ε, predicts no decay "
        "at all at k₁ = 1 and divergence below it ([docs/errata.md](docs/errata.md)). The CGA "
        f"and Pinocchio controllers give the same joint trajectory to {same:.1e} rad.",
        "",
        "![Paper arm: end-effector position against the eq. 46 reference]"
        "(docs/img/paper_arm_circle_position.png)",
        "",
        "Past full reach (the singularity study) the plain pseudo-inverse drives the joints "
        f"more than {order:g} times faster than the adaptive DLS of eq. 43 (peak |q̇| ratio "
        f"{ratio:.0f} in the last run; the undamped peak at the singularity depends on "
        "rounding, so only its order of magnitude is meaningful). The adaptive DLS peaks at "
        f"{dls:.2g} rad/s and recovers tracking ({tracked:.2g} m after the transient); the QP "
        f"baseline, with its joint speed limits, peaks at {qp:.2g} rad/s:",
        "",
        "![Singularity study: control signals of every method](docs/img/singularity_control.png)",
        END,
    ]
    kept = (BEGIN, END, "|", "!")  # markers, table rows and figures stay on one line
    return "\n".join(
        line if not line or line.startswith(kept) else textwrap.fill(line, WIDTH) for line in lines
    )


def readme_section(text: str) -> str:
    """The part of a README text between the markers, markers included."""
    start, end = text.find(BEGIN), text.find(END)
    if start < 0 or end < start:
        raise ResultsError("the README has no results markers")
    return text[start : end + len(END)]


def write_readme(readme: Path = README, results_dir: Path = RESULTS_DIR) -> None:
    """Replace the README's results section by :func:`render_section`."""
    text = readme.read_text(encoding="utf-8")
    readme.write_text(
        text.replace(readme_section(text), render_section(results_dir)), encoding="utf-8"
    )


def main(argv: list[str] | None = None) -> int:
    """``make readme``: docs/results and the README's results section from a finished run."""
    parser = argparse.ArgumentParser(
        prog="python -m reports.readme_results", description=main.__doc__,
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )  # fmt: skip
    parser.add_argument("--out", type=Path, default=Path("reports") / "out",
                        help="output directory of the full run")  # fmt: skip
    args = parser.parse_args(argv)
    try:
        extract(args.out)
        write_readme()
    except (ResultsError, OSError) as exc:
        print(f"readme: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {RESULTS_DIR.relative_to(ROOT)}/ and the results section of README.md")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
