"""Point pairs: OPNS up(a)∧up(b), IPNS meet of three spheres, extraction of the points."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import einf, up
from cgactl.entities import (
    ipns_to_opns,
    lies_on,
    point_pair,
    point_pair_points,
    sphere,
)
from cgactl.errors import DegenerateGeometryError


def test_point_pair_round_trip_keeps_the_order() -> None:
    rng = np.random.default_rng(8)
    for _ in range(20):
        a, b = rng.normal(size=(2, 3)) * 3.0
        P = point_pair(a, b)
        assert P.grades() == (3,)
        p, q = point_pair_points(P)
        assert np.allclose(p, a, atol=1e-10) and np.allclose(q, b, atol=1e-10)
        p2, q2 = point_pair_points(up(a) ^ up(b))  # OPNS input
        assert np.allclose(p2, a, atol=1e-10) and np.allclose(q2, b, atol=1e-10)
        assert ipns_to_opns(P).isclose(up(a) ^ up(b), atol=1e-12)
        assert lies_on(a, P, atol=1e-9) and lies_on(b, P, atol=1e-9)
        assert not lies_on((a + b) / 2, P, atol=1e-3)


def test_meet_of_three_spheres_is_the_pair_they_share() -> None:
    rng = np.random.default_rng(9)
    for _ in range(10):
        a, b = rng.normal(size=(2, 3))
        mid, axis = (a + b) / 2, (b - a) / np.linalg.norm(b - a)
        spheres = []
        for _ in range(3):  # centres on the bisector plane of a and b
            v = rng.normal(size=3)
            c = mid + v - (v @ axis) * axis
            spheres.append(sphere(c, float(np.linalg.norm(a - c))))
        P = spheres[0] ^ spheres[1] ^ spheres[2]
        found = sorted(point_pair_points(P), key=lambda x: float(x @ axis))
        assert np.allclose(found[0], a, atol=1e-9) and np.allclose(found[1], b, atol=1e-9)


def test_degenerate_point_pairs() -> None:
    with pytest.raises(DegenerateGeometryError, match="coincide"):
        point_pair(np.ones(3), np.ones(3))
    with pytest.raises(DegenerateGeometryError, match="infinity"):
        point_pair_points(up(np.ones(3)) ^ einf)
    # three spheres with no common point: an imaginary pair
    far = [sphere(np.array(c, dtype=float), 0.1) for c in ([0, 0, 0], [1, 0, 0], [0, 1, 0])]
    with pytest.raises(DegenerateGeometryError, match="imaginary"):
        point_pair_points(far[0] ^ far[1] ^ far[2])
