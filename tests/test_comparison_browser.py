"""cgactl.reports.comparison_replay in a real browser: headless Chromium opens a comparison replay
from file:// and works its legend and timeline.

Checks that every method's robot is drawn (one THREE.Mesh per visual geometry, the methods
sharing each geometry object: the mesh was sent once), that the show checkbox, the solo
button and "show all" change which methods are visible, that the time slider spans the run
and moves each method's tool to Pinocchio's positions, and that the page logged no error and
requested nothing but file:/data:/blob: URLs. A PNG screenshot is left in the temp directory.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from browser_probe import CHROMIUM, ReplayBrowser
from replay_fixtures import Run, ee_positions, synthetic_run

from cgactl.reports.comparison_replay import VERTEX_GRID, MethodTrack, write_comparison
from cgactl.reports.replay import MAX_FPS, frame_indices, node_names

pytestmark = pytest.mark.browser

#: [m] the poses are sent on grids (half a VERTEX_GRID step per coordinate, a rotation off
#: by ~3e-5 rad for a tool ~0.1 m from its frame) and the browser keeps float32 coordinates
FLOAT32_POSITION = VERTEX_GRID / 2 + 1e-5
METHODS = (("cga", 0x1F77B4), ("pinocchio", 0xFF7F0E), ("qp", 0x2CA02C))

_SCENE_JS = """
(args) => {
  const lookup = (path) => {
    let node = viewer.scene_tree;
    for (const part of path.split("/").filter((p) => p.length > 0)) {
      node = node.children[part];
      if (node === undefined) return null;
    }
    return node;
  };
  const out = {};
  for (const method of replay.methods) {
    const robot = lookup("/meshcat/methods/" + method + "/robot");
    const meshes = {};
    for (const [name, child] of Object.entries(robot === null ? {} : robot.children)) {
      const mesh = child.children["<object>"].object;
      meshes[name] = {isMesh: mesh.isMesh === true, geometry: mesh.geometry.uuid,
                      opacity: mesh.material.opacity};
    }
    out[method] = {meshes: meshes, visible: lookup("/meshcat/methods/" + method).object.visible};
  }
  return out;
}
"""

_TOOL_JS = """
(args) => {
  const slider = document.getElementById("replay-time");
  slider.value = String(args.time);
  slider.dispatchEvent(new Event("input"));
  const out = {};
  for (const method of replay.methods) {
    const node = viewer.scene_tree.children["meshcat"].children["methods"].children[method]
      .children["robot"].children[args.ee];
    const world = node.object.getWorldPosition(viewer.scene.position.clone());
    const local = viewer.scene.worldToLocal(world);
    out[method] = [local.x, local.y, local.z];
  }
  return out;
}
"""

_VISIBLE_JS = """
() => Object.fromEntries(replay.methods.map((m) => [m,
  viewer.scene_tree.children["meshcat"].children["methods"].children[m].object.visible]))
"""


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


def test_comparison_replay_shows_hides_solos_and_seeks(
    browser: ReplayBrowser, tmp_path: Path
) -> None:
    run: Run = synthetic_run("ur5")
    offsets = {name: 0.25 * k for k, (name, _) in enumerate(METHODS)}
    tracks = [
        MethodTrack(name, colour, run.times, run.q + offsets[name],
                    trace=ee_positions(run, run.q + offsets[name]))
        for name, colour in METHODS
    ]  # fmt: skip
    angle = 2 * np.pi * run.times / run.times[-1]
    reference = np.column_stack([0.3 * np.cos(angle), 0.3 * np.sin(angle), 0.4 + 0 * angle])
    page_file = write_comparison(
        tmp_path / "compare.html", run.model, run.visual_model, tracks,
        reference_path=reference, target_times=run.times, target=reference,
        title="ur5 comparison test",
    )  # fmt: skip
    names = node_names(run.visual_model)
    ee = names[run.visual_model.getGeometryId(run.ee_geometry)]
    kept = frame_indices(run.times, MAX_FPS)
    frame = kept[len(kept) // 3]
    seek = float(run.times[frame] - run.times[0])

    with browser.opened(page_file, size=(1200, 800)) as (page, report):
        scene = page.evaluate(_SCENE_JS, {})
        assert sorted(scene) == sorted(name for name, _ in METHODS)
        shared = None
        for method, drawn in scene.items():
            assert sorted(drawn["meshes"]) == sorted(names), method
            assert all(m["isMesh"] for m in drawn["meshes"].values()), method
            assert all(m["opacity"] < 1.0 for m in drawn["meshes"].values()), method  # ghosts
            assert drawn["visible"], method
            geometry = {n: m["geometry"] for n, m in drawn["meshes"].items()}
            assert shared is None or geometry == shared, "each mesh is drawn from one geometry"
            shared = geometry

        slider = page.locator("#replay-time")
        assert slider.count() == 1
        duration = float(run.times[-1] - run.times[0])
        assert float(slider.get_attribute("max") or "nan") == pytest.approx(duration, abs=1e-6)
        assert page.evaluate("viewer.animator.duration") == pytest.approx(duration, abs=1e-6)
        tools = page.evaluate(_TOOL_JS, {"time": seek, "ee": ee})
        for name, _ in METHODS:
            expected = ee_positions(run, (run.q + offsets[name])[[frame]])[0]
            np.testing.assert_allclose(tools[name], expected, atol=FLOAT32_POSITION)
        assert np.linalg.norm(np.subtract(tools["cga"], tools["qp"])) > 0.01

        page.locator("#show-pinocchio").uncheck()
        assert page.evaluate(_VISIBLE_JS) == {"cga": True, "pinocchio": False, "qp": True}
        page.locator("#solo-qp").click()
        assert page.evaluate(_VISIBLE_JS) == {"cga": False, "pinocchio": False, "qp": True}
        assert not page.locator("#show-cga").is_checked()
        page.locator("#show-all").click()
        assert page.evaluate(_VISIBLE_JS) == {"cga": True, "pinocchio": True, "qp": True}
        page.evaluate(
            "() => new Promise((done) => requestAnimationFrame(() => "
            "requestAnimationFrame(() => done(null))))"
        )
        screenshot = Path(tempfile.gettempdir()) / "cgactl_comparison_replay.png"
        page.screenshot(path=str(screenshot))

    assert report.page_errors == []
    assert report.console_errors == []
    assert report.request_urls, "the page made no request at all"
    assert [u for u in report.request_urls if not u.startswith(("file:", "data:", "blob:"))] == []
    assert screenshot.stat().st_size > 0
