"""Triangle meshes of Pinocchio visual geometries, for the offline MeshCat replays.

Every visual geometry becomes a plain indexed triangle mesh (vertices in metres, in the
geometry's own frame; faces as vertex indices), whatever it was in the URDF: a mesh file
(read back from the coal/hpp-fcl BVH that Pinocchio loaded, mesh scale already applied) or a
primitive (box, cylinder, sphere, capsule, ellipsoid), which is triangulated here.

>>> mesh = triangle_mesh(geometry_object)          # doctest: +SKIP
>>> small = decimate(mesh, max_triangles=5000)      # doctest: +SKIP
"""

from __future__ import annotations

import itertools
import operator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import InvalidInputError

#: Segments around the axis of triangulated round primitives.
ROUND_SEGMENTS = 24


@dataclass(frozen=True)
class TriangleMesh:
    """Indexed triangle mesh: ``vertices (N, 3)`` [m] and ``faces (M, 3)`` vertex indices."""

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]

    @property
    def triangle_count(self) -> int:
        """Number of triangles."""
        return int(self.faces.shape[0])


def triangle_mesh(geometry_object: Any) -> TriangleMesh:
    """Triangle mesh of one ``pin.GeometryObject`` in its own frame [m].

    Raises InvalidInputError for geometry types that have no surface to draw (planes,
    height fields, octrees...).
    """
    geometry = geometry_object.geometry
    kind = type(geometry).__name__
    if hasattr(geometry, "tri_indices") and hasattr(geometry, "num_tris"):
        return _bvh_mesh(geometry)
    if kind == "Box":
        return box_mesh(np.asarray(geometry.halfSide, dtype=float))
    if kind == "Sphere":
        return ellipsoid_mesh(np.full(3, float(geometry.radius)))
    if kind == "Ellipsoid":
        return ellipsoid_mesh(np.asarray(geometry.radii, dtype=float))
    if kind == "Cylinder":
        return cylinder_mesh(float(geometry.radius), float(geometry.halfLength))
    if kind == "Capsule":
        return capsule_mesh(float(geometry.radius), float(geometry.halfLength))
    raise InvalidInputError(
        f"visual geometry {geometry_object.name!r} has type {kind}, which the replay cannot "
        "draw; use a mesh file or a box/cylinder/sphere/capsule/ellipsoid in the URDF"
    )


def _bvh_mesh(bvh: Any) -> TriangleMesh:
    vertices = np.asarray(bvh.vertices(), dtype=float).reshape(-1, 3)
    return weld(TriangleMesh(vertices, bvh_faces(bvh)))


def bvh_faces(bvh: Any) -> NDArray[np.int64]:
    """The triangles ``(M, 3)`` of a coal BVH model as vertex indices. The bindings hand out
    one triangle per call; the corners are read by C-level iteration into one flat array."""
    count = int(bvh.num_tris)
    corners = map(operator.itemgetter(0, 1, 2), map(bvh.tri_indices, range(count)))
    flat = np.fromiter(itertools.chain.from_iterable(corners), dtype=np.int64, count=3 * count)
    return flat.reshape(-1, 3)


