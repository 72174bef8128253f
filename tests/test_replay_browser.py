"""reports.replay in a real browser: headless Chromium opens each replay from file://.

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

from reports.meshes import triangle_mesh
from reports.replay import (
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
