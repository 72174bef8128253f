"""The paper's printed algebra forms (eqs. 4, 6, 14, 18, 20, 21) computed as printed and shown
wrong, next to the corrected forms from ERRATA.md shown right."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import Ie, Multivector, down, e0, e1, e2, e4, e5, einf, up
from cgactl.entities import line
from cgactl.motors import motor_from_line, rotor, translator

X_E = np.array([0.7, -1.1, 2.3])
Y_E = np.array([-0.4, 0.5, 1.2])


def up_with(e_origin: Multivector, x: np.ndarray) -> Multivector:
    """Eq. 5 with a chosen e0."""
    return Multivector.vector(x) + einf * (0.5 * x @ x) + e_origin


def test_eq4_printed_e0_is_wrong_and_the_corrected_one_right() -> None:
    printed = (e4 - e5) * 0.5
    assert float(einf | printed) == pytest.approx(1.0, abs=1e-15)  # not the -1 the text uses
    X = up_with(printed, X_E)
    assert float(X * X) == pytest.approx(2 * X_E @ X_E, abs=1e-12)  # not null
    assert abs(float(X * X)) > 1.0
    assert float(X | einf) == pytest.approx(1.0, abs=1e-15)  # contradicts x_c·e∞ = -1

    assert e0.isclose((e5 - e4) * 0.5)
    assert float(einf | e0) == pytest.approx(-1.0, abs=1e-15)
    Xc = up_with(e0, X_E)
    assert Xc.isclose(up(X_E)) and abs(float(Xc * Xc)) < 1e-12
    assert float(Xc | einf) == pytest.approx(-1.0, abs=1e-15)
    assert float(up(X_E) | up(Y_E)) == pytest.approx(-0.5 * np.sum((X_E - Y_E) ** 2), abs=1e-12)


def test_eq6_exact_in_all_five_components() -> None:
    x, y = up(X_E), up(Y_E)
    lhs = (y ^ x) | einf
    assert lhs.isclose(x - y, atol=1e-12)
    assert ((y ^ x) >> einf).isclose(x - y, atol=1e-12)  # right contraction: the same
    assert ((y ^ x) << einf).isclose(0.0, atol=1e-15)  # left contraction: zero
    assert abs(float((x - y) | einf)) < 1e-15  # x - y has no e0 part: not a point


def test_eq7_exact_for_normalised_points_only() -> None:
    z = up(np.array([0.1, 0.2, 0.3]))
    x, y = up(X_E), up(Y_E)
    assert (((x ^ y) + (y ^ z)) | einf).isclose((x ^ z) | einf, atol=1e-12)
    v = Multivector.vector(np.array([1.0, 0.0, 0.0]))  # a velocity: v·e∞ = 0
    assert not (((x ^ v) + (v ^ z)) | einf).isclose((x ^ z) | einf, atol=1e-3)


def test_eq18_printed_translator_moves_by_minus_a() -> None:
    a, x = np.array([0.5, -2.0, 1.0]), up(X_E)
    printed = 1.0 + (Multivector.vector(a) * einf) * 0.5
    assert np.allclose(down(printed * x * ~printed), X_E - a, atol=1e-12)
    assert not np.allclose(down(printed * x * ~printed), X_E + a, atol=1e-3)
    T = translator(a)
    assert T.isclose(1.0 - (Multivector.vector(a) * einf) * 0.5)
    assert np.allclose(down(T * x * ~T), X_E + a, atol=1e-12)
    # T_a = (n + d e∞) n with a = 2 d n (two reflections in parallel planes)
    n, d = np.array([0.0, 0.6, 0.8]), 0.9
    n_mv = Multivector.vector(n)
    assert ((n_mv + einf * d) * n_mv).isclose(translator(2 * d * n), atol=1e-12)


def test_eq14_printed_line_has_a_grade_3_part() -> None:
    p, n = np.array([1.0, 0.5, -0.3]), np.array([0.0, 0.0, 1.0])
    m = Multivector.vector(np.cross(p, n))
    printed = Multivector.vector(n) * Ie - einf * m * Ie
    assert 3 in printed.grades()
    corrected = Multivector.vector(n) * Ie - (einf ^ m)
    assert corrected.grades() == (2,)
    T = translator(p)
    assert corrected.isclose(T * (Multivector.vector(n) * Ie) * ~T, atol=1e-12)
    assert corrected.isclose(line(p, n), atol=1e-15)


def test_eq20_bivector_order_and_right_handedness() -> None:
    n1 = e1
    n2 = e1 * np.cos(0.4) + e2 * np.sin(0.4)  # unit normals 0.4 rad apart
    theta = 0.8
    product = n2 * n1
    unit = lambda B: B * (1.0 / B.norm())  # noqa: E731
    l_erratum = unit(n1 ^ n2)
    l_printed = n2 ^ n1
    assert product.isclose(np.cos(theta / 2) - l_erratum * np.sin(theta / 2), atol=1e-12)
    assert not product.isclose(np.cos(theta / 2) - l_printed * np.sin(theta / 2), atol=1e-3)
    R = rotor([0.0, 0.0, 1.0], theta)  # exp(-θ/2 e12): right-handed about +e3
    assert R.isclose(product, atol=1e-12)
    moved = R.sandwich(e1)
    assert moved.isclose(e1 * np.cos(theta) + e2 * np.sin(theta), atol=1e-12)
    assert (Multivector.vector([0.0, 0.0, 1.0]) * Ie).isclose(e1 ^ e2)


def test_eq21_reverse_of_the_motor_is_t_rtilde_ttilde() -> None:
    p, n, q = np.array([0.3, -0.2, 1.0]), np.array([1.0, 0.0, 0.0]), 1.1
    T, R = translator(p), rotor(n, q)
    M = motor_from_line(line(p, n), q)
    assert M.isclose(T * R * ~T, atol=1e-12)
    assert (~M).isclose(T * ~R * ~T, atol=1e-12)
    printed = ~T * R * ~T  # eq. 21 as printed
    assert not (~M).isclose(printed, atol=1e-3)
    x = up(np.array([0.0, 1.0, 0.0]))
    moved = down(M * x * ~M)  # +q about +x through p takes (0,1,0) towards +z
    rel = np.array([0.0, 1.0, 0.0]) - p
    expected = p + np.array(
        [rel[0], rel[1] * np.cos(q) - rel[2] * np.sin(q), rel[1] * np.sin(q) + rel[2] * np.cos(q)]
    )
    assert np.allclose(moved, expected, atol=1e-12)
