"""Algebraic laws of G(4,1) and the conformal model checked with hypothesis."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from cgactl import Multivector, e0, einf, up
from cgactl.basis import GRADES
from cgactl.entities import line
from cgactl.motors import motor_exp, motor_log, screw_motor

PROPS = settings(max_examples=60, deadline=None)
coefficient = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)
multivectors = arrays(np.float64, 32, elements=coefficient).map(Multivector)
positions = arrays(np.float64, 3, elements=st.floats(-50.0, 50.0, allow_nan=False))
unit_interval = st.floats(-1.0, 1.0, allow_nan=False)


def size(*values: Multivector) -> float:
    """Product of the largest coefficients, for a relative tolerance."""
    out = 1.0
    for v in values:
        out *= max(1.0, float(np.max(np.abs(v.coefficients))))
    return out


def close(a: Multivector, b: Multivector, tol: float) -> bool:
    return bool(np.max(np.abs(a.coefficients - b.coefficients)) <= tol)


@PROPS
@given(multivectors, multivectors, multivectors)
def test_associativity(a: Multivector, b: Multivector, c: Multivector) -> None:
    tol = 1e-12 * 32 * size(a, b, c)
    assert close((a * b) * c, a * (b * c), tol)
    assert close((a ^ b) ^ c, a ^ (b ^ c), tol)


@PROPS
@given(multivectors, multivectors, multivectors)
def test_distributivity(a: Multivector, b: Multivector, c: Multivector) -> None:
    tol = 1e-12 * 32 * size(a, b + c)
    for op in (
        lambda x, y: x * y,
        lambda x, y: x ^ y,
        lambda x, y: x | y,
        lambda x, y: x << y,
        lambda x, y: x >> y,
    ):
        assert close(op(a, b + c), op(a, b) + op(a, c), tol)
        assert close(op(b + c, a), op(b, a) + op(c, a), tol)


@PROPS
@given(multivectors, multivectors)
def test_reverse_of_a_product_and_involutions(a: Multivector, b: Multivector) -> None:
    tol = 1e-12 * 32 * size(a, b)
    assert close(~(a * b), ~b * ~a, tol)
    assert close((a * b).involute(), a.involute() * b.involute(), tol)
    assert close(~~a, a, 0.0)
    assert close(a.dual().undual(), a, 1e-15 * size(a))


def test_null_vectors() -> None:
    assert float(einf * einf) == 0.0 and float(e0 * e0) == 0.0
    assert float(einf | e0) == -1.0


@PROPS
@given(positions, positions)
def test_points_are_null_and_measure_distance(x: np.ndarray, y: np.ndarray) -> None:
    X, Y = up(x), up(y)
    scale = (1.0 + x @ x) * (1.0 + y @ y)
    assert abs(float(X * X)) <= 1e-14 * (1.0 + x @ x) ** 2
    assert abs(float(X | Y) + 0.5 * np.sum((x - y) ** 2)) <= 1e-14 * scale
    # eq. 6 in all five components: (y∧x)·e∞ = x - y
    assert close((Y ^ X) | einf, X - Y, 1e-14 * scale)


@PROPS
@given(positions, positions, st.floats(-3.1, 3.1), st.floats(-2.0, 2.0))
def test_exp_log_round_trip(p: np.ndarray, n: np.ndarray, angle: float, pitch: float) -> None:
    if np.linalg.norm(n) < 1e-3:
        n = np.array([0.0, 0.0, 1.0])
    M = screw_motor(line(p / 10.0, n), angle, pitch)
    B = motor_log(M)
    tol = 1e-12 * size(M) * size(B)
    assert close(motor_exp(B), M, tol)
    assert close(motor_log(motor_exp(B)), B, 1e-9 * size(B))


@PROPS
@given(
    multivectors,
    st.integers(0, 5),
    positions,
    positions,
    st.floats(-3.1, 3.1),
    st.floats(-2.0, 2.0),
)
def test_sandwich_preserves_grade(
    a: Multivector, grade: int, p: np.ndarray, n: np.ndarray, angle: float, pitch: float
) -> None:
    if np.linalg.norm(n) < 1e-3:
        n = np.array([1.0, 0.0, 0.0])
    M = screw_motor(line(p / 10.0, n), angle, pitch)
    blade = a.grade(grade)
    moved = M.sandwich(blade)
    other = np.asarray(grade != GRADES)
    assert np.max(np.abs(moved.coefficients[other])) <= 1e-12 * size(M) ** 2 * size(blade) * 32
    # and the result equals M X M̃ computed as two products
    assert close(moved, M * blade * ~M, 1e-12 * size(M) ** 2 * size(blade) * 32)
