"""Offline 3-D replays of a run: one standalone MeshCat HTML file per run.

Usage::

    import pinocchio as pin
    from reports.replay import write_replay

    model = pin.buildModelFromUrdf(urdf)
    visual_model = pin.buildGeomFromUrdf(
        model, urdf, pin.GeometryType.VISUAL, package_dirs=package_dirs
    )
    write_replay(
        "reports/out/ur5_cga.html", model, visual_model,
        times,                     # (T,) [s]
        q_trajectory,              # (T, model.nq) Pinocchio configurations
        reference_path=ref_xyz,    # (N, 3) [m] drawn as a line
        ee_trace=ee_xyz,           # (M, 3) [m] drawn as a line
        target=ref_xyz_at_times,   # (T, 3) [m] small sphere following the reference
        title="ur5 - CGA controller",
    )
    # a y-up biped whose pelvis root moves: root_placements (T, 4, 4), up_axis="y"

The page embeds the JavaScript viewer shipped inside the ``meshcat`` pip package and the
msgpack-encoded MeshCat commands (``set_object``, ``set_transform``, ``set_property``,
``set_animation``) that a MeshCat server would have sent; no server is started and the page
loads nothing from the network. Every visual geometry is sent as a plain triangle mesh (see
:mod:`reports.meshes`) under ``/meshcat/robot/<geometry name>``; the lines are
``/meshcat/reference`` and ``/meshcat/trace``, the marker ``/meshcat/target``. The page keeps
the viewer in the global JavaScript variable ``viewer``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.errors import InvalidInputError, NonFiniteError, ShapeError, UnknownNameError
from reports.meshes import TriangleMesh, decimate, triangle_mesh
from reports.replay_entities import entity_commands
from reports.replay_page import COMMANDS_ELEMENT_ID, ReplayScene, decode_commands, replay_html

__all__ = [
    "COMMANDS_ELEMENT_ID",
    "MAX_FPS",
    "MAX_TRIANGLES",
    "REFERENCE_PATH",
    "ROBOT_PATH",
    "TARGET_PATH",
    "TRACE_PATH",
    "ReplayScene",
    "decode_commands",
    "frame_indices",
    "geometry_placements",
    "node_names",
    "replay_html",
    "replay_scene",
    "write_replay",
]

ROBOT_PATH = "/meshcat/robot"
REFERENCE_PATH = "/meshcat/reference"
TRACE_PATH = "/meshcat/trace"
TARGET_PATH = "/meshcat/target"
#: Highest animation frame rate kept from the run [frames/s].
MAX_FPS = 30.0
#: Triangle budget for the whole robot; meshes are decimated beyond it.
MAX_TRIANGLES = 250_000

REFERENCE_COLOR = 0x2060E0
TRACE_COLOR = 0xE03020
TARGET_COLOR = 0x20B040

#: Rotations taking the scene's data frame to MeshCat's z-up world.
_UP_ROTATIONS = {
    "z": np.eye(3),
    "y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),  # y up -> z up
}


def write_replay(
    path: str | Path,
    model: Any,
    visual_model: Any,
    times: ArrayLike,
    q_trajectory: ArrayLike,
    *,
    root_placements: ArrayLike | None = None,
    reference_path: ArrayLike | None = None,
    ee_trace: ArrayLike | None = None,
    target: ArrayLike | None = None,
    entities: Sequence[Mapping[str, Any]] | None = None,
    up_axis: str = "z",
    title: str = "",
    fps: float = MAX_FPS,
    max_triangles: int = MAX_TRIANGLES,
) -> Path:
    """Write the standalone replay HTML of a run to ``path`` and return it.

    ``times (T,)`` [s] strictly increasing; ``q_trajectory (T, model.nq)``;
    ``root_placements (T, 4, 4)`` world placement of the model root per sample (identity if
    None); ``reference_path (N, 3)`` and ``ee_trace (M, 3)`` [m] polylines; ``target (T, 3)``
    [m] marker positions (defaults to ``reference_path`` when that has T rows);
    ``entities``: a task study's planes, spheres, lines, circles and points, drawn translucent
    (:mod:`reports.replay_entities`);
    ``up_axis`` "z" or "y" (the data's up direction, turned to MeshCat's z). The animation is
    subsampled to at most ``fps`` frames per second and lasts ``times[-1] - times[0]``.
    """
    scene = replay_scene(
        model,
        visual_model,
        times,
        q_trajectory,
        root_placements=root_placements,
        reference_path=reference_path,
        ee_trace=ee_trace,
        target=target,
        entities=entities,
        up_axis=up_axis,
        fps=fps,
        max_triangles=max_triangles,
    )
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(replay_html(scene, title), encoding="utf-8")
    return out


def replay_scene(
    model: Any,
    visual_model: Any,
    times: ArrayLike,
    q_trajectory: ArrayLike,
    *,
    root_placements: ArrayLike | None = None,
    reference_path: ArrayLike | None = None,
    ee_trace: ArrayLike | None = None,
    target: ArrayLike | None = None,
    entities: Sequence[Mapping[str, Any]] | None = None,
    up_axis: str = "z",
    fps: float = MAX_FPS,
    max_triangles: int = MAX_TRIANGLES,
) -> ReplayScene:
    """The MeshCat commands of a replay (see :func:`write_replay` for the arguments)."""
    import meshcat.geometry as mg

    t = _array("times", times, (None,))
    if t.shape[0] < 2 or not np.all(np.diff(t) > 0.0):
        raise InvalidInputError("times must hold at least 2 strictly increasing samples [s]")
    count = t.shape[0]
    q = _array("q_trajectory", q_trajectory, (count, model.nq))
    roots = (
        None
        if root_placements is None
        else _array("root_placements", root_placements, (count, 4, 4))
    )
    reference = (
        None if reference_path is None else _array("reference_path", reference_path, (None, 3))
    )
    trace = None if ee_trace is None else _array("ee_trace", ee_trace, (None, 3))
    if target is None and reference is not None and reference.shape[0] == count:
        target = reference
    marker = None if target is None else _array("target", target, (count, 3))
    if up_axis not in _UP_ROTATIONS:
        raise UnknownNameError("up axis", up_axis, list(_UP_ROTATIONS))
    if not fps > 0.0:
        raise InvalidInputError(f"fps must be positive, got {fps}")
    up = np.eye(4)
    up[:3, :3] = _UP_ROTATIONS[up_axis]

    kept = frame_indices(t, fps)
    frames = (t[kept] - t[0]) * fps  # MeshCat key times are in frames of the clip's fps
    placements = up @ geometry_placements(
        model, visual_model, q[kept], None if roots is None else roots[kept]
    )
    names = node_names(visual_model)
    meshes = _robot_meshes(visual_model, max_triangles)

    commands: list[dict[str, Any]] = []
    clips: dict[str, Any] = {}
    points = []
    for index, (name, mesh) in enumerate(zip(names, meshes, strict=True)):
        geometry_object = visual_model.geometryObjects[index]
        rgba = np.clip(np.asarray(geometry_object.meshColor, dtype=float), 0.0, 1.0)
        material = mg.MeshPhongMaterial(color=_hex_color(rgba[:3]), opacity=float(rgba[3]))
        node = f"{ROBOT_PATH}/{name}"
        geometry = mg.TriangularMeshGeometry(mesh.vertices, mesh.faces)
        commands.append(_set_object(node, mg.Mesh(geometry, material)))
        commands.append(_set_transform(node, placements[0, index]))
        clips[node] = _pose_clip(frames, placements[:, index], fps)
        points.append(_swept_box(mesh, placements[:, index]))

    for node, line, color in (
        (REFERENCE_PATH, reference, REFERENCE_COLOR),
        (TRACE_PATH, trace, TRACE_COLOR),
    ):
        if line is not None:
            world = line @ up[:3, :3].T
            geometry = mg.PointsGeometry(world.T.astype(np.float32))
            commands.append(_set_object(node, mg.Line(geometry, mg.LineBasicMaterial(color=color))))
            points.append(world)

    more = entity_commands(entities, up, t[kept] - t[0], _set_object, _set_transform,
                           _position_clip, frames, fps)  # fmt: skip
    commands += more[0]
    clips.update(more[1])
    points += more[2]
    bounds = np.vstack(points) if points else np.zeros((1, 3))
    low, high = bounds.min(axis=0), bounds.max(axis=0)
    extent = max(float(np.linalg.norm(high - low)), 0.1)
    if marker is not None:
        world = marker[kept] @ up[:3, :3].T
        sphere = mg.Mesh(mg.Sphere(0.012 * extent), mg.MeshPhongMaterial(color=TARGET_COLOR))
        commands.append(_set_object(TARGET_PATH, sphere))
        commands.append(_set_transform(TARGET_PATH, _translation(world[0])))
        clips[TARGET_PATH] = _position_clip(frames, world, fps)

    centre = 0.5 * (low + high)
    commands += _view_commands(centre, low[2], extent)
    commands.append(_set_animation(clips))
    return ReplayScene(commands, centre)


def frame_indices(times: NDArray[np.float64], fps: float) -> NDArray[np.int64]:
    """Indices of the samples kept so that frames are at least ``1/fps`` [s] apart.

    The first and the last sample are always kept, so the animation spans the whole run.
    ``times`` must be strictly increasing with at least 2 samples.
    """
    kept = [0]
    spacing = 1.0 / fps
    for i in range(1, times.shape[0] - 1):
        if times[i] - times[kept[-1]] >= spacing * (1.0 - 1e-9):
            kept.append(i)
    last = times.shape[0] - 1
    if len(kept) > 1 and times[last] - times[kept[-1]] < spacing * (1.0 - 1e-9):
        kept.pop()  # keep every gap at least 1/fps: the end replaces the closest frame
    kept.append(last)
    return np.asarray(kept, dtype=np.int64)


def geometry_placements(
    model: Any,
    visual_model: Any,
    q_frames: NDArray[np.float64],
    root_frames: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """World placement of every visual geometry at every configuration, ``(K, G, 4, 4)``."""
    import pinocchio as pin

    data = model.createData()
    visual_data = pin.GeometryData(visual_model)
    out = np.empty((q_frames.shape[0], visual_model.ngeoms, 4, 4))
    for k, q in enumerate(q_frames):
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, visual_model, visual_data)
        root = np.eye(4) if root_frames is None else root_frames[k]
        for g in range(visual_model.ngeoms):
            out[k, g] = root @ visual_data.oMg[g].homogeneous
    return out


def node_names(visual_model: Any) -> list[str]:
    """Scene-node names of the visual geometries: their names, '/' replaced, made unique."""
    names: list[str] = []
    for geometry_object in visual_model.geometryObjects:
        base = str(geometry_object.name).replace("/", "_") or "geometry"
        name, suffix = base, 1
        while name in names:
            name, suffix = f"{base}_{suffix}", suffix + 1
        names.append(name)
    return names


#: ``(id of the visual model, max_triangles)`` → (the model, its meshes): a study's replays
#: share their robot, whose meshes are read and decimated once per process.
_MESHES: dict[tuple[int, int], tuple[Any, list[TriangleMesh]]] = {}


def _robot_meshes(visual_model: Any, max_triangles: int) -> list[TriangleMesh]:
    key = (id(visual_model), max_triangles)
    cached = _MESHES.get(key)
    if cached is not None and cached[0] is visual_model:
        return cached[1]
    meshes = _decimated_meshes(visual_model, max_triangles)
    _MESHES[key] = (visual_model, meshes)  # holds the model: its id is never reused meanwhile
    return meshes


def _decimated_meshes(visual_model: Any, max_triangles: int) -> list[TriangleMesh]:
    meshes = [triangle_mesh(g) for g in visual_model.geometryObjects]
    total = sum(m.triangle_count for m in meshes)
    if total <= max_triangles:
        return meshes
    share = max_triangles / total
    return [decimate(m, int(m.triangle_count * share)) for m in meshes]


def _array(name: str, value: ArrayLike, shape: tuple[int | None, ...]) -> NDArray[np.float64]:
    array = np.asarray(value, dtype=float)
    if array.ndim != len(shape) or any(
        s is not None and s != a for s, a in zip(shape, array.shape, strict=False)
    ):
        expected = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise ShapeError(name, expected, tuple(array.shape))
    if not np.all(np.isfinite(array)):
        raise NonFiniteError(name, tuple(int(i) for i in np.argwhere(~np.isfinite(array))[0]))
    return array


def _swept_box(mesh: TriangleMesh, poses: NDArray[np.float64]) -> NDArray[np.float64]:
    """World corners of the mesh's local bounding box at every pose, ``(K * 8, 3)`` [m]."""
    low, high = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    corners = np.array([[(low, high)[(c >> a) & 1][a] for a in range(3)] for c in range(8)])
    world: NDArray[np.float64] = np.einsum("kij,cj->kci", poses[:, :3, :3], corners)
    return (world + poses[:, None, :3, 3]).reshape(-1, 3)


