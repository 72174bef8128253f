"""Distances and incidence against closed-form Euclidean geometry."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import Multivector, up
from cgactl.entities import (
    circle_through,
    ipns_to_opns,
    lies_on,
    line,
    plane,
    plane_through,
    point_circle_distance,
    point_line_distance,
    point_plane_distance,
    point_sphere_distance,
    sphere,
)
from cgactl.errors import InvalidInputError, UnknownNameError


def test_distances_match_closed_form() -> None:
    rng = np.random.default_rng(10)
    for _ in range(20):
        x, c, p = rng.normal(size=(3, 3)) * 2.0
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        d, rho = float(rng.normal()), float(rng.uniform(0.1, 3.0))
        assert point_plane_distance(x, plane(n, d)) == pytest.approx(n @ x - d, abs=1e-12)
        assert point_plane_distance(up(x) * 3.0, plane(n * 2.0, d)) == pytest.approx(
            n @ x - d, abs=1e-12
        )
        assert point_sphere_distance(x, sphere(c, rho)) == pytest.approx(
            np.linalg.norm(x - c) - rho, abs=1e-12
        )
        foot = p + ((x - p) @ n) * n
        assert point_line_distance(x, line(p, n)) == pytest.approx(
            np.linalg.norm(x - foot), abs=1e-12
        )


def test_point_circle_distance_and_signs() -> None:
    z = circle_through(np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([-1.0, 0, 0]))
    assert point_circle_distance(np.array([0.0, 0, 0]), z) == pytest.approx(1.0, abs=1e-12)
    assert point_circle_distance(np.array([2.0, 0, 1]), z) == pytest.approx(np.sqrt(2), abs=1e-12)
    assert point_circle_distance(np.array([0.0, 0, 3]), z) == pytest.approx(np.sqrt(10), abs=1e-12)
    pi = plane_through(np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
    assert point_plane_distance(np.array([0, 0, 2.0]), pi) == pytest.approx(2.0, abs=1e-15)
    assert point_plane_distance(np.array([0, 0, -2.0]), pi) == pytest.approx(-2.0, abs=1e-15)


def test_lies_on_each_entity_and_form() -> None:
    s = sphere(np.zeros(3), 2.0)
    on, off = np.array([0, 2.0, 0]), np.array([0, 2.001, 0])
    assert lies_on(on, s) and not lies_on(off, s)
    assert lies_on(off, s, atol=1e-2)
    assert lies_on(up(on) * -4.0, s)  # scaled conformal points are accepted
    assert lies_on(on, ipns_to_opns(s), form="opns")
    L = line(np.array([1.0, 0, 0]), [0, 0, 1])
    assert lies_on(np.array([1.0, 0, 5.0]), L) and not lies_on(np.zeros(3), L)
    pi = plane([1.0, 1.0, 0], 0.0)
    assert lies_on(np.array([1.0, -1.0, 7.0]), pi) and not lies_on(np.ones(3), pi)
    z = circle_through(np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([-1.0, 0, 0]))
    assert lies_on(np.array([0, -1.0, 0]), z) and not lies_on(np.zeros(3), z)
    with pytest.raises(UnknownNameError):
        lies_on(on, s, form="dual")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="grades"):
        lies_on(on, Multivector.scalar(1.0) + s)


@pytest.mark.parametrize("far", [1e3, 1e4, 1e6])
def test_point_sphere_distance_far_from_origin(far: float) -> None:
    centre = far * np.array([1.0, 0.5, 0.2])
    rho = 100.0
    d = point_sphere_distance(centre + np.array([2 * rho, 0.0, 0.0]), sphere(centre, rho))
    eps = np.finfo(float).eps
    assert d == pytest.approx(rho, rel=0.0, abs=20 * eps * float(np.dot(centre, centre)) / rho)


def test_lies_on_needs_a_non_negative_tolerance() -> None:
    x = np.array([1.0, 2.0, 3.0])
    with pytest.raises(InvalidInputError, match="atol"):
        lies_on(x, sphere(x, 0.0), atol=-1.0)
    assert lies_on(x, sphere(x, 0.0), atol=0.0)  # distance exactly 0
