"""The MeshCat commands a replay page embeds (``set_object``, ``set_transform``,
``set_property``, ``set_animation``), lowered to the dicts a MeshCat server would send, and the
animation clips of poses [m] and positions [m] at the kept frames."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray


def hex_color(rgb: NDArray[np.float64]) -> int:
    """The 0xRRGGBB integer of an RGB colour in [0, 1]³."""
    r, g, b = (round(float(255 * c)) for c in rgb)
    return (r << 16) | (g << 8) | b


def translation(position: NDArray[np.float64]) -> NDArray[np.float64]:
    """The 4×4 transform translating by ``position`` [m]."""
    matrix = np.eye(4)
    matrix[:3, 3] = position
    return matrix


def pose_clip(frames: NDArray[np.float64], poses: NDArray[np.float64], fps: float) -> Any:
    """An animation clip of the 4×4 ``poses`` [m] at ``frames`` (frame numbers at ``fps``)."""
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


def position_clip(frames: NDArray[np.float64], positions: NDArray[np.float64], fps: float) -> Any:
    """An animation clip of the ``positions`` (K, 3) [m] at ``frames`` (at ``fps``)."""
    from meshcat.animation import AnimationClip, AnimationTrack

    values = [[float(x) for x in p] for p in positions]
    track = AnimationTrack("position", "vector3", [float(f) for f in frames], values)
    return AnimationClip(tracks={"position": track}, fps=fps)


def view_commands(
    centre: NDArray[np.float64], ground: float, extent: float
) -> list[dict[str, Any]]:
    """Ground grid at height ``ground`` [m] and a camera looking at ``centre`` from afar."""
    from meshcat.commands import SetProperty

    grid = set_transform("/Grid", translation(np.array([0.0, 0.0, ground])))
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


def set_object(node: str, obj: Any) -> dict[str, Any]:
    """The lowered ``set_object`` command of a MeshCat object at ``node``."""
    from meshcat.commands import SetObject

    lowered: dict[str, Any] = SetObject(obj, path=_meshcat_path(node)).lower()
    return lowered


def set_transform(node: str, matrix: NDArray[np.float64]) -> dict[str, Any]:
    """The lowered ``set_transform`` command of a 4×4 transform [m] at ``node``."""
    from meshcat.commands import SetTransform

    lowered: dict[str, Any] = SetTransform(matrix, _meshcat_path(node)).lower()
    lowered["matrix"] = [float(x) for x in lowered["matrix"]]
    return lowered


def set_animation(clips: dict[str, Any]) -> dict[str, Any]:
    """The lowered ``set_animation`` command playing ``clips`` (node → clip) once."""
    from meshcat.animation import Animation
    from meshcat.commands import SetAnimation

    animation = Animation(clips={_meshcat_path(node): clip for node, clip in clips.items()})
    lowered: dict[str, Any] = SetAnimation(animation, play=True, repetitions=1).lower()
    return lowered
