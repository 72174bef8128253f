"""Planes (eq. 10-11): normal, Hesse distance, orientation of plane_through."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import e1, e2, e3, einf, up
from cgactl.entities import ipns_to_opns, plane, plane_normal_distance, plane_through, sphere
from cgactl.errors import DegenerateGeometryError, InvalidInputError


def test_plane_ipns_form_and_signed_distance() -> None:
    pi = plane([0.0, 0.0, 2.0], 1.5)  # normal normalised, distance kept
    assert pi.isclose(e3 + einf * 1.5)
    assert float(up(np.array([3.0, -2.0, 1.5])) | pi) == pytest.approx(0.0, abs=1e-15)
    assert float(up(np.array([3.0, -2.0, 4.0])) | pi) == pytest.approx(2.5, abs=1e-14)


def test_plane_through_matches_cross_product_normal() -> None:
    rng = np.random.default_rng(2)
    for _ in range(20):
        p = rng.normal(size=(3, 3)) * 3.0
        cross = np.cross(p[1] - p[0], p[2] - p[0])
        n_ref = cross / np.linalg.norm(cross)
        n, d = plane_normal_distance(plane_through(*p))
        assert np.allclose(n, n_ref, atol=1e-12, rtol=0)  # same sign: right-hand rule
        assert d == pytest.approx(float(n_ref @ p[0]), abs=1e-12)
        for q in p:
            assert float(up(q) | plane_through(*p)) == pytest.approx(0.0, abs=1e-12)
        # OPNS input: x1∧x2∧x3∧e∞ (eq. 10), any positive scale
        opns = up(p[0]) ^ up(p[1]) ^ up(p[2]) ^ einf
        n2, d2 = plane_normal_distance(opns)
        assert np.allclose(n2, n_ref, atol=1e-12) and d2 == pytest.approx(d, abs=1e-12)
        n3, _ = plane_normal_distance(ipns_to_opns(plane_through(*p)))
        assert np.allclose(n3, n_ref, atol=1e-12)


def test_plane_through_axes() -> None:
    pi = plane_through(np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 0, 1.0]))
    n, d = plane_normal_distance(pi)
    assert np.allclose(n, np.ones(3) / np.sqrt(3), atol=1e-15)
    assert d == pytest.approx(1 / np.sqrt(3), abs=1e-15)
    assert plane_through(np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 1.0, 0])).isclose(e3)
    assert not (e1 + e2).isclose(e3)


def test_degenerate_and_bad_planes() -> None:
    with pytest.raises(DegenerateGeometryError, match="collinear"):
        plane_through(np.zeros(3), np.array([1.0, 1, 1]), np.array([2.0, 2, 2]))
    with pytest.raises(DegenerateGeometryError, match="zero length"):
        plane(np.zeros(3), 1.0)
    with pytest.raises(InvalidInputError, match="sphere"):
        plane_normal_distance(sphere(np.zeros(3), 1.0))
    with pytest.raises(DegenerateGeometryError, match="infinity"):
        plane_normal_distance(einf)


@pytest.mark.parametrize("far", [1e3, 1e4, 1e6])
def test_plane_through_far_from_origin_matches_closed_form(far: float) -> None:
    # integer points (exact in float64) on 2x - y + 2z = 3d, 3 m apart
    base = far * np.array([0.6, 0.48, 0.64])
    pts = [base, base + np.array([3.0, 6.0, 0.0]), base + np.array([3.0, 0.0, -3.0])]
    normal = np.cross(pts[1] - pts[0], pts[2] - pts[0])
    normal /= np.linalg.norm(normal)
    assert np.allclose(normal, np.array([-2.0, 1.0, -2.0]) / 3.0, rtol=0.0, atol=1e-15)
    n, d = plane_normal_distance(plane_through(*pts))
    # the blade product x1∧x2∧x3∧e∞ used to cancel ½|x|² terms (d off by 5.9e-4 at 1e3)
    assert np.allclose(n, normal, rtol=0.0, atol=1e-15)
    assert d == pytest.approx(float(np.dot(normal, base)), rel=0.0, abs=1e-14 * far)
