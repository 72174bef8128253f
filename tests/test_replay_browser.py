"""cgactl.reports.replay in a real browser: headless Chromium opens each replay from file://.

Checks that the MeshCat viewer built the robot (one THREE.Mesh per visual geometry), that the
animation lasts as long as the run and moves the end effector to Pinocchio's positions, that
the page logged no error and requested nothing but file:/data:/blob: URLs. A PNG screenshot
of each replay is left in the temp directory for a human to look at.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from browser_probe import CHROMIUM, ReplayBrowser
from replay_fixtures import Run, ee_positions, synthetic_run

from cgactl.reports.meshes import triangle_mesh
from cgactl.reports.replay import (
    MAX_FPS,
    REFERENCE_PATH,
    ROBOT_PATH,
    TARGET_PATH,
    TRACE_PATH,
    frame_indices,
    node_names,
    write_replay,
)

pytestmark = pytest.mark.browser

# The browser keeps times and coordinates in float32.
FLOAT32_TIME = 1e-6  # [s]
FLOAT32_POSITION = 1e-5  # [m]


@pytest.fixture(scope="module")
def browser() -> Iterator[ReplayBrowser]:
    if not CHROMIUM.exists():
        pytest.fail(
            f"{CHROMIUM} not found: install Debian's chromium package (apt-get install chromium) "
            "to run the browser tests"
        )
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError as error:
        pytest.fail(f"python playwright is missing ({error}); pip install playwright")
    with ReplayBrowser() as session:
        yield session


@pytest.mark.parametrize("robot", ["ur5", "talos_legs", "panda"])
def test_replay_renders_and_animates(robot: str, browser: ReplayBrowser, tmp_path: Path) -> None:
    run: Run = synthetic_run(robot)
    angle = 2 * np.pi * run.times / run.times[-1]
    reference = np.column_stack([0.3 * np.cos(angle), 0.3 * np.sin(angle), 0.4 + 0 * angle])
    page_file = write_replay(
        tmp_path / f"{robot}.html",
        run.model,
        run.visual_model,
        run.times,
        run.q,
        reference_path=reference,
        ee_trace=ee_positions(run, run.q),
        title=f"{robot} replay test",
    )
    kept = frame_indices(run.times, MAX_FPS)
    early, late = kept[0], kept[len(kept) // 3]
    seek = [float(run.times[i] - run.times[0]) for i in (early, late)]
    names = node_names(run.visual_model)
    ee_node = f"{ROBOT_PATH}/{names[run.visual_model.getGeometryId(run.ee_geometry)]}"
    screenshot = Path(tempfile.gettempdir()) / f"cgactl_replay_{robot}.png"
    report = browser.probe(
        page_file,
        paths={
            "robot": ROBOT_PATH,
            "ee": ee_node,
            "reference": REFERENCE_PATH,
            "trace": TRACE_PATH,
            "target": TARGET_PATH,
        },
        seek_times=seek,
        screenshot_time=seek[1],
        screenshot=screenshot,
    )
    scene = report.scene

    assert report.page_errors == []
    assert report.console_errors == []
    assert report.request_urls, "the page made no request at all"
    assert [u for u in report.request_urls if not u.startswith(("file:", "data:", "blob:"))] == []

    assert sorted(scene["geometries"]) == sorted(names)
    for geometry_object, name in zip(run.visual_model.geometryObjects, names, strict=True):
        drawn = scene["geometries"][name]
        assert drawn["isMesh"] and drawn["type"] == "Mesh" and drawn["visible"], name
        assert drawn["meshesBelow"] == 1, name
        assert drawn["triangles"] == triangle_mesh(geometry_object).triangle_count, name
    assert scene["has"] == {"reference": True, "trace": True, "target": True}

    duration = run.times[-1] - run.times[0]
    assert scene["duration"] == pytest.approx(duration, abs=FLOAT32_TIME)
    assert np.allclose(scene["clip_durations"], duration, atol=FLOAT32_TIME)

    expected = ee_positions(run, run.q[[early, late]])
    np.testing.assert_allclose(scene["ee_positions"], expected, atol=FLOAT32_POSITION)
    moved = np.linalg.norm(np.subtract(*scene["ee_positions"]))
    assert moved > 0.01, f"end effector moved only {moved} m between t={seek}"
    assert screenshot.stat().st_size > 0


def test_each_replay_of_a_study_opens_renders_and_animates(
    browser: ReplayBrowser, tmp_path: Path
) -> None:
    """Run the shipped paper-arm circle study (shortened to 2 s, with per-method replays)
    through the runner, then open every replay it wrote from disk: all robot links are meshes,
    the clip lasts as long as the run, the tool link moves, no error, no request but
    file:/data:/blob:; its comparison replay holds every method, without error."""
    from cgactl import robots
    from cgactl.reports.index import build_study_report
    from cgactl.studies.cases import run_case
    from cgactl.studies.runner import run_study
    from cgactl.studies.spec import load_study

    shipped = Path(__file__).parents[1] / "studies" / "paper_arm_circle.toml"
    text = shipped.read_text().replace("duration = 10.0", "duration = 2.0")
    text = 'replay = "per-method"\n' + text.replace("transient = 5.0", "transient = 1.0")
    study_file = tmp_path / "paper_arm_circle.toml"
    study_file.write_text(text)
    study = load_study(study_file)
    outcome = run_study(study, tmp_path / "out", case_fn=run_case, jobs=1, progress=False)
    assert {n: r.status for n, r in outcome.records.items()} == {
        m.name: "ok" for m in study.methods
    }
    report = build_study_report(outcome, tmp_path / "out")
    assert report.problems == []

    entry = robots.load("paper_arm")
    names = node_names(entry.visual_model)
    tool_joint = entry.model.frames[entry.model.getFrameId("tool")].parentJoint
    tool_geometry = next(
        i for i, g in enumerate(entry.visual_model.geometryObjects) if g.parentJoint == tool_joint
    )
    replays = [tmp_path / "out" / rel for rel in report.replays.values()]
    assert sorted(report.replays) == sorted(m.name for m in study.methods)
    with browser.opened(tmp_path / "out" / report.comparison) as (page, opened):
        assert page.evaluate("replay.methods") == [m.name for m in study.methods]
        assert page.evaluate("viewer.animator.duration") == pytest.approx(2.0, abs=FLOAT32_TIME)
    assert opened.page_errors == [] and opened.console_errors == []
    assert [u for u in opened.request_urls if not u.startswith(("file:", "data:", "blob:"))] == []
    for page_file in replays:
        report = browser.probe(
            page_file,
            paths={
                "robot": ROBOT_PATH,
                "ee": f"{ROBOT_PATH}/{names[tool_geometry]}",
                "reference": REFERENCE_PATH,
                "trace": TRACE_PATH,
                "target": TARGET_PATH,
            },
            seek_times=[0.0, 0.5],
            screenshot_time=0.5,
        )
        scene = report.scene
        assert report.page_errors == [] and report.console_errors == [], page_file.name
        assert [
            u for u in report.request_urls if not u.startswith(("file:", "data:", "blob:"))
        ] == [], page_file.name
        assert sorted(scene["geometries"]) == sorted(names), page_file.name
        assert all(g["isMesh"] and g["visible"] for g in scene["geometries"].values())
        assert scene["has"] == {"reference": True, "trace": True, "target": True}
        assert scene["duration"] == pytest.approx(2.0, abs=FLOAT32_TIME), page_file.name
        moved = np.linalg.norm(np.subtract(*scene["ee_positions"]))
        assert moved > 0.05, f"{page_file.name}: the tool moved only {moved} m in 0.5 s"
