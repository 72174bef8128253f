"""cgactl.reports.meshes on real robot meshes against the plain reference: one triangle at a time
from the BVH bindings, distinct rows by ``np.unique(axis=0)``; the results must be equal."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray
from replay_fixtures import load_fixed_base

from cgactl.reports.meshes import (
    TriangleMesh,
    bvh_faces,
    decimate,
    triangle_mesh,
    unique_rows,
    weld,
)


def loop_faces(bvh: Any) -> NDArray[np.int64]:
    """The triangles read one by one, corner by corner."""
    rows = [[t[0], t[1], t[2]] for t in (bvh.tri_indices(i) for i in range(bvh.num_tris))]
    return np.array(rows, dtype=np.int64).reshape(-1, 3)


def reference_reindex(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> TriangleMesh:
    distinct = (
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    )
    faces = faces[distinct]
    if faces.shape[0] > 0:
        _, keep = np.unique(np.sort(faces, axis=1), axis=0, return_index=True)
        faces = faces[np.sort(keep)]
    used, compact = np.unique(faces.reshape(-1), return_inverse=True)
    return TriangleMesh(vertices[used].astype(float), compact.reshape(-1, 3).astype(np.int64))


def reference_weld(mesh: TriangleMesh, tolerance: float = 1e-7) -> TriangleMesh:
    keys = np.round(mesh.vertices / tolerance).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    return reference_reindex(mesh.vertices[first], inverse.reshape(-1)[mesh.faces])


def reference_cluster(mesh: TriangleMesh, cell: float) -> TriangleMesh:
    keys = np.floor((mesh.vertices - mesh.vertices.min(axis=0)) / cell).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    count = int(inverse.max()) + 1
    sums = np.zeros((count, 3))
    np.add.at(sums, inverse, mesh.vertices)
    weights = np.bincount(inverse, minlength=count).astype(float)
    return reference_reindex(sums / weights[:, None], inverse[mesh.faces])


def assert_same(mesh: TriangleMesh, reference: TriangleMesh) -> None:
    np.testing.assert_array_equal(mesh.faces, reference.faces)
    np.testing.assert_allclose(mesh.vertices, reference.vertices, rtol=0.0, atol=1e-12)


@pytest.fixture(scope="module")
def bvh_geometries() -> list[Any]:
    _, visual = load_fixed_base("ur5")
    found = [g for g in visual.geometryObjects if hasattr(g.geometry, "tri_indices")]
    assert len(found) >= 5  # the ur5's links are mesh files
    return found


def test_bvh_faces_and_weld_equal_the_loop_on_the_ur5(bvh_geometries: list[Any]) -> None:
    for geometry_object in bvh_geometries:
        bvh = geometry_object.geometry
        np.testing.assert_array_equal(bvh_faces(bvh), loop_faces(bvh))
        soup = TriangleMesh(np.asarray(bvh.vertices(), dtype=float).reshape(-1, 3), loop_faces(bvh))
        reference = reference_weld(soup)
        assert reference.triangle_count > 100
        assert_same(triangle_mesh(geometry_object), reference)
        assert_same(weld(soup), reference)


def test_decimate_equals_the_np_unique_clustering(bvh_geometries: list[Any]) -> None:
    mesh = max((triangle_mesh(g) for g in bvh_geometries), key=lambda m: m.triangle_count)
    budget = mesh.triangle_count // 5
    small = decimate(mesh, budget)
    assert 0 < small.triangle_count <= budget
    # the same bisection over the cell size, every clustering by np.unique
    extent = float(np.ptp(mesh.vertices, axis=0).max())
    coarse, fine = extent, extent * 1e-6
    best = reference_cluster(mesh, coarse)
    for _ in range(30):
        cell = np.sqrt(coarse * fine)
        candidate = reference_cluster(mesh, cell)
        if candidate.triangle_count <= budget:
            coarse, best = cell, candidate
        else:
            fine = cell
        if coarse / fine < 1.05:
            break
    assert_same(small, best)


@pytest.mark.parametrize("shape", [(0, 3), (1, 3), (200, 3), (50, 2)])
def test_unique_rows_is_np_unique(shape: tuple[int, int]) -> None:
    rows = np.random.default_rng(7).integers(-3, 3, size=shape).astype(np.int64)
    _, first, inverse = np.unique(rows, axis=0, return_index=True, return_inverse=True)
    mine_first, mine_inverse = unique_rows(rows)
    np.testing.assert_array_equal(mine_first, first)
    np.testing.assert_array_equal(mine_inverse, inverse.reshape(-1))