def _hex_color(rgb: NDArray[np.float64]) -> int:
    r, g, b = (round(float(255 * c)) for c in rgb)
    return (r << 16) | (g << 8) | b


def _translation(position: NDArray[np.float64]) -> NDArray[np.float64]:
    matrix = np.eye(4)
    matrix[:3, 3] = position
    return matrix


def _pose_clip(frames: NDArray[np.float64], poses: NDArray[np.float64], fps: float) -> Any:
    from meshcat.animation import AnimationClip, AnimationTrack

    keys = [float(f) for f in frames]
    tracks = {
        "position": AnimationTrack("position", "vector3", keys, poses[:, :3, 3].tolist()),
        "quaternion": AnimationTrack(
            "quaternion", "quaternion", list(keys), rotation_quaternions(poses[:, :3, :3]).tolist()
        ),
    }
    return AnimationClip(tracks=tracks, fps=fps)


def rotation_quaternions(rotations: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit quaternions ``(K, 4)`` as three.js orders them, (x, y, z, w) with w ≥ 0, of the
    rotation matrices ``(K, 3, 3)``: Shepperd's method, each from its largest diagonal
    combination (MeshCat's ``js_quaternion`` gives the same by an eigen-decomposition per
    matrix, ~100× slower; a replay converts ~10⁴)."""
    R = rotations
    trace = R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2]
    pivots = np.stack([trace, R[:, 0, 0], R[:, 1, 1], R[:, 2, 2]], axis=1).argmax(axis=1)
    out = np.empty((R.shape[0], 4))  # x, y, z, w
    for pivot in range(4):
        rows = pivots == pivot
        M = R[rows]
        if pivot == 0:
            w = 0.5 * np.sqrt(1.0 + trace[rows])
            f = 0.25 / w
            x, y, z = (
                (M[:, 2, 1] - M[:, 1, 2]) * f,
                (M[:, 0, 2] - M[:, 2, 0]) * f,
                (M[:, 1, 0] - M[:, 0, 1]) * f,
            )
        else:
            i = pivot - 1
            j, k = (i + 1) % 3, (i + 2) % 3
            big = 0.5 * np.sqrt(1.0 + M[:, i, i] - M[:, j, j] - M[:, k, k])
            f = 0.25 / big
            axis = np.empty((M.shape[0], 3))
            axis[:, i] = big
            axis[:, j] = (M[:, j, i] + M[:, i, j]) * f
            axis[:, k] = (M[:, k, i] + M[:, i, k]) * f
            w = (M[:, k, j] - M[:, j, k]) * f
            x, y, z = axis[:, 0], axis[:, 1], axis[:, 2]
        out[rows] = np.stack([x, y, z, w], axis=1)
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    out[out[:, 3] < 0.0] *= -1.0
    return out


def _position_clip(frames: NDArray[np.float64], positions: NDArray[np.float64], fps: float) -> Any:
    from meshcat.animation import AnimationClip, AnimationTrack

    values = [[float(x) for x in p] for p in positions]
    track = AnimationTrack("position", "vector3", [float(f) for f in frames], values)
    return AnimationClip(tracks={"position": track}, fps=fps)


def _view_commands(
    centre: NDArray[np.float64], ground: float, extent: float
) -> list[dict[str, Any]]:
    """Ground grid at height ``ground`` [m] and a camera looking at ``centre`` from afar."""
    from meshcat.commands import SetProperty

    grid = _set_transform("/Grid", _translation(np.array([0.0, 0.0, ground])))
    direction = np.array([0.8, 0.55, 0.35]) / np.linalg.norm([0.8, 0.55, 0.35])
    x, y, z = centre + 0.9 * extent * direction
    # the camera's parents ("rotated", then the scene) cancel: its position is in three.js
    # world coordinates, y up
    camera = SetProperty(
        "position",
        [float(x), float(z), float(-y)],
        _meshcat_path("/Cameras/default/rotated/<object>"),
    )
    return [grid, camera.lower()]


def _meshcat_path(node: str) -> Any:
    from meshcat.path import Path as MeshcatPath

    return MeshcatPath(tuple(part for part in node.split("/") if part))


def _set_object(node: str, obj: Any) -> dict[str, Any]:
    from meshcat.commands import SetObject

    lowered: dict[str, Any] = SetObject(obj, path=_meshcat_path(node)).lower()
    return lowered


def _set_transform(node: str, matrix: NDArray[np.float64]) -> dict[str, Any]:
    from meshcat.commands import SetTransform

    lowered: dict[str, Any] = SetTransform(matrix, _meshcat_path(node)).lower()
    lowered["matrix"] = [float(x) for x in lowered["matrix"]]
    return lowered


def _set_animation(clips: dict[str, Any]) -> dict[str, Any]:
    from meshcat.animation import Animation
    from meshcat.commands import SetAnimation

    animation = Animation(clips={_meshcat_path(node): clip for node, clip in clips.items()})
    lowered: dict[str, Any] = SetAnimation(animation, play=True, repetitions=1).lower()
    return lowered