def unique_rows(rows: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """``(first, inverse)`` of the distinct rows of an integer array ``(N, K)``, in
    lexicographic order: what ``np.unique(rows, axis=0, return_index=True,
    return_inverse=True)`` returns (first occurrences), by a stable lexsort instead of
    NumPy's sort of a structured view (~5× faster on a mesh)."""
    order = np.lexsort(rows.T[::-1])
    ordered = rows[order]
    new = np.ones(order.shape[0], dtype=bool)
    new[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    inverse = np.empty(order.shape[0], dtype=np.int64)
    inverse[order] = np.cumsum(new) - 1
    return order[new].astype(np.int64), inverse


def weld(mesh: TriangleMesh, tolerance: float = 1e-7) -> TriangleMesh:
    """Merge vertices closer than ``tolerance`` [m] and drop unused and degenerate faces."""
    keys = np.round(mesh.vertices / tolerance).astype(np.int64)
    first, inverse = unique_rows(keys)
    return _reindex(mesh.vertices[first], inverse[mesh.faces])


def decimate(mesh: TriangleMesh, max_triangles: int) -> TriangleMesh:
    """Vertex-clustering simplification to at most about ``max_triangles`` triangles.

    Vertices are snapped to a cubic grid whose cell is refined by bisection until the
    surviving triangle count fits; each cell keeps the mean of its vertices.
    """
    if mesh.triangle_count <= max_triangles:
        return mesh
    extent = float(np.ptp(mesh.vertices, axis=0).max())
    if extent <= 0.0 or max_triangles < 4:
        return _reindex(mesh.vertices, mesh.faces[: max(max_triangles, 0)])
    coarse, fine = extent, extent * 1e-6  # cell sizes: coarse fits surely, fine does not
    best = _cluster(mesh, coarse)
    for _ in range(30):
        cell = np.sqrt(coarse * fine)
        candidate = _cluster(mesh, cell)
        if candidate.triangle_count <= max_triangles:
            coarse, best = cell, candidate
        else:
            fine = cell
        if coarse / fine < 1.05:
            break
    return best


def _cluster(mesh: TriangleMesh, cell: float) -> TriangleMesh:
    keys = np.floor((mesh.vertices - mesh.vertices.min(axis=0)) / cell).astype(np.int64)
    _, inverse = unique_rows(keys)
    count = int(inverse.max()) + 1
    sums = np.zeros((count, 3))
    np.add.at(sums, inverse, mesh.vertices)
    weights = np.bincount(inverse, minlength=count).astype(float)
    return _reindex(sums / weights[:, None], inverse[mesh.faces])


def _reindex(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> TriangleMesh:
    """Drop faces with repeated corners, duplicate faces and unused vertices."""
    distinct = (
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    )
    faces = faces[distinct]
    if faces.shape[0] > 0:
        keep, _ = unique_rows(np.sort(faces, axis=1))
        faces = faces[np.sort(keep)]
    used, compact = np.unique(faces.reshape(-1), return_inverse=True)
    return TriangleMesh(vertices[used].astype(float), compact.reshape(-1, 3).astype(np.int64))


def box_mesh(half_side: NDArray[np.float64]) -> TriangleMesh:
    """Box centred at the origin with half extents ``half_side`` [m]; 24 vertices (flat faces)."""
    vertices: list[NDArray[np.float64]] = []
    faces: list[list[int]] = []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for sign in (1.0, -1.0):
            corners = np.zeros((4, 3))
            corners[:, axis] = sign
            corners[:, u] = [-1, 1, 1, -1]
            corners[:, v] = [-1, -1, 1, 1]
            base = sum(len(c) for c in vertices)
            vertices.append(corners * half_side)
            quad = [[0, 1, 2], [0, 2, 3]] if sign > 0 else [[0, 2, 1], [0, 3, 2]]
            faces.extend([[base + a, base + b, base + c] for a, b, c in quad])
    return TriangleMesh(np.vstack(vertices), np.asarray(faces, dtype=np.int64))


def _revolved(
    profile: NDArray[np.float64], bottom_z: float, top_z: float, segments: int
) -> TriangleMesh:
    """Surface of revolution about z of ``(radius, z)`` rows, closed by poles at the ends."""
    angles = 2.0 * np.pi * np.arange(segments) / segments
    rings = [
        np.column_stack([r * np.cos(angles), r * np.sin(angles), np.full(segments, z)])
        for r, z in profile
    ]
    vertices = np.vstack([*rings, [[0.0, 0.0, bottom_z], [0.0, 0.0, top_z]]])
    bottom, top = len(profile) * segments, len(profile) * segments + 1
    faces: list[list[int]] = []
    nxt = [(i + 1) % segments for i in range(segments)]
    for ring in range(len(profile) - 1):
        a, b = ring * segments, (ring + 1) * segments
        for i, j in zip(range(segments), nxt, strict=True):
            faces += [[a + i, a + j, b + j], [a + i, b + j, b + i]]
    last = (len(profile) - 1) * segments
    for i, j in zip(range(segments), nxt, strict=True):
        faces += [[bottom, j, i], [top, last + i, last + j]]
    return TriangleMesh(vertices, np.asarray(faces, dtype=np.int64))


def cylinder_mesh(
    radius: float, half_length: float, segments: int = ROUND_SEGMENTS
) -> TriangleMesh:
    """Closed cylinder along z, centred at the origin [m]."""
    profile = np.array([[radius, -half_length], [radius, half_length]])
    return _revolved(profile, -half_length, half_length, segments)


def ellipsoid_mesh(radii: NDArray[np.float64], segments: int = ROUND_SEGMENTS) -> TriangleMesh:
    """Ellipsoid with semi-axes ``radii`` [m] (a sphere when all equal)."""
    polar = np.linspace(-np.pi / 2, np.pi / 2, segments // 2 + 1)[1:-1]
    unit = _revolved(np.column_stack([np.cos(polar), np.sin(polar)]), -1.0, 1.0, segments)
    return TriangleMesh(unit.vertices * radii, unit.faces)


def capsule_mesh(radius: float, half_length: float, segments: int = ROUND_SEGMENTS) -> TriangleMesh:
    """Capsule along z: a cylinder of ``half_length`` [m] with hemispherical caps."""
    polar = np.linspace(0.0, np.pi / 2, segments // 4 + 1)[:-1]  # from the equator to the pole
    lower = np.column_stack([radius * np.cos(polar), -half_length - radius * np.sin(polar)])
    upper = np.column_stack([radius * np.cos(polar), half_length + radius * np.sin(polar)])
    profile = np.vstack([lower[::-1], upper])
    return _revolved(profile, -half_length - radius, half_length + radius, segments)
