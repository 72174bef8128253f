"""The standalone HTML page of a comparison replay: MeshCat's viewer bundle once, the scene's
msgpack commands, one float32 block of every method's poses, a legend and a time slider.

The bundle, the commands (each msgpack command after its little-endian uint32 length) and
the float32 block are each gzip-compressed and base64-encoded (a third of the plain page);
the browser inflates them with its ``DecompressionStream`` (no request: the page loads
nothing). On load the page runs the commands (the meshes once, under the hidden
``/meshcat/robot_meshes``), draws every mesh for each method as a ghost sharing the mesh's
geometry, tinted with the method's colour, then builds one MeshCat animation from the poses
and sets ``window.replay_ready = true``. The page keeps ``viewer`` and ``replay`` (the
methods' names, ``replay.show(name, bool)``, ``replay.solo(name)``, ``replay.all()``) as
globals. :func:`decode_scene` reads the embedded data back for tests.
"""

from __future__ import annotations

import base64
import gzip
import html
import json
import struct
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import InvalidInputError
from cgactl.reports.replay_page import pack_command

#: ids of the ``<script type="application/json">`` elements holding the embedded data
BUNDLE_ELEMENT_ID = "replay-bundle"
COMMANDS_ELEMENT_ID = "replay-commands"
TRACKS_ELEMENT_ID = "replay-tracks"
#: gzip level of the embedded data (9: the smallest files; ~1 s for a replay)
GZIP_LEVEL = 9
#: how the ghosts are drawn: share of the method's colour in the tint, and their opacity
TINT = 0.65
OPACITY = 0.6


class ComparisonScene(NamedTuple):
    """A comparison replay: lowered MeshCat commands, the camera target [m] (MeshCat world),
    the robot's geometry node names, the methods (name, colour, offsets of their times,
    positions ``(G, K, 3)`` and quaternions ``(G, K, 4)`` in ``data``), the other animation
    clips (path, three.js clip) and the float32 data block."""

    commands: list[dict[str, Any]]
    camera_target: NDArray[np.float64]
    geometries: list[str]
    methods: list[dict[str, Any]]
    clips: list[dict[str, Any]]
    data: NDArray[np.float32]


def comparison_html(scene: ComparisonScene, title: str = "") -> str:
    """The standalone page of ``scene`` (MeshCat's bundle inlined once)."""
    import meshcat

    bundle = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    script = bundle.read_text(encoding="utf-8")
    packed = b"".join(
        struct.pack("<I", len(command)) + command for command in map(pack_command, scene.commands)
    )
    tracks = {
        "geometries": scene.geometries,
        "methods": scene.methods,
        "clips": scene.clips,
        "data": _deflated(scene.data.astype("<f4").tobytes()),
        "tint": TINT,
        "opacity": OPACITY,
    }
    x, y, z = (float(c) for c in scene.camera_target)
    heading = html.escape(title)
    return _PAGE.format(
        title=heading or "MeshCat comparison replay",
        heading=heading,
        bundle_id=BUNDLE_ELEMENT_ID,
        bundle=json.dumps(_deflated(script.encode("utf-8"))),
        commands_id=COMMANDS_ELEMENT_ID,
        commands=json.dumps(_deflated(packed)),
        tracks_id=TRACKS_ELEMENT_ID,
        tracks=json.dumps(tracks).replace("</", "<\\/"),
        target=json.dumps([x, z, -y]),  # three.js world: MeshCat's scene is turned -90 deg about x
    )


def _deflated(data: bytes) -> str:
    """``data`` gzip-compressed (fixed timestamp: the same page for the same scene), base64."""
    return base64.b64encode(gzip.compress(data, GZIP_LEVEL, mtime=0)).decode("ascii")


def _inflated(text: str) -> bytes:
    return gzip.decompress(base64.b64decode(text))


