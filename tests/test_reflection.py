"""Reflection in a plane (eq. 16) against x - 2(n·x - d) n."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import down, einf, up
from cgactl.entities import (
    line,
    line_plucker,
    plane,
    plane_normal_distance,
    sphere,
    sphere_center_radius,
)
from cgactl.errors import InvalidInputError
from cgactl.motors import motor_to_matrix
from cgactl.reflection import reflect


def mirror(x: np.ndarray, n: np.ndarray, d: float) -> np.ndarray:
    return x - 2.0 * (n @ x - d) * n


def test_reflect_points_spheres_planes_lines() -> None:
    rng = np.random.default_rng(0)
    for _ in range(10):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        d = float(rng.normal())
        pi = plane(n, d)
        x = rng.normal(size=3)
        X = reflect(pi * 2.5, up(x))  # any scale of the plane
        assert X.isclose(up(mirror(x, n, d)), atol=1e-12)  # weight stays +1
        c2, r2 = sphere_center_radius(reflect(pi, sphere(x, 0.7)))
        assert np.allclose(c2, mirror(x, n, d), atol=1e-12) and r2 == pytest.approx(0.7)
        m = rng.normal(size=3)
        m /= np.linalg.norm(m)
        n2, d2 = plane_normal_distance(reflect(pi, plane(m, 0.4)))
        point_on = 0.4 * m
        assert np.allclose(n2, m - 2 * (n @ m) * n, atol=1e-12)
        assert d2 == pytest.approx(n2 @ mirror(point_on, n, d), abs=1e-12)
        # IPNS line: same set, orientation (-n', -m') as documented
        p, u = rng.normal(size=(2, 3))
        u /= np.linalg.norm(u)
        u_ref = u - 2 * (n @ u) * n
        ln, lm = line_plucker(reflect(pi, line(p, u)))
        assert np.allclose(ln, -u_ref, atol=1e-12)
        assert np.allclose(lm, -np.cross(mirror(p, n, d), u_ref), atol=1e-12)
        # OPNS blades of points map to blades of the reflected points, same order
        a, b = rng.normal(size=(2, 3))
        opns = reflect(pi, up(a) ^ up(b) ^ einf)
        assert opns.isclose(up(mirror(a, n, d)) ^ up(mirror(b, n, d)) ^ einf, atol=1e-11)


def test_eq16_as_printed_differs_by_the_grade_sign() -> None:
    pi = plane([0.0, 0.0, 1.0], 0.5)
    x = up(np.array([1.0, 2.0, 3.0]))
    printed = pi * x * pi.inverse()  # π Q π⁻¹
    assert printed.isclose(-reflect(pi, x), atol=1e-12)
    assert np.allclose(down(printed), [1.0, 2.0, -2.0], atol=1e-12)  # the same point
    L = line(np.zeros(3), [1.0, 0.0, 1.0])
    assert (pi * L * pi.inverse()).isclose(reflect(pi, L), atol=1e-12)


def test_two_reflections_translate_and_rotate() -> None:
    n = np.array([0.0, 0.0, 1.0])
    p1, p2 = plane(n, 0.5), plane(n, 1.75)
    x = np.array([0.3, 0.1, -0.2])
    twice = reflect(p2, reflect(p1, up(x)))  # parallel planes: translation by 2(d2-d1) n
    assert np.allclose(down(twice), x + 2 * 1.25 * n, atol=1e-12)
    assert np.allclose(motor_to_matrix(p2 * p1)[:3, 3], 2 * 1.25 * n, atol=1e-12)
    a = np.array([1.0, 0.0, 0.0])
    b = np.array([np.cos(0.3), np.sin(0.3), 0.0])  # planes through 0, 0.3 rad apart
    H = motor_to_matrix(plane(b, 0.0) * plane(a, 0.0))
    angle = np.arctan2(H[1, 0], H[0, 0])
    assert angle == pytest.approx(0.6, abs=1e-12)  # rotation by twice the angle
    assert reflect(p1, reflect(p1, up(x))).isclose(up(x), atol=1e-12)


def test_reflect_needs_a_plane() -> None:
    with pytest.raises(InvalidInputError, match="sphere"):
        reflect(sphere(np.zeros(3), 1.0), up(np.ones(3)))
