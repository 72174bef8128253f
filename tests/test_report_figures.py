"""Study figures: every swept case drawn, one sequential colour map per swept parameter, the
legend outside the axes, and round-off-constant components on a fixed symmetric range with a
note instead of an offset label (reports.figures, reports.figure_style)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from cgactl.reports import figures
from cgactl.reports.figure_style import ROUND_OFF, case_styles, round_off_axis
from cgactl.studies.runner import StudyOutcome, run_study
from cgactl.studies.spec import load_study
from tests.study_fixtures import write_study

SWEEP = """
[sweep]
methods = ["cga"]
mode = "one_at_a_time"
k1 = [0.5, 1.0, 2.0]
k2 = [1.0, 4.0]
"""


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> StudyOutcome:
    tmp = tmp_path_factory.mktemp("figures")
    study = load_study(write_study(tmp, name="swept", duration=0.2, extra=SWEEP))
    from tests.study_fixtures import standin_case

    return run_study(study, tmp / "out", case_fn=standin_case, jobs=1, progress=False)


def _luminance(rgba: Any) -> float:
    r, g, b = rgba[:3]
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def test_one_sequential_map_per_swept_parameter() -> None:
    variants: dict[str, dict[str, float]] = {
        "cga-k1_2": {"k1": 2.0}, "cga-k1_0.5": {"k1": 0.5}, "cga-k1_1": {"k1": 1.0},
        "cga-k2_1": {"k2": 1.0}, "cga-k2_4": {"k2": 4.0}, "pinocchio": {}, "qp": {},
    }  # fmt: skip
    styles = case_styles(variants)
    assert list(styles) == list(variants)
    k1 = [styles[f"cga-k1_{v}"].colour for v in ("0.5", "1", "2")]
    # darker with the swept value, all of one hue (Blues: blue channel dominates)
    assert _luminance(k1[0]) > _luminance(k1[1]) > _luminance(k1[2])
    assert all(c[2] > c[0] for c in k1)
    k2 = [styles[f"cga-k2_{v}"].colour for v in ("1", "4")]
    assert _luminance(k2[0]) > _luminance(k2[1]) and all(c[0] > c[2] for c in k2)  # Oranges
    assert styles["cga-k1_0.5"].label == "cga-k1_0.5 (k1 = 0.5)"
    colours = [tuple(np.atleast_1d(s.colour)) for s in styles.values()]
    assert len(set(map(str, colours))) == len(colours)


def test_round_off_component_gets_a_fixed_symmetric_range_and_a_note() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (flat, moving) = plt.subplots(2)
    values = -1.0 + 1e-13 * np.sin(np.linspace(0, 10, 200))
    flat.plot(values)
    assert round_off_axis(flat, [values])
    low, high = flat.get_ylim()
    assert low == pytest.approx(-1.1, abs=1e-12) and high == pytest.approx(-0.9, abs=1e-12)
    assert 0.5 * (low + high) == pytest.approx(-1.0, abs=1e-12)
    notes = [t.get_text() for t in flat.texts]
    assert len(notes) == 1 and "round-off" in notes[0] and "2.0e-13" in notes[0]
    ramp = np.linspace(0.0, 10 * ROUND_OFF, 5)
    moving.plot(ramp)
    assert not round_off_axis(moving, [ramp]) and not moving.texts
    fig.canvas.draw()
    assert flat.yaxis.get_major_formatter().get_offset() == ""  # no "1e−13−1" label
    assert not moving.yaxis.get_major_formatter().get_useOffset()  # a scale factor at most
    plt.close(fig)


def test_swept_study_figures_show_every_case_with_the_legend_outside(
    swept: StudyOutcome, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    saved: dict[str, Any] = {}
    real_save = figures._save

    def keep(fig: Any, path: Path, title: str) -> Path:
        written = real_save(fig, path, title)  # lays the figure out, then writes it
        saved[path.name] = {
            "lines": [[line.get_label() for line in ax.get_lines()] for ax in fig.axes],
            "legends": [leg for leg in fig.legends],
            "in_axes": [ax.get_legend() for ax in fig.axes],
            "axes_right": max(ax.get_position().x1 for ax in fig.axes),
            "legend_left": min(leg.get_window_extent().x0 for leg in fig.legends) / fig.bbox.width
            if fig.legends
            else None,
            "texts": [t.get_text() for ax in fig.axes for t in ax.texts],
        }
        return written

    monkeypatch.setattr(figures, "_save", keep)
    figures.write_figures(swept, tmp_path)
    cases = sorted(swept.records)
    assert len(cases) == 5 + 2  # 3 + 2 swept cga cases, pinocchio and qp
    control = saved["control.png"]
    assert len(control["lines"]) == 6  # one panel per joint
    for labels in control["lines"]:
        assert len(labels) == len(cases)
        assert {label.split(" ")[0] for label in labels} == set(cases)
    for name, figure in saved.items():
        assert figure["legends"] and not any(figure["in_axes"]), name
        assert figure["legend_left"] >= figure["axes_right"] - 1e-9, name
    orientation = saved["orientation.png"]
    # the stand-in's direction is exactly (0, 0, -1): three notes, no offset label
    assert sum("round-off" in t for t in orientation["texts"]) == 3
