"""reports.meshes: triangulated primitives against closed-form geometry, welding, decimation."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl.errors import InvalidInputError
from cgactl.reports.meshes import (
    TriangleMesh,
    box_mesh,
    capsule_mesh,
    cylinder_mesh,
    decimate,
    ellipsoid_mesh,
    triangle_mesh,
    weld,
)


def signed_volume(mesh: TriangleMesh) -> float:
    """Divergence theorem: positive for a closed surface with outward-facing triangles."""
    a, b, c = (mesh.vertices[mesh.faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def is_closed_manifold(mesh: TriangleMesh) -> bool:
    """Every directed edge appears once and its reverse once."""
    f = mesh.faces
    edges = np.vstack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    directed = {tuple(e) for e in edges.tolist()}
    return len(directed) == len(edges) and all((b, a) in directed for a, b in directed)


def test_box_volume_and_area_are_exact() -> None:
    half = np.array([0.1, 0.2, 0.3])
    mesh = box_mesh(half)
    assert signed_volume(mesh) == pytest.approx(8 * 0.1 * 0.2 * 0.3, abs=1e-15)
    a, b, c = (mesh.vertices[mesh.faces[:, i]] for i in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    assert area == pytest.approx(8 * (0.02 + 0.06 + 0.03), abs=1e-15)
    assert is_closed_manifold(weld(mesh))


@pytest.mark.parametrize("segments", [6, 24])
def test_cylinder_is_a_closed_regular_prism(segments: int) -> None:
    radius, half_length = 0.05, 0.2
    mesh = cylinder_mesh(radius, half_length, segments)
    prism = 0.5 * segments * radius**2 * np.sin(2 * np.pi / segments) * 2 * half_length
    assert signed_volume(mesh) == pytest.approx(prism, rel=1e-13)
    assert is_closed_manifold(mesh)
    np.testing.assert_allclose(mesh.vertices[:, 2].min(), -half_length, atol=1e-15)


def test_sphere_and_ellipsoid_vertices_lie_on_the_surface() -> None:
    sphere = ellipsoid_mesh(np.full(3, 0.07))
    np.testing.assert_allclose(np.linalg.norm(sphere.vertices, axis=1), 0.07, rtol=1e-14)
    volume = signed_volume(sphere)
    assert 0.95 * 4 / 3 * np.pi * 0.07**3 < volume < 4 / 3 * np.pi * 0.07**3
    assert is_closed_manifold(sphere)
    radii = np.array([0.1, 0.2, 0.3])
    ellipsoid = ellipsoid_mesh(radii)
    np.testing.assert_allclose(np.sum((ellipsoid.vertices / radii) ** 2, axis=1), 1.0, rtol=1e-14)


def test_capsule_vertices_are_one_radius_from_the_axis_segment() -> None:
    radius, half_length = 0.04, 0.1
    mesh = capsule_mesh(radius, half_length)
    z = np.clip(mesh.vertices[:, 2], -half_length, half_length)
    nearest = np.column_stack([0 * z, 0 * z, z])
    np.testing.assert_allclose(np.linalg.norm(mesh.vertices - nearest, axis=1), radius, rtol=1e-13)
    assert signed_volume(mesh) > 0 and is_closed_manifold(mesh)


def test_weld_merges_a_triangle_soup() -> None:
    closed = box_mesh(np.array([1.0, 1.0, 1.0]))
    soup = TriangleMesh(closed.vertices[closed.faces].reshape(-1, 3), np.arange(36).reshape(-1, 3))
    welded = weld(soup)
    assert len(welded.vertices) == 8 and welded.triangle_count == 12
    assert signed_volume(welded) == pytest.approx(8.0, abs=1e-12)


def test_decimate_meets_the_budget_and_keeps_the_shape() -> None:
    sphere = ellipsoid_mesh(np.full(3, 1.0), segments=96)
    assert decimate(sphere, sphere.triangle_count) is sphere
    small = decimate(sphere, 500)
    assert 100 < small.triangle_count <= 500
    np.testing.assert_allclose(small.vertices.min(0), -1.0, atol=0.2)
    np.testing.assert_allclose(small.vertices.max(0), 1.0, atol=0.2)
    assert signed_volume(small) == pytest.approx(4 / 3 * np.pi, rel=0.15)


def test_triangle_mesh_of_geometry_objects() -> None:
    import coal
    import pinocchio as pin

    box = pin.GeometryObject("box", 0, pin.SE3.Identity(), coal.Box(0.2, 0.4, 0.6))
    mesh = triangle_mesh(box)
    np.testing.assert_allclose(mesh.vertices.max(0), [0.1, 0.2, 0.3], atol=1e-15)
    cylinder = pin.GeometryObject("c", 0, pin.SE3.Identity(), coal.Cylinder(0.1, 0.5))
    np.testing.assert_allclose(triangle_mesh(cylinder).vertices[:, 2].max(), 0.25, atol=1e-15)
    plane = pin.GeometryObject("plane", 0, pin.SE3.Identity(), coal.Halfspace(0, 0, 1, 0))
    with pytest.raises(InvalidInputError, match="plane"):
        triangle_mesh(plane)
