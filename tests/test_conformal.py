"""The conformal model: e0/e∞, pseudoscalars, up/down (eq. 4-5 with the ERRATA e0)."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import E, I, Ie, Multivector, down, e0, e1, e2, e3, e4, e5, einf, up
from cgactl.conformal import I_INV, point_weight
from cgactl.errors import DegenerateGeometryError, InvalidInputError, NonFiniteError, ShapeError


def test_null_basis_relations() -> None:
    assert float(einf * einf) == 0.0 and float(e0 * e0) == 0.0
    assert float(einf | e0) == -1.0 and float(e0 | einf) == -1.0
    assert (einf ^ e0).isclose(E)  # e∞∧e0 = e4∧e5
    assert (e0 + einf * 0.5).isclose(e5) and (einf * 0.5 - e0).isclose(e4)


def test_pseudoscalars() -> None:
    assert Ie.isclose(e1 * e2 * e3) and E.isclose(e4 * e5) and I.isclose(Ie * E)
    assert (I * I_INV).isclose(1.0)
    for v in (e1, e2, e3, e4, e5):  # I is central in G(4,1)
        assert (I * v).isclose(v * I)


def test_up_closed_form_and_null() -> None:
    x = np.array([0.3, -1.2, 2.5])
    X = up(x)
    expected = e1 * x[0] + e2 * x[1] + e3 * x[2] + einf * (0.5 * x @ x) + e0
    assert X.isclose(expected)
    assert abs(float(X * X)) < 1e-12
    assert float(point_weight(X)) == pytest.approx(1.0, abs=1e-15)
    assert float(X | einf) == pytest.approx(-1.0, abs=1e-15)


def test_down_of_scaled_points_and_errors() -> None:
    x = np.array([1.5, 2.0, -0.5])
    for w in (1.0, -3.0, 1e-6):
        assert np.allclose(down(up(x) * w), x, atol=1e-12, rtol=0)
    with pytest.raises(DegenerateGeometryError, match="weight"):
        down(einf)
    with pytest.raises(ShapeError):
        up(np.zeros(2))
    with pytest.raises(NonFiniteError):
        up([0.0, np.nan, 1.0])


def test_up_down_with_casadi_symbols() -> None:
    import casadi as ca

    x = ca.SX.sym("x", 3)
    X = up(x)
    fn = ca.Function("f", [x], [ca.vertcat(*[ca.SX(c) for c in X.coefficients])])
    value = np.array([0.1, 0.2, -0.3])
    assert np.allclose(np.asarray(fn(value)).ravel(), up(value).coefficients, atol=1e-15)
    back = down(X * 2.0)
    g = ca.Function("g", [x], [ca.vertcat(*[back[i] for i in range(3)])])
    assert np.allclose(np.asarray(g(value)).ravel(), value, atol=1e-15)


def test_down_rejects_non_multivectors_and_overflow() -> None:
    with pytest.raises(InvalidInputError, match="Multivector"):
        down(np.zeros(32))  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="Multivector"):
        down([1.0, 2.0, 3.0])  # type: ignore[arg-type]
    with pytest.raises(NonFiniteError, match="overflows"):
        up(np.array([1e200, 0.0, 0.0]))  # ½|x|² = inf
    overflowed = np.zeros(32)
    overflowed[[1, 4, 5]] = [1e200, np.inf, np.inf]  # what up() used to build
    with pytest.raises(NonFiniteError, match="overflows"):
        down(Multivector.wrap(overflowed))
    assert np.array_equal(down(up(np.array([1e6, -2.0, 3.0]))), [1e6, -2.0, 3.0])


def test_down_of_a_sphere_is_its_centre_as_documented() -> None:
    centre = np.array([0.3, -1.2, 2.5])
    sphere = up(centre) - einf * (0.5 * 0.7**2)  # eq. 8: not null, weight 1
    assert np.allclose(down(sphere), centre, rtol=0.0, atol=1e-15)
    assert np.allclose(down(sphere * -2.5), centre, rtol=0.0, atol=1e-15)


@pytest.mark.parametrize(
    "bad", [["a", "b", "c"], np.array([None, None, None]), np.array([True, False, True])]
)
def test_up_rejects_non_numeric_input(bad: object) -> None:
    with pytest.raises(InvalidInputError, match="real numbers"):
        up(bad)