def decode_scene(page: str) -> tuple[list[dict[str, Any]], dict[str, Any], NDArray[np.float32]]:
    """The commands, the tracks' JSON and the float32 block of a comparison page."""
    import umsgpack

    def element(name: str) -> Any:
        marker = f'<script id="{name}" type="application/json">'
        start = page.find(marker)
        if start < 0:
            raise InvalidInputError(f"the page has no {name!r} element")
        start += len(marker)
        return json.loads(page[start : page.index("</script>", start)])

    packed = _inflated(element(COMMANDS_ELEMENT_ID))
    commands, at = [], 0
    while at < len(packed):
        (size,) = struct.unpack_from("<I", packed, at)
        commands.append(umsgpack.unpackb(packed[at + 4 : at + 4 + size]))
        at += 4 + size
    tracks = element(TRACKS_ELEMENT_ID)
    data = np.frombuffer(_inflated(tracks["data"]), dtype="<f4")
    return commands, tracks, data


def decode_bundle(page: str) -> str:
    """The MeshCat bundle embedded in a comparison page (JavaScript text)."""
    marker = f'<script id="{BUNDLE_ELEMENT_ID}" type="application/json">'
    start = page.find(marker)
    if start < 0:
        raise InvalidInputError(f"the page has no {BUNDLE_ELEMENT_ID!r} element")
    start += len(marker)
    return _inflated(json.loads(page[start : page.index("</script>", start)])).decode("utf-8")


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; font: 14px sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#replay-title {{ position: absolute; left: 12px; top: 8px; color: #fff; font-size: 16px;
  text-shadow: 0 0 3px #000; pointer-events: none; }}
#replay-legend {{ position: absolute; left: 12px; top: 36px; background: rgba(255,255,255,0.85);
  border-radius: 4px; padding: 6px 8px; }}
#replay-legend .method {{ display: flex; align-items: center; gap: 6px; margin: 2px 0; }}
#replay-legend .swatch {{ width: 14px; height: 14px; border-radius: 2px; display: inline-block; }}
#replay-legend button {{ font-size: 11px; padding: 0 4px; }}
#replay-timeline {{ position: absolute; left: 12px; right: 12px; bottom: 10px; display: flex;
  align-items: center; gap: 8px; background: rgba(255,255,255,0.85); border-radius: 4px;
  padding: 4px 8px; }}
