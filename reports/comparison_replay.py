"""One offline 3-D replay comparing every method of a study: a single MeshCat HTML file.

Usage::

    from cgactl.reports.comparison_replay import MethodTrack, write_comparison

    write_comparison(
        "out/paper_arm_circle/replay_comparison.html", model, visual_model,
        [MethodTrack("cga", 0x1F77B4, times, q, trace=tool_xyz), ...],
        reference_path=ref_xyz, target_times=times, target=ref_xyz_at_times,
        entities=tasks, up_axis="z", title="Paper arm circle",
    )

Every method's robot stands at the same base as a translucent ghost tinted with the method's
colour in the figures (overlaid rather than side by side: the methods follow one reference,
so where they agree the ghosts coincide and where they part the difference is seen against
the same target, trace and obstacles; offset robots would each need their own copy of the
reference and the task entities). Each visual mesh is sent once, under :data:`MESHES_PATH`
(hidden), and the page draws it for every method with a shared geometry
(``/meshcat/methods/<method>/robot/<geometry>``); each method's tool trace is
``/meshcat/methods/<method>/trace``. The poses are stored as float32 at the kept frames
(at most ``fps`` per second, :func:`reports.replay.frame_indices`) in one binary block and
turned into a single MeshCat animation, one timeline for all methods. The mesh vertices are
rounded to a grid of :data:`VERTEX_GRID` (0.12 mm: well under a pixel at the replay's view),
so are the poses' positions, and their quaternions to :data:`QUATERNION_GRID`; the zeroed low
bits make the gzip-compressed meshes a third and the poses half smaller. The page has a
legend with a show checkbox and a solo button per method and a time slider
(:mod:`reports.comparison_page`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.errors import InvalidInputError, UnknownNameError
from cgactl.reports.comparison_page import ComparisonScene, comparison_html
from cgactl.reports.meshcat_commands import (
    hex_color,
    rotation_quaternions,
    set_object,
    set_transform,
    translation,
    view_commands,
)
from cgactl.reports.replay import (
    MAX_FPS,
    MAX_TRIANGLES,
    REFERENCE_COLOR,
    REFERENCE_PATH,
    TARGET_COLOR,
    TARGET_PATH,
    UP_ROTATIONS,
    checked_array,
    frame_indices,
    geometry_placements,
    node_names,
    robot_meshes,
    swept_box,
)
from cgactl.reports.replay_entities import entity_commands

MESHES_PATH = "/meshcat/robot_meshes"
METHODS_PATH = "/meshcat/methods"
#: Grid [m] the mesh vertices and the poses' positions are rounded to (a power of two: exact
#: in float32).
VERTEX_GRID = 2.0**-13
#: Grid the poses' unit quaternions are rounded to (a rotation off by ~3e-5 rad at most).
QUATERNION_GRID = 2.0**-15


def quantised(values: ArrayLike, grid: float = VERTEX_GRID) -> NDArray[np.float64]:
    """``values`` rounded to the nearest multiple of ``grid`` (:data:`VERTEX_GRID` [m])."""
    steps: NDArray[np.float64] = np.round(np.asarray(values, dtype=float) / grid)
    return steps * grid


@dataclass(frozen=True)
class MethodTrack:
    """One method's run: ``times (T,)`` [s] strictly increasing, ``q (T, nq)`` Pinocchio
    configurations, ``roots (T, 4, 4)`` the model root's world placement (None: identity),
    ``trace (M, 3)`` [m] the tool's path; ``colour`` 0xRRGGBB as in the figures."""

    name: str
    colour: int
    times: ArrayLike
    q: ArrayLike
    roots: ArrayLike | None = None
    trace: ArrayLike | None = None


