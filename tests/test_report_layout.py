"""The report's figure layout (reports.figure_layout): every figure the paper report draws (each
shipped study, run for a short time, and the IK benchmark's page) keeps every text inside the
canvas, its legend clear of the axes and its rows apart, measured on the renderer's text
extents against the figure's box; and the checker itself sees a label that leaves the canvas.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from cgactl.reports import figures, ik_report, task_figures
from cgactl.reports.figure_layout import DPI, fit_layout, save_figure, text_outside, write_png
from cgactl.studies import STUDIES_DIR
from cgactl.studies.cases import run_case
from cgactl.studies.runner import StudyOutcome, run_study
from cgactl.studies.spec import load_study

#: [s] simulated per case: long enough for every figure, its legend and its labels
DURATION = 0.3

#: (study, figure file) → the layout problems found when it was saved
Checked = dict[tuple[str, str], list[str]]


def _checking(monkeypatch: pytest.MonkeyPatch, found: Checked, study: str) -> None:
    def save(fig: Any, path: Any) -> None:
        save_figure(fig, path)
        found[study, Path(path).name] = text_outside(fig)

    for module in (figures, task_figures, ik_report):
        monkeypatch.setattr(module, "save_figure", save)


def _short(file: Path) -> Any:
    study = load_study(file)
    return replace(study, duration=min(study.duration, DURATION),
                   transient=min(study.transient, 0.5 * DURATION))  # fmt: skip


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> list[StudyOutcome]:
    out = tmp_path_factory.mktemp("layout")
    files = sorted(STUDIES_DIR.glob("*.toml"))
    return [run_study(_short(f), out, case_fn=run_case, jobs=1, progress=False) for f in files]


@pytest.mark.slow
def test_every_study_figure_keeps_its_text_inside_the_canvas(
    outcomes: list[StudyOutcome], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    found: Checked = {}
    for outcome in outcomes:
        _checking(monkeypatch, found, outcome.study.name)
        unit = next(iter(r.info.get("length_unit", "m") for r in outcome.records.values()))
        paths = figures.write_figures(outcome, tmp_path / outcome.study.name, unit)
        assert {p.name for p in paths} == {
            name for study, name in found if study == outcome.study.name
        }
    assert len(found) >= 5 * len(outcomes)
    assert {k: v for k, v in found.items() if v} == {}


def test_the_ik_figures_keep_their_text_inside_the_canvas(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from cgactl.studies.ik_benchmark.summary import ERROR_BINS, TIME_BINS, Aggregates

    found: Checked = {}
    _checking(monkeypatch, found, "ik")
    rng = np.random.default_rng(0)
    methods = ("cga", "pinocchio", "qp", "pink", "nlp")
    time_hist = {m: rng.integers(0, 50, TIME_BINS.size - 1) for m in methods}
    error_hist = {m: rng.integers(0, 50, ERROR_BINS.size - 1) for m in methods}
    aggregates = Aggregates(rows=[], time_hist=time_hist, pos_hist=error_hist,
                            rot_hist=error_hist)  # fmt: skip
    names = ik_report._figures(tmp_path, aggregates, 5e-3)
    assert sorted(names) == sorted(name for _, name in found) and len(names) == 3
    assert {k: v for k, v in found.items() if v} == {}


def test_the_check_sees_a_label_that_leaves_the_canvas() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(4, 3), sharex=True, squeeze=False)
    axes[0, 0].plot([0, 1], [0, 1], label="a curve with a long legend label")
    axes[0, 0].set_ylabel("a label")
    fig.legend(loc="center right", bbox_to_anchor=(1.0, 0.5))
    fig.suptitle("title")
    fig.subplots_adjust(left=0.0, right=1.0, top=1.0)  # the default layout, squeezed
    problems = text_outside(fig)
    assert any("leaves the canvas" in p for p in problems), problems
    fit_layout(fig)
    assert text_outside(fig) == []
    plt.close(fig)


def test_a_figure_png_is_a_palette_image_close_to_the_full_colour_plot(tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image

    fig, ax = plt.subplots(figsize=(6.0, 3.0), dpi=DPI)
    t = np.linspace(0.0, 10.0, 500)
    for j in range(8):  # the default colour cycle, antialiased lines, a legend
        ax.plot(t, np.sin(t + j), label=f"q{j}")
    ax.legend()
    fig.canvas.draw()
    drawn = fig.canvas.buffer_rgba()  # type: ignore[attr-defined]  # what matplotlib drew
    full = np.asarray(drawn)[..., :3].astype(int)
    write_png(fig, tmp_path / "f.png", dpi=DPI)
    plt.close(fig)
    with Image.open(tmp_path / "f.png") as image:
        assert image.mode == "P" and image.size == (full.shape[1], full.shape[0])
        written = np.asarray(image.convert("RGB")).astype(int)
    assert np.abs(written - full).max() <= 24  # of 255
    error = np.abs(written - full).max(axis=2)  # per pixel, of 255
    assert np.mean(error > 8) < 0.03  # a few antialiased edge pixels, none far off
