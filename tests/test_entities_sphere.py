"""Spheres (eq. 8-9) against the closed-form circumsphere of four points."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import einf, up
from cgactl.entities import (
    ipns_to_opns,
    lies_on,
    plane,
    sphere,
    sphere_center_radius,
    sphere_through,
)
from cgactl.errors import DegenerateGeometryError, InvalidInputError, NonFiniteError, ShapeError


def circumsphere(p: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre solving 2 (p_i - p_0)·c = |p_i|² - |p_0|², radius |p_0 - c|."""
    A = 2.0 * (p[1:] - p[0])
    b = np.sum(p[1:] ** 2, axis=1) - np.sum(p[0] ** 2)
    c = np.linalg.solve(A, b)
    return c, float(np.linalg.norm(p[0] - c))


def test_sphere_ipns_form_and_incidence() -> None:
    c, rho = np.array([0.5, -1.0, 2.0]), 0.75
    s = sphere(c, rho)
    assert s.isclose(up(c) - einf * (0.5 * rho**2))
    assert float(s * s) == pytest.approx(rho**2, abs=1e-12)  # weight-1 sphere: s² = ρ²
    rng = np.random.default_rng(0)
    for _ in range(5):
        u = rng.normal(size=3)
        x = c + rho * u / np.linalg.norm(u)
        assert abs(float(up(x) | s)) < 1e-12  # x·s = 0 on the sphere
        y = c + 2.0 * rho * u / np.linalg.norm(u)
        assert float(up(y) | s) == pytest.approx(0.5 * (rho**2 - 4 * rho**2), abs=1e-12)


def test_sphere_through_four_points_matches_circumsphere() -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        p = rng.normal(size=(4, 3)) * rng.uniform(0.1, 10.0)
        c_ref, r_ref = circumsphere(p)
        s = sphere_through(*p)
        c, r = sphere_center_radius(s)
        assert np.allclose(c, c_ref, atol=1e-9 * max(1.0, r_ref), rtol=0)
        assert r == pytest.approx(r_ref, abs=1e-9 * max(1.0, r_ref))
        assert float(-(s | einf)) == pytest.approx(1.0, abs=1e-12)  # weight normalised
        # the OPNS form works as input too
        c2, r2 = sphere_center_radius(ipns_to_opns(s))
        assert np.allclose(c2, c, atol=1e-9 * max(1.0, r_ref)) and r2 == pytest.approx(r)
        assert all(lies_on(q, s, atol=1e-9 * max(1.0, r_ref)) for q in p)


def test_degenerate_and_bad_spheres() -> None:
    square = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=float)
    with pytest.raises(DegenerateGeometryError, match="coplanar"):
        sphere_through(*square)
    with pytest.raises(DegenerateGeometryError, match="coplanar"):
        sphere_through(square[0], square[0], square[1], square[2])
    with pytest.raises(DegenerateGeometryError, match="plane"):
        sphere_center_radius(plane([0, 0, 1], 2.0))
    imaginary = up(np.zeros(3)) + einf * 0.5  # ρ² = -1
    with pytest.raises(DegenerateGeometryError, match="imaginary"):
        sphere_center_radius(imaginary)
    with pytest.raises(InvalidInputError, match=">= 0"):
        sphere(np.zeros(3), -1.0)
    with pytest.raises(NonFiniteError):
        sphere(np.zeros(3), float("nan"))
    with pytest.raises(ShapeError):
        sphere(np.zeros(4), 1.0)
    with pytest.raises(InvalidInputError, match="grade"):
        sphere_center_radius(up(np.zeros(3)) ^ einf)


@pytest.mark.parametrize("far", [1e3, 1e4, 1e6])
def test_sphere_through_far_from_origin_matches_closed_form(far: float) -> None:
    centre = far * np.array([0.6, -0.48, 0.64])
    rho = 10.0
    dirs = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [-0.6, -0.8, 0]])
    c, r = sphere_center_radius(sphere_through(*(centre + rho * d for d in dirs)))
    eps = np.finfo(float).eps
    # the coefficient ½|c|² - ½ρ² limits ρ to ~ε|c|²/ρ (module docstring)
    assert np.linalg.norm(c - centre) <= 20 * eps * far
    assert abs(r - rho) <= 20 * eps * far**2 / rho
