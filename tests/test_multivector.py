"""cgactl.Multivector against the clifford package's g3c (same basis e1..e5, e5² = -1),
against casadi SX (the symbolic path), and its access / display / error behaviour."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from clifford.g3c import layout

from cgactl import E, I, Ie, Multivector, e1, e2, e3, e4, e5, einf
from cgactl.basis import BLADE_NAMES, blade_index
from cgactl.errors import (
    InvalidInputError,
    NonFiniteError,
    NotInvertibleError,
    ShapeError,
    UnknownBladeError,
)

TOL = 1e-12


def _blade_map() -> tuple[np.ndarray, np.ndarray]:
    """cgactl index and sign for every clifford blade, mapped by name."""
    index = np.zeros(32, dtype=np.int64)
    sign = np.zeros(32)
    for k, name in enumerate(layout.names):
        index[k], sign[k] = blade_index(name if name else "1")
    return index, sign


CL_INDEX, CL_SIGN = _blade_map()


def to_clifford(A: Multivector) -> Any:
    value = np.zeros(32)
    value[:] = A.coefficients[CL_INDEX] * CL_SIGN
    return layout.MultiVector(value=value)


def from_clifford(X: Any) -> Multivector:
    arr = np.zeros(32)
    arr[CL_INDEX] = np.asarray(X.value, dtype=np.float64) * CL_SIGN
    return Multivector(arr)


def random_mv(rng: np.random.Generator, sparsity: float = 0.0) -> Multivector:
    c = rng.normal(size=32)
    c[rng.random(32) < sparsity] = 0.0
    return Multivector(c)


def test_blade_map_is_a_permutation_with_the_same_names() -> None:
    assert sorted(CL_INDEX.tolist()) == list(range(32))
    for k, name in enumerate(layout.names):
        assert BLADE_NAMES[CL_INDEX[k]] == (name if name else "1")
    # same signature: e1..e4 square to +1, e5 to -1, in both libraries
    for i, v in enumerate((e1, e2, e3, e4, e5)):
        ref = float((layout.blades[f"e{i + 1}"] ** 2).value[0])
        assert float(v * v) == ref == (1.0 if i < 4 else -1.0)


BINARY: list[tuple[str, Callable[[Any, Any], Any], Callable[[Any, Any], Any]]] = [
    ("geometric", lambda a, b: a * b, lambda a, b: a * b),
    ("outer", lambda a, b: a ^ b, lambda a, b: a ^ b),
    ("inner (Hestenes)", lambda a, b: a | b, lambda a, b: a | b),
    ("left contraction", lambda a, b: a << b, lambda a, b: a.lc(b)),
    ("left contraction (method)", lambda a, b: a.left_contraction(b), lambda a, b: a.lc(b)),
    # A ⌊ B = (B̃ ⌋ Ã)~, built from clifford's own left contraction and reversion
    ("right contraction", lambda a, b: a >> b, lambda a, b: ~((~b).lc(~a))),
    ("commutator", lambda a, b: a.commutator(b), lambda a, b: a.commutator(b)),
    ("scalar product", lambda a, b: a.scalar_product(b), lambda a, b: (a * b)(0)),
]


@pytest.mark.parametrize(("name", "ours", "theirs"), BINARY, ids=[b[0] for b in BINARY])
@pytest.mark.parametrize("sparsity", [0.0, 0.6])
def test_binary_products_match_clifford(
    name: str, ours: Callable[..., Any], theirs: Callable[..., Any], sparsity: float
) -> None:
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    for _ in range(20):
        a, b = random_mv(rng, sparsity), random_mv(rng, sparsity)
        expected = from_clifford(theirs(to_clifford(a), to_clifford(b)))
        got = ours(a, b)
        assert np.max(np.abs(got.coefficients - expected.coefficients)) < TOL, name


UNARY: list[tuple[str, Callable[[Any], Any], Callable[[Any], Any]]] = [
    ("reversion", lambda a: ~a, lambda a: ~a),
    ("grade involution", lambda a: a.involute(), lambda a: a.gradeInvol()),
    ("clifford conjugate", lambda a: a.conjugate(), lambda a: a.conjugate()),
    ("dual A I^-1", lambda a: a.dual(), lambda a: a.dual()),
    ("grade 2", lambda a: a.grade(2), lambda a: a(2)),
    ("grades 1 and 3", lambda a: a.grade(1, 3), lambda a: a(1) + a(3)),
]


@pytest.mark.parametrize(("name", "ours", "theirs"), UNARY, ids=[u[0] for u in UNARY])
def test_unary_operations_match_clifford(
    name: str, ours: Callable[..., Any], theirs: Callable[..., Any]
) -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        a = random_mv(rng)
        expected = from_clifford(theirs(to_clifford(a)))
        assert np.max(np.abs(ours(a).coefficients - expected.coefficients)) < TOL, name


def test_inverse_matches_clifford_for_general_and_versor_values() -> None:
    rng = np.random.default_rng(11)
    versor = Multivector.vector(rng.normal(size=5)) * Multivector.vector(rng.normal(size=5))
    for a in [random_mv(rng) for _ in range(10)] + [versor]:
        inv = a.inverse()
        expected = from_clifford(to_clifford(a).inv())
        assert np.max(np.abs(inv.coefficients - expected.coefficients)) < 1e-10
        assert (a * inv).isclose(1.0, atol=1e-10)
        assert (inv * a).isclose(1.0, atol=1e-10)
    assert (a / a).isclose(1.0, atol=1e-10)


def test_undual_inverts_dual_and_norm_matches_clifford() -> None:
    rng = np.random.default_rng(3)
    a = random_mv(rng)
    assert a.dual().undual().isclose(a)
    assert abs(a.norm2() - float((to_clifford(a) * ~to_clifford(a))(0).value[0])) < TOL


def test_null_vectors_have_no_inverse() -> None:
    with pytest.raises(NotInvertibleError):
        einf.inverse()
    with pytest.raises(NotInvertibleError):
        einf.normalized()
    with pytest.raises(NotInvertibleError):
        e1 / 0.0


# ------------------------------------------------------------------ casadi symbolic path
KINDS = [
    ("gp", lambda a, b: a * b),
    ("outer", lambda a, b: a ^ b),
    ("inner", lambda a, b: a | b),
    ("left", lambda a, b: a << b),
    ("right", lambda a, b: a >> b),
    ("scalar", lambda a, b: a.scalar_product(b)),
    ("commutator", lambda a, b: a.commutator(b)),
]


@pytest.mark.parametrize(("kind", "op"), KINDS, ids=[k[0] for k in KINDS])
def test_casadi_sx_coefficients_give_the_float64_result(kind: str, op: Callable[..., Any]) -> None:
    import casadi as ca

    sa, sb = ca.SX.sym("a", 32), ca.SX.sym("b", 32)
    A = Multivector(np.array([sa[i] for i in range(32)], dtype=object))
    B = Multivector(np.array([sb[i] for i in range(32)], dtype=object))
    assert A.is_symbolic
    out = op(A, B)
    fn = ca.Function("f", [sa, sb], [ca.vertcat(*[ca.SX(c) for c in out.coefficients])])
    rng = np.random.default_rng(5)
    for _ in range(3):
        a, b = rng.normal(size=32), rng.normal(size=32)
        symbolic = np.asarray(fn(a, b)).ravel()
        numeric = op(Multivector(a), Multivector(b)).coefficients
        assert np.max(np.abs(symbolic - numeric)) < TOL


def test_casadi_reversion_sandwich_and_versor_inverse() -> None:
    import casadi as ca

    q = ca.SX.sym("q")
    R = Multivector.scalar(ca.cos(q / 2)) - Multivector.from_blades({"e12": ca.sin(q / 2)})
    moved = R.sandwich(e1)
    fn = ca.Function("f", [q], [ca.vertcat(*[ca.SX(c) for c in moved.coefficients])])
    for angle in (0.3, -1.2):
        Rn = Multivector.scalar(np.cos(angle / 2)) - Multivector.from_blades(
            {"e12": np.sin(angle / 2)}
        )
        assert np.max(np.abs(np.asarray(fn(angle)).ravel() - Rn.sandwich(e1).coefficients)) < TOL
    inv = R.inverse()
    g = ca.Function("g", [q], [ca.vertcat(*[ca.SX(c) for c in (R * inv).coefficients])])
    assert np.allclose(np.asarray(g(0.7)).ravel(), np.eye(32)[0], atol=TOL)


# ------------------------------------------------------------------ access and errors
def test_blade_access_by_name_with_permutation_signs() -> None:
    A = Multivector.from_blades({"1": 1.0, "e12": 0.5, "e145": -2.0, "e5": 3.0})
    assert A["1"] == A[""] == 1.0
    assert A["e12"] == 0.5 and A["e21"] == -0.5
    assert A["e145"] == -2.0 and A["e415"] == 2.0 and A["e154"] == 2.0
    assert A["e5"] == 3.0 and A["e3"] == 0.0
    for bad in ("e6", "e11", "x12", "e", "e1a"):
        with pytest.raises(UnknownBladeError, match="unknown blade"):
            A[bad]


def test_float_of_scalar_valued_and_refusal_otherwise() -> None:
    assert float(e1 * e1 + 1.5) == 2.5
    assert float(einf | (e4 - e5)) == 2.0
    with pytest.raises(InvalidInputError, match="non-scalar"):
        float(e1 + 1.0)


def test_constants_and_grades() -> None:
    assert (Ie * Ie).isclose(-1.0) and (E * E).isclose(1.0) and (I * I).isclose(-1.0)
    assert (Ie * E).isclose(I)
    assert (e1 + (e2 ^ e3)).grades() == (1, 2)
    with pytest.raises(InvalidInputError, match=r"grade must be in 0\.\.5"):
        e1.grade(6)


def test_scalar_operands_follow_the_product_definitions() -> None:
    A = e1 + 2.0
    assert (A | 3.0).isclose(0.0) and (3.0 | A).isclose(0.0)  # Hestenes: zero with scalars
    assert (3.0 << A).isclose(A * 3.0) and (A << 3.0).isclose(Multivector.scalar(6.0))
    assert (A >> 3.0).isclose(A * 3.0) and (3.0 >> A).isclose(Multivector.scalar(6.0))
    assert (2.0 * A).isclose(A * 2.0) and (A ^ 2.0).isclose(A * 2.0)
    assert (1.0 - A).isclose(-e1 - 1.0)


def test_bad_coefficients_raise_specific_errors() -> None:
    with pytest.raises(ShapeError, match=r"\(32,\)"):
        Multivector(np.zeros(31))
    bad = np.zeros(32)
    bad[6] = np.nan
    with pytest.raises(NonFiniteError, match="e12"):
        Multivector(bad)
    with pytest.raises(NonFiniteError):
        e1 + float("inf")
    with pytest.raises(ShapeError):
        Multivector.vector([1.0, 2.0])


def test_equality_is_to_1e12() -> None:
    assert e1 == e1 + 1e-13
    assert e1 != e1 + 1e-9
    assert e1.isclose(e1 + 1e-9, atol=1e-8)


@pytest.mark.parametrize(
    "operation",
    [
        lambda s: e1 * s,
        lambda s: s * e1,
        lambda s: e1 / s,
        lambda s: e1 ^ s,
        lambda s: s ^ e1,
        lambda s: e1 << s,
        lambda s: s >> e1,
        lambda s: e1.scalar_product(s),
    ],
)
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -np.inf, np.float64("nan")])
def test_scalar_operations_reject_nan_and_inf(operation: Any, bad: float) -> None:
    with pytest.raises(NonFiniteError, match="scalar operand"):
        operation(bad)


def test_scalar_scaling_that_overflows_raises() -> None:
    with pytest.raises(NonFiniteError, match="overflowed"), np.errstate(over="ignore"):
        _ = (e1 * 1e308) * 10.0
    assert (e1 * 2.0).isclose(e1 + e1)  # finite scaling unchanged
    assert (e1 / 4.0)["e1"] == 0.25
