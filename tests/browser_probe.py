"""Open a replay page in headless Chromium and read its MeshCat scene back (test helper).

Used by tests/test_replay_browser.py and tests/test_comparison_browser.py; not a test module
itself.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]

# Reads the viewer's scene tree without creating nodes (SceneNode.find would create them).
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
  const robot = lookup(args.robot);
  const geometries = {};
  if (robot !== null) {
    for (const [name, child] of Object.entries(robot.children)) {
      const obj = child.children["<object>"];
      const mesh = obj === undefined ? null : obj.object;
      let meshesBelow = 0;
      child.object.traverse((o) => { if (o.isMesh) meshesBelow += 1; });
      geometries[name] = {
        isMesh: mesh !== null && mesh.isMesh === true,
        type: mesh === null ? null : mesh.type,
        triangles: mesh === null || !mesh.geometry || !mesh.geometry.index
          ? 0 : mesh.geometry.index.count / 3,
        meshesBelow: meshesBelow,
        visible: mesh !== null && mesh.visible,
      };
    }
  }
  const animator = viewer.animator;
  animator.pause();
  const positions = [];
  for (const t of args.times) {
    animator.seek(t);
    const node = lookup(args.ee);
    // MeshCat turns its three.js scene to z-up: read positions in the scene's frame
    const world = node.object.getWorldPosition(viewer.scene.position.clone());
    const local = viewer.scene.worldToLocal(world);
    positions.push([local.x, local.y, local.z]);
  }
  animator.seek(args.screenshot_time);
  return {
    geometries: geometries,
    duration: animator.duration,
    clip_durations: animator.actions.map((a) => a.getClip().duration),
    ee_positions: positions,
    has: {
      reference: lookup(args.reference) !== null,
      trace: lookup(args.trace) !== null,
      target: lookup(args.target) !== null,
    },
  };
}
"""


@dataclass
class PageReport:
    """What the page did and what its scene holds."""

    scene: dict[str, Any]
    console_errors: list[str] = field(default_factory=list)
    page_errors: list[str] = field(default_factory=list)
    request_urls: list[str] = field(default_factory=list)


class ReplayBrowser:
    """Headless Chromium session that opens replay pages from file:// and reads them back."""

    def __enter__(self) -> ReplayBrowser:
        from playwright.sync_api import sync_playwright

        self._playwright = sync_playwright().start()
        try:
            self._browser = self._playwright.chromium.launch(
                executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS
            )
        except Exception:
            self._playwright.stop()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self._browser.close()
        self._playwright.stop()

    @contextmanager
    def opened(self, page_file: Path, size: tuple[int, int] = (900, 700)) -> Iterator[Any]:
        """``(page, report)`` of ``page_file`` loaded until ``window.replay_ready``; the
        report collects console errors, page errors and request URLs while it is open."""
        page = self._browser.new_page(viewport={"width": size[0], "height": size[1]})
        try:
            report = PageReport(scene={})
            page.on(
                "console",
                lambda m: report.console_errors.append(m.text) if m.type == "error" else None,
            )
            page.on("pageerror", lambda e: report.page_errors.append(str(e)))
            page.on("request", lambda r: report.request_urls.append(r.url))
            page.goto(page_file.resolve().as_uri(), wait_until="load")
            page.wait_for_function("window.replay_ready === true", timeout=60_000)
            yield page, report
        finally:
            page.close()

    def probe(
        self,
        page_file: Path,
        *,
        paths: dict[str, str],
        seek_times: list[float],
        screenshot_time: float,
        screenshot: Path | None = None,
    ) -> PageReport:
        """Load ``page_file``, wait for the scene, seek the animation and read the scene back.

        ``paths`` holds the scene paths ``robot``, ``ee`` (node of the end-effector
        geometry), ``reference``, ``trace`` and ``target``; ``seek_times`` [s] are the
        animation times at which the end-effector node's position is read.
        """
        page = self._browser.new_page(viewport={"width": 900, "height": 700})
        try:
            report = PageReport(scene={})
            page.on(
                "console",
                lambda m: report.console_errors.append(m.text) if m.type == "error" else None,
            )
            page.on("pageerror", lambda e: report.page_errors.append(str(e)))
            page.on("request", lambda r: report.request_urls.append(r.url))
            page.goto(page_file.resolve().as_uri(), wait_until="load")
            page.wait_for_function("window.replay_ready === true", timeout=30_000)
            report.scene = page.evaluate(
                _SCENE_JS, {**paths, "times": seek_times, "screenshot_time": screenshot_time}
            )
            # let the viewer render the seeked frame before the picture is taken
            page.evaluate(
                "() => new Promise((done) => requestAnimationFrame(() => "
                "requestAnimationFrame(() => done(null))))"
            )
            if screenshot is not None:
                page.screenshot(path=str(screenshot))
            return report
        finally:
            page.close()