def write_comparison(
    path: str | Path,
    model: Any,
    visual_model: Any,
    methods: Sequence[MethodTrack],
    *,
    reference_path: ArrayLike | None = None,
    target_times: ArrayLike | None = None,
    target: ArrayLike | None = None,
    entities: Sequence[Mapping[str, Any]] | None = None,
    up_axis: str = "z",
    title: str = "",
    fps: float = MAX_FPS,
    max_triangles: int = MAX_TRIANGLES,
) -> Path:
    """Write the comparison replay of ``methods`` to ``path`` and return it.

    ``reference_path (N, 3)`` [m] is drawn as a line; ``target (K, 3)`` [m] at
    ``target_times (K,)`` [s] is a marker following the reference; ``entities`` are the task
    study's planes, spheres… (:mod:`reports.replay_entities`); ``up_axis`` "z" or "y".
    """
    scene = comparison_scene(
        model, visual_model, methods, reference_path=reference_path,
        target_times=target_times, target=target, entities=entities, up_axis=up_axis, fps=fps,
        max_triangles=max_triangles,
    )  # fmt: skip
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(comparison_html(scene, title), encoding="utf-8")
    return out


def comparison_scene(
    model: Any,
    visual_model: Any,
    methods: Sequence[MethodTrack],
    *,
    reference_path: ArrayLike | None = None,
    target_times: ArrayLike | None = None,
    target: ArrayLike | None = None,
    entities: Sequence[Mapping[str, Any]] | None = None,
    up_axis: str = "z",
    fps: float = MAX_FPS,
    max_triangles: int = MAX_TRIANGLES,
) -> ComparisonScene:
    """The commands, tracks and legend of a comparison replay (see :func:`write_comparison`)."""
    import meshcat.geometry as mg

    if not methods:
        raise InvalidInputError("a comparison replay needs at least one method")
    if len({m.name for m in methods}) != len(methods):
        raise InvalidInputError(f"method names repeat: {[m.name for m in methods]}")
    if up_axis not in UP_ROTATIONS:
        raise UnknownNameError("up axis", up_axis, list(UP_ROTATIONS))
    if not fps > 0.0:
        raise InvalidInputError(f"fps must be positive, got {fps}")
    up = np.eye(4)
    up[:3, :3] = UP_ROTATIONS[up_axis]
    names = node_names(visual_model)
    meshes = robot_meshes(visual_model, max_triangles)

    commands: list[dict[str, Any]] = []
    for name, mesh, geometry_object in zip(names, meshes, visual_model.geometryObjects,
                                           strict=True):  # fmt: skip
        rgba = np.clip(np.asarray(geometry_object.meshColor, dtype=float), 0.0, 1.0)
        material = mg.MeshPhongMaterial(color=hex_color(rgba[:3]), opacity=float(rgba[3]))
        geometry = mg.TriangularMeshGeometry(quantised(mesh.vertices), mesh.faces)
        commands.append(set_object(f"{MESHES_PATH}/{name}", mg.Mesh(geometry, material)))

    blocks: list[NDArray[np.float32]] = []
    offset = 0

    def block(values: NDArray[np.float64]) -> int:
        nonlocal offset
        start = offset
        flat = np.ascontiguousarray(values, dtype=np.float32).ravel()
        blocks.append(flat)
        offset += flat.size
        return start

    legend: list[dict[str, Any]] = []
    points: list[NDArray[np.float64]] = []
    for method in methods:
        t = checked_array(f"{method.name}: times", method.times, (None,))
        if t.shape[0] < 2 or not np.all(np.diff(t) > 0.0):
            raise InvalidInputError(f"{method.name}: times must hold 2 or more increasing samples")
    start_time = min(float(np.asarray(m.times, dtype=float)[0]) for m in methods)
    for method in methods:
        t = np.asarray(method.times, dtype=float)
        q = checked_array(f"{method.name}: q", method.q, (t.shape[0], model.nq))
        roots = (
            None
            if method.roots is None
            else checked_array(f"{method.name}: roots", method.roots, (t.shape[0], 4, 4))
        )
        kept = frame_indices(t, fps)
        placements = up @ geometry_placements(
            model, visual_model, q[kept], None if roots is None else roots[kept]
        )  # (K, G, 4, 4)
        for index, mesh in enumerate(meshes):
            points.append(swept_box(mesh, placements[:, index]))
        positions = np.transpose(placements[:, :, :3, 3], (1, 0, 2))  # (G, K, 3)
        count, geometries = placements.shape[0], placements.shape[1]
        quaternions = rotation_quaternions(placements[:, :, :3, :3].reshape(-1, 3, 3))
        quaternions = np.transpose(quaternions.reshape(count, geometries, 4), (1, 0, 2))
        entry: dict[str, Any] = {
            "name": method.name,
            "colour": f"#{method.colour:06x}",
            "count": int(count),
            "times": block(t[kept] - start_time),
            "positions": block(quantised(positions)),
            "quaternions": block(quantised(quaternions, QUATERNION_GRID)),
        }
        legend.append(entry)
        if method.trace is not None:
            trace = checked_array(f"{method.name}: trace", method.trace, (None, 3))
            world = trace @ up[:3, :3].T
            line = mg.Line(mg.PointsGeometry(world.T.astype(np.float32)),
                           mg.LineBasicMaterial(color=method.colour, linewidth=2))  # fmt: skip
            commands.append(set_object(f"{METHODS_PATH}/{method.name}/trace", line))
            points.append(world)

    extra: list[dict[str, Any]] = []
    if reference_path is not None:
        world = checked_array("reference_path", reference_path, (None, 3)) @ up[:3, :3].T
        line = mg.Line(mg.PointsGeometry(world.T.astype(np.float32)),
                       mg.LineBasicMaterial(color=REFERENCE_COLOR))  # fmt: skip
        commands.append(set_object(REFERENCE_PATH, line))
        points.append(world)
    t0 = np.asarray(methods[0].times, dtype=float)  # the entities move on the first's frames
    frame_times = t0[frame_indices(t0, fps)] - start_time
    more = entity_commands(entities, up, frame_times, set_object, set_transform,
                           _json_clip, frame_times, 1.0)  # fmt: skip
    commands += more[0]
    extra += [{"path": node, "clip": clip} for node, clip in more[1].items()]
    points += more[2]
    bounds = np.vstack(points) if points else np.zeros((1, 3))
    low, high = bounds.min(axis=0), bounds.max(axis=0)
    extent = max(float(np.linalg.norm(high - low)), 0.1)
    if target is not None:
        if target_times is None:
            raise InvalidInputError("target needs target_times [s]")
        times = checked_array("target_times", target_times, (None,))
        marker = checked_array("target", target, (times.shape[0], 3)) @ up[:3, :3].T
        sphere = mg.Mesh(mg.Sphere(0.012 * extent), mg.MeshPhongMaterial(color=TARGET_COLOR))
        commands.append(set_object(TARGET_PATH, sphere))
        commands.append(set_transform(TARGET_PATH, translation(marker[0])))
        extra.append({"path": TARGET_PATH, "clip": _json_clip(times - start_time, marker, 1.0)})
    centre = 0.5 * (low + high)
    commands += view_commands(centre, low[2], extent)
    data = np.concatenate(blocks) if blocks else np.zeros(0, dtype=np.float32)
    return ComparisonScene(commands, centre, names, legend, extra, data)


def _json_clip(times: NDArray[np.float64], positions: NDArray[np.float64], fps: float) -> Any:
    """A position clip as three.js reads it: ``times`` [s] (at ``fps`` = 1) and flat values."""
    del fps  # the times are in seconds
    return {
        "fps": 1.0,
        "name": "default",
        "tracks": [{
            "name": ".position",
            "type": "vector3",
            "times": [round(float(x), 6) for x in times],
            "values": [round(float(x), 6) for x in np.asarray(positions).ravel()],
        }],
    }  # fmt: skip
