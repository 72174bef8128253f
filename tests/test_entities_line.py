"""Lines: IPNS eq. 14 (corrected), OPNS eq. 13, Plücker (n, m) with m = p × n."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import Ie, Multivector, e0, einf, up
from cgactl.entities import (
    circle_through,
    ipns_to_opns,
    line,
    line_from_plucker,
    line_plucker,
    line_through,
)
from cgactl.errors import DegenerateGeometryError, InvalidInputError, ShapeError
from cgactl.motors import translator


def test_line_coefficients_follow_the_convention() -> None:
    p, n = np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.6, 0.8])
    m = np.cross(p, n)
    L = line(p, n)
    assert (L["e23"], L["e31"], L["e12"]) == pytest.approx(tuple(n), abs=1e-15)
    for i in range(3):  # m_i e_i∧e∞ = m_i (e_i4 + e_i5)
        assert L[f"e{i + 1}4"] == pytest.approx(m[i], abs=1e-15)
        assert L[f"e{i + 1}5"] == pytest.approx(m[i], abs=1e-15)
    n_mv = Multivector.vector(n)
    assert L.isclose(n_mv * Ie - (einf ^ Multivector.vector(m)), atol=1e-15)
    T = translator(p)
    assert L.isclose(T * (n_mv * Ie) * ~T, atol=1e-14)  # L = T_p (n Ie) T̃_p
    assert float(L * L) == pytest.approx(-1.0, abs=1e-14)


def test_line_through_two_points_and_plucker_round_trip() -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        a, b = rng.normal(size=(2, 3)) * 2.0
        n_ref = (b - a) / np.linalg.norm(b - a)
        L = line_through(a, b)
        assert L.isclose(line(a, b - a), atol=1e-12)
        n, m = line_plucker(L)
        assert np.allclose(n, n_ref, atol=1e-12) and np.allclose(m, np.cross(a, n_ref), atol=1e-12)
        # the moment is the same for any point of the line
        assert np.allclose(np.cross(a + 0.7 * (b - a), n_ref), m, atol=1e-12)
        # OPNS input up(a)∧up(b)∧e∞ (eq. 13), and the round trip through Plücker
        n2, m2 = line_plucker(up(a) ^ up(b) ^ einf)
        assert np.allclose(n2, n_ref, atol=1e-12) and np.allclose(m2, m, atol=1e-12)
        assert line_from_plucker(n, m).isclose(L, atol=1e-12)
        assert line_from_plucker(np.concatenate([n, m]) * 3.0).isclose(L, atol=1e-12)
        n3, m3 = line_plucker(L * -2.0)  # negative scale flips the orientation
        assert np.allclose(n3, -n, atol=1e-12) and np.allclose(m3, -m, atol=1e-12)
        assert line_plucker(ipns_to_opns(L))[0] == pytest.approx(n, abs=1e-12)
        # incidence: up(x)·L = 0 for points on the line
        x = up(a + 1.3 * (b - a))
        assert np.max(np.abs((x | L).coefficients)) < 1e-12


def test_bad_lines() -> None:
    with pytest.raises(DegenerateGeometryError, match="zero length"):
        line(np.zeros(3), np.zeros(3))
    with pytest.raises(DegenerateGeometryError, match="coincide"):
        line_through(np.ones(3), np.ones(3))
    with pytest.raises(InvalidInputError, match=r"n·m = 0"):
        line_from_plucker([0, 0, 1.0], [0, 0, 1.0])
    with pytest.raises(ShapeError):
        line_from_plucker(np.zeros(5))
    with pytest.raises(InvalidInputError, match="not a line"):
        line_plucker(circle_through(np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 1.0, 0])))
    with pytest.raises(InvalidInputError, match="screw"):
        line_plucker(line(np.zeros(3), [0, 0, 1]) + (Multivector.vector([0, 0, 1.0]) ^ einf))
    with pytest.raises(DegenerateGeometryError, match="direction"):
        line_plucker(Multivector.vector([1.0, 0, 0]) ^ einf)
    with pytest.raises(InvalidInputError, match="grade"):
        line_plucker(e0)
