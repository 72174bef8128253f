"""Circles (eq. 12 and s1∧s2) against the closed-form circumcircle and sphere intersection."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import up
from cgactl.entities import (
    circle_center_radius_normal,
    circle_from_spheres,
    circle_through,
    ipns_to_opns,
    lies_on,
    line,
    plane,
    sphere,
)
from cgactl.errors import DegenerateGeometryError, InvalidInputError


def circumcircle(p: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """Centre in the plane of p equidistant from the three points (3×3 linear solve)."""
    n = np.cross(p[1] - p[0], p[2] - p[0])
    A = np.array([2 * (p[1] - p[0]), 2 * (p[2] - p[0]), n])
    b = np.array([p[1] @ p[1] - p[0] @ p[0], p[2] @ p[2] - p[0] @ p[0], n @ p[0]])
    c = np.linalg.solve(A, b)
    return c, float(np.linalg.norm(p[0] - c)), n / np.linalg.norm(n)


def test_circle_through_three_points() -> None:
    rng = np.random.default_rng(5)
    for _ in range(20):
        p = rng.normal(size=(3, 3)) * rng.uniform(0.2, 5.0)
        c_ref, r_ref, n_ref = circumcircle(p)
        z = circle_through(*p)
        assert z.grades() == (2,)
        c, r, n = circle_center_radius_normal(z)
        tol = 1e-9 * max(1.0, r_ref)
        assert np.allclose(c, c_ref, atol=tol, rtol=0) and r == pytest.approx(r_ref, abs=tol)
        assert np.allclose(n, n_ref, atol=1e-9)  # along (x2 - x1)×(x3 - x1)
        # OPNS x1∧x2∧x3 (eq. 12) gives the same
        c2, r2, n2 = circle_center_radius_normal(up(p[0]) ^ up(p[1]) ^ up(p[2]))
        assert np.allclose(c2, c_ref, atol=tol) and np.allclose(n2, n_ref, atol=1e-9)
        assert r2 == pytest.approx(r_ref, abs=tol)
        assert all(lies_on(q, z, atol=tol) for q in p)
        assert np.allclose(circle_center_radius_normal(ipns_to_opns(z))[0], c_ref, atol=tol)


def test_circle_from_two_spheres_matches_closed_form() -> None:
    rng = np.random.default_rng(6)
    for _ in range(20):
        c1, c2 = rng.normal(size=(2, 3))
        dist = float(np.linalg.norm(c2 - c1))
        r1 = rng.uniform(0.6, 1.5) * dist
        r2 = rng.uniform(abs(dist - r1) + 0.05 * dist, dist + r1 - 0.05 * dist)
        a = (dist**2 + r1**2 - r2**2) / (2 * dist)
        axis = (c2 - c1) / dist
        z = circle_from_spheres(sphere(c1, r1), sphere(c2, r2))
        c, r, n = circle_center_radius_normal(z)
        assert np.allclose(c, c1 + a * axis, atol=1e-9, rtol=0)
        assert r == pytest.approx(np.sqrt(r1**2 - a**2), abs=1e-9)
        assert np.allclose(n, axis, atol=1e-9)  # from the centre of s1 to that of s2


def test_circle_from_sphere_and_plane() -> None:
    z = circle_from_spheres(sphere(np.zeros(3), 2.0), plane([0, 0, 1], 1.0))
    c, r, n = circle_center_radius_normal(z)
    assert np.allclose(c, [0, 0, 1], atol=1e-12) and r == pytest.approx(np.sqrt(3), abs=1e-12)
    assert abs(abs(n[2]) - 1.0) < 1e-12


def test_degenerate_circles() -> None:
    with pytest.raises(DegenerateGeometryError, match="collinear"):
        circle_through(np.zeros(3), np.ones(3), 2 * np.ones(3))
    with pytest.raises(DegenerateGeometryError):  # disjoint spheres: imaginary circle
        circle_from_spheres(sphere(np.zeros(3), 1.0), sphere(np.array([5.0, 0, 0]), 1.0))
    with pytest.raises(DegenerateGeometryError):  # concentric spheres
        circle_from_spheres(sphere(np.zeros(3), 1.0), sphere(np.zeros(3), 2.0))
    with pytest.raises(DegenerateGeometryError, match="line"):
        circle_center_radius_normal(line(np.zeros(3), [0, 0, 1]))
    with pytest.raises(InvalidInputError, match="grade"):
        circle_from_spheres(line(np.zeros(3), [0, 0, 1]), sphere(np.zeros(3), 1.0))


@pytest.mark.parametrize(("far", "rho"), [(1e3, 1.0), (3e3, 1.0), (1e4, 100.0)])
def test_circle_far_from_origin_within_representation_limit(far: float, rho: float) -> None:
    # A float64 circle blade holds its e0 part as a difference of e4/e5 coefficients of size
    # |c|², so it carries the centre to ~ε|c|³ and the radius to ~ε|c|⁴/ρ (module docstring).
    # The blade product x1∧x2∧x3 lost far more (radius 1.8e-2 at 1e3; no circle at 3e3).
    centre = far * np.array([1.0, 0.5, 0.2])
    normal = np.array([1.0, 2.0, -2.0]) / 3.0
    u = np.cross(normal, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    pts = [centre + rho * (np.cos(a) * u + np.sin(a) * v) for a in (0.1, 2.0, 4.0)]
    c, r, n = circle_center_radius_normal(circle_through(*pts))
    size = float(np.linalg.norm(centre))
    eps = np.finfo(float).eps
    assert np.linalg.norm(c - centre) <= 5 * eps * size**3
    assert abs(r - rho) <= 5 * eps * size**4 / rho
    assert np.allclose(n, normal, rtol=0.0, atol=5 * eps * size**2)