#replay-time {{ flex: 1; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="replay-title">{heading}</div>
<div id="replay-legend"></div>
<div id="replay-timeline"><button id="replay-play" type="button">pause</button>
<input id="replay-time" type="range" min="0" max="1" step="any" value="0">
<span id="replay-clock">0.00 s</span></div>
<script id="{bundle_id}" type="application/json">{bundle}</script>
<script id="{commands_id}" type="application/json">{commands}</script>
<script id="{tracks_id}" type="application/json">{tracks}</script>
<script>
var viewer = null;
var replay = {{}};
(async function () {{
  async function inflate(b64) {{
    var text = atob(b64);
    var packed = new Uint8Array(text.length);
    for (var j = 0; j < text.length; j++) {{ packed[j] = text.charCodeAt(j); }}
    var stream = new Blob([packed]).stream().pipeThrough(new DecompressionStream("gzip"));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }}
  function embedded(id) {{ return JSON.parse(document.getElementById(id).textContent); }}
  var code = document.createElement("script");
  code.textContent = new TextDecoder().decode(await inflate(embedded("{bundle_id}")));
  document.head.appendChild(code);  // defines MeshCat (run at once, no request)
  viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  var packed = await inflate(embedded("{commands_id}"));
  var view = new DataView(packed.buffer);
  for (var at = 0; at < packed.length; ) {{
    var size = view.getUint32(at, true);
    viewer.handle_command_bytearray(packed.slice(at + 4, at + 4 + size));
    at += 4 + size;
  }}
  var tracks = embedded("{tracks_id}");
  var data = new Float32Array((await inflate(tracks.data)).buffer);
  var animations = [];
  tracks.methods.forEach(function (m) {{
    var K = m.count;
    var times = data.slice(m.times, m.times + K);
    tracks.geometries.forEach(function (g, gi) {{
      var template = viewer.scene_tree.find(["meshcat", "robot_meshes", g, "<object>"]).object;
      var ghost = template.clone();  // shares the template's geometry
      ghost.material = template.material.clone();
      ghost.material.color.lerp(ghost.material.color.clone().set(m.colour), tracks.tint);
      ghost.material.transparent = true;
      ghost.material.opacity = tracks.opacity * template.material.opacity;
      ghost.material.side = 0;  // THREE.FrontSide: no inner faces through the ghost
      var path = ["meshcat", "methods", m.name, "robot", g];
      viewer.set_object(path, ghost);
      var p = m.positions + gi * K * 3, q = m.quaternions + gi * K * 4;
      animations.push({{path: path, clip: {{fps: 1, name: "default", tracks: [
        {{name: ".position", type: "vector3", times: times.slice(),
          values: data.slice(p, p + K * 3)}},
        {{name: ".quaternion", type: "quaternion", times: times.slice(),
          values: data.slice(q, q + K * 4)}}]}}}});
    }});
  }});
  viewer.set_property(["meshcat", "robot_meshes"], "visible", false);
  tracks.clips.forEach(function (c) {{
    animations.push({{path: c.path.split("/").filter(function (s) {{ return s.length > 0; }}),
                      clip: c.clip}});
  }});
  viewer.set_animation(animations, {{play: true, repetitions: 1}});
  var animator = viewer.animator;

  replay.methods = tracks.methods.map(function (m) {{ return m.name; }});
  var boxes = {{}};
  replay.show = function (name, visible) {{
    viewer.set_property(["meshcat", "methods", name], "visible", visible);
    boxes[name].checked = visible;
    viewer.set_dirty();
  }};
  replay.solo = function (name) {{
    replay.methods.forEach(function (n) {{ replay.show(n, n === name); }});
  }};
  replay.all = function () {{ replay.methods.forEach(function (n) {{ replay.show(n, true); }}); }};
  var legend = document.getElementById("replay-legend");
  tracks.methods.forEach(function (m) {{
    var row = document.createElement("div");
    row.className = "method";
    var box = document.createElement("input");
    box.type = "checkbox"; box.checked = true; box.id = "show-" + m.name;
    box.addEventListener("change", function () {{ replay.show(m.name, box.checked); }});
    boxes[m.name] = box;
    var swatch = document.createElement("span");
    swatch.className = "swatch"; swatch.style.background = m.colour;
    var label = document.createElement("label");
    label.htmlFor = box.id; label.textContent = m.name;
    var solo = document.createElement("button");
    solo.type = "button"; solo.textContent = "solo"; solo.id = "solo-" + m.name;
    solo.addEventListener("click", function () {{ replay.solo(m.name); }});
    row.append(box, swatch, label, solo);
    legend.append(row);
  }});
  var all = document.createElement("button");
  all.type = "button"; all.textContent = "show all"; all.id = "show-all";
  all.addEventListener("click", replay.all);
  legend.append(all);

  var slider = document.getElementById("replay-time");
  var clock = document.getElementById("replay-clock");
  var play = document.getElementById("replay-play");
  slider.max = String(animator.duration);
  slider.addEventListener("input", function () {{
    animator.pause();
    play.textContent = "play";
    var t = parseFloat(slider.value);
    animator.seek(t);
    animator.display_progress(t);
    clock.textContent = t.toFixed(2) + " s";
  }});
  play.addEventListener("click", function () {{
    if (animator.playing) {{ animator.pause(); play.textContent = "play"; return; }}
    if (animator.time >= animator.duration) {{ animator.reset(); }}
    animator.play();
    play.textContent = "pause";
  }});
  (function follow() {{
    if (animator.playing) {{
      slider.value = String(animator.time);
      clock.textContent = animator.time.toFixed(2) + " s";
    }}
    requestAnimationFrame(follow);
  }})();

  var target = {target};
  viewer.controls.target.set(target[0], target[1], target[2]);
  viewer.controls.update();
  viewer.set_dirty();
  window.replay_ready = true;
}})();
</script>
</body>
</html>
"""
