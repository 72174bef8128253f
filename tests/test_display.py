"""repr in the null basis {e1, e2, e3, e0, e∞}."""

from __future__ import annotations

import numpy as np

from cgactl import Multivector, e0, e1, e2, e3, einf, up
from cgactl.display import NULL_NAMES, null_coefficients


def test_repr_style() -> None:
    A = 1.0 + (e1 ^ e2) * 0.5 - (e1 ^ einf) * 0.25
    assert repr(A) == "1.0 + 0.5 e12 - 0.25 e1∞"
    assert str(up(np.array([1.0, 2.0, 3.0]))) == "1.0 e1 + 2.0 e2 + 3.0 e3 + 1.0 e0 + 7.0 e∞"
    assert repr(e0 ^ einf) == "1.0 e0∞"
    assert repr(Multivector.zero()) == "0"
    assert repr(-e2) == "-1.0 e2"


def _null_blade(name: str) -> Multivector:
    """Build the display blade from its name with the public operators."""
    if name == "1":
        return Multivector.scalar(1.0)
    factors = {"0": e0, "1": e1, "2": e2, "3": e3, "∞": einf}
    out = Multivector.scalar(1.0)
    for ch in name[1:]:
        out = out ^ factors[ch]
    return out


def test_null_basis_coefficients_rebuild_the_multivector() -> None:
    assert len(NULL_NAMES) == 32 and len(set(NULL_NAMES)) == 32
    rng = np.random.default_rng(0)
    A = Multivector(rng.normal(size=32))
    rebuilt = Multivector.zero()
    for name, value in null_coefficients(A.coefficients).items():
        rebuilt = rebuilt + _null_blade(name) * value
    assert rebuilt.isclose(A, atol=1e-12)
    assert null_coefficients((einf * 2.0).coefficients) == {"e∞": 2.0}
    assert null_coefficients(e0.coefficients) == {"e0": 1.0}
