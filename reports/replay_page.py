"""The standalone HTML page of a replay: MeshCat's viewer bundle plus embedded commands.

:func:`replay_html` inlines ``meshcat/viewer/dist/main.min.js`` from the ``meshcat`` pip
package and the msgpack-encoded, base64-wrapped commands, which the page feeds to
``viewer.handle_command_bytearray`` synchronously on load (then sets
``window.replay_ready = true``). :func:`decode_commands` reads them back for tests.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import InvalidInputError

#: id of the ``<script type="application/json">`` element holding the base64 commands.
COMMANDS_ELEMENT_ID = "replay-commands"


class ReplayScene(NamedTuple):
    """Lowered MeshCat commands of a replay and the point [m] (MeshCat world) the camera orbits."""

    commands: list[dict[str, Any]]
    camera_target: NDArray[np.float64]


def replay_html(scene: ReplayScene, title: str = "") -> str:
    """Standalone HTML page: the meshcat viewer bundle plus the msgpack-encoded commands."""
    import meshcat

    bundle = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    script = bundle.read_text(encoding="utf-8")
    if "</script" in script.lower():
        raise InvalidInputError(f"{bundle} contains '</script' and cannot be inlined")
    encoded = [base64.b64encode(pack_command(c)).decode("ascii") for c in scene.commands]
    x, y, z = (float(c) for c in scene.camera_target)
    heading = html.escape(title)
    return _PAGE.format(
        title=heading or "MeshCat replay",
        heading=heading,
        bundle=script,
        element=COMMANDS_ELEMENT_ID,
        commands=json.dumps(encoded),
        target=json.dumps([x, z, -y]),  # three.js world: MeshCat's scene is turned -90 deg about x
    )


def pack_command(command: dict[str, Any]) -> bytes:
    """The msgpack bytes of one lowered MeshCat command, by the C packer of ``msgpack`` (the
    bytes MeshCat's own ``umsgpack`` writes, ~20× faster: a replay packs ~10⁵ objects)."""
    import msgpack
    import umsgpack

    def ext(value: Any) -> Any:
        if isinstance(value, umsgpack.Ext):
            return msgpack.ExtType(value.type, value.data)
        raise InvalidInputError(f"a MeshCat command holds a {type(value).__name__}")

    packed: bytes = msgpack.packb(command, default=ext, use_bin_type=True)
    return packed


def decode_commands(page: str) -> list[dict[str, Any]]:
    """The MeshCat commands embedded in a replay page (inverse of :func:`replay_html`)."""
    import umsgpack

    marker = f'<script id="{COMMANDS_ELEMENT_ID}" type="application/json">'
    start = page.find(marker)
    if start < 0:
        raise InvalidInputError(f"the page has no {COMMANDS_ELEMENT_ID!r} element")
    start += len(marker)
    encoded = json.loads(page[start : page.index("</script>", start)])
    return [umsgpack.unpackb(base64.b64decode(item)) for item in encoded]


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#replay-title {{ position: absolute; left: 12px; top: 8px; color: #fff;
  font: 16px sans-serif; text-shadow: 0 0 3px #000; pointer-events: none; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="replay-title">{heading}</div>
<script>
{bundle}
</script>
<script id="{element}" type="application/json">{commands}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var encoded = JSON.parse(document.getElementById("{element}").textContent);
  for (var i = 0; i < encoded.length; i++) {{
    var text = atob(encoded[i]);
    var bytes = new Uint8Array(text.length);
    for (var j = 0; j < text.length; j++) {{ bytes[j] = text.charCodeAt(j); }}
    viewer.handle_command_bytearray(bytes);
  }}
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
