"""Offline 3-D replays of a run: one standalone MeshCat HTML file per run.

Usage::

    import pinocchio as pin
    from cgactl.reports.replay import write_replay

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
from cgactl.reports.meshcat_commands import (
    hex_color,
    pose_clip,
    position_clip,
    set_animation,
    set_object,
    set_transform,
    translation,
    view_commands,
)
from cgactl.reports.meshes import TriangleMesh, decimate, triangle_mesh
from cgactl.reports.replay_entities import entity_commands
from cgactl.reports.replay_page import (
    COMMANDS_ELEMENT_ID,
    ReplayScene,
    decode_commands,
    replay_html,
)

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
UP_ROTATIONS = {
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

    t = checked_array("times", times, (None,))
    if t.shape[0] < 2 or not np.all(np.diff(t) > 0.0):
        raise InvalidInputError("times must hold at least 2 strictly increasing samples [s]")
    count = t.shape[0]
    q = checked_array("q_trajectory", q_trajectory, (count, model.nq))
    roots = (
        None
        if root_placements is None
        else checked_array("root_placements", root_placements, (count, 4, 4))
    )
    reference = (
        None
        if reference_path is None
        else checked_array("reference_path", reference_path, (None, 3))
    )
    trace = None if ee_trace is None else checked_array("ee_trace", ee_trace, (None, 3))
    if target is None and reference is not None and reference.shape[0] == count:
        target = reference
    marker = None if target is None else checked_array("target", target, (count, 3))
    if up_axis not in UP_ROTATIONS:
        raise UnknownNameError("up axis", up_axis, list(UP_ROTATIONS))
    if not fps > 0.0:
        raise InvalidInputError(f"fps must be positive, got {fps}")
    up = np.eye(4)
    up[:3, :3] = UP_ROTATIONS[up_axis]

    kept = frame_indices(t, fps)
    frames = (t[kept] - t[0]) * fps  # MeshCat key times are in frames of the clip's fps
    placements = up @ geometry_placements(
        model, visual_model, q[kept], None if roots is None else roots[kept]
    )
    names = node_names(visual_model)
    meshes = robot_meshes(visual_model, max_triangles)

    commands: list[dict[str, Any]] = []
    clips: dict[str, Any] = {}
    points = []
    for index, (name, mesh) in enumerate(zip(names, meshes, strict=True)):
        geometry_object = visual_model.geometryObjects[index]
        rgba = np.clip(np.asarray(geometry_object.meshColor, dtype=float), 0.0, 1.0)
        material = mg.MeshPhongMaterial(color=hex_color(rgba[:3]), opacity=float(rgba[3]))
        node = f"{ROBOT_PATH}/{name}"
        geometry = mg.TriangularMeshGeometry(mesh.vertices, mesh.faces)
        commands.append(set_object(node, mg.Mesh(geometry, material)))
        commands.append(set_transform(node, placements[0, index]))
        clips[node] = pose_clip(frames, placements[:, index], fps)
        points.append(swept_box(mesh, placements[:, index]))

    for node, line, color in (
        (REFERENCE_PATH, reference, REFERENCE_COLOR),
        (TRACE_PATH, trace, TRACE_COLOR),
    ):
        if line is not None:
            world = line @ up[:3, :3].T
            geometry = mg.PointsGeometry(world.T.astype(np.float32))
            commands.append(set_object(node, mg.Line(geometry, mg.LineBasicMaterial(color=color))))
            points.append(world)

    more = entity_commands(entities, up, t[kept] - t[0], set_object, set_transform,
                           position_clip, frames, fps)  # fmt: skip
    commands += more[0]
    clips.update(more[1])
    points += more[2]
    bounds = np.vstack(points) if points else np.zeros((1, 3))
    low, high = bounds.min(axis=0), bounds.max(axis=0)
    extent = max(float(np.linalg.norm(high - low)), 0.1)
    if marker is not None:
        world = marker[kept] @ up[:3, :3].T
        sphere = mg.Mesh(mg.Sphere(0.012 * extent), mg.MeshPhongMaterial(color=TARGET_COLOR))
        commands.append(set_object(TARGET_PATH, sphere))
        commands.append(set_transform(TARGET_PATH, translation(world[0])))
        clips[TARGET_PATH] = position_clip(frames, world, fps)

    centre = 0.5 * (low + high)
    commands += view_commands(centre, low[2], extent)
    commands.append(set_animation(clips))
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


def robot_meshes(visual_model: Any, max_triangles: int) -> list[TriangleMesh]:
    """The triangle mesh of every visual geometry, decimated to ``max_triangles`` in all
    (read once per process and model)."""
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


def checked_array(
    name: str, value: ArrayLike, shape: tuple[int | None, ...]
) -> NDArray[np.float64]:
    """``value`` as a finite float array of ``shape`` (None: any size), else ShapeError or
    NonFiniteError naming ``name``."""
    array = np.asarray(value, dtype=float)
    if array.ndim != len(shape) or any(
        s is not None and s != a for s, a in zip(shape, array.shape, strict=False)
    ):
        expected = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise ShapeError(name, expected, tuple(array.shape))
    if not np.all(np.isfinite(array)):
        raise NonFiniteError(name, tuple(int(i) for i in np.argwhere(~np.isfinite(array))[0]))
    return array


def swept_box(mesh: TriangleMesh, poses: NDArray[np.float64]) -> NDArray[np.float64]:
    """World corners of the mesh's local bounding box at every pose, ``(K * 8, 3)`` [m]."""
    low, high = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    corners = np.array([[(low, high)[(c >> a) & 1][a] for a in range(3)] for c in range(8)])
    world: NDArray[np.float64] = np.einsum("kij,cj->kci", poses[:, :3, :3], corners)
    return (world + poses[:, None, :3, 3]).reshape(-1, 3)
