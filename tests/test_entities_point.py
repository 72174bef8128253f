"""Points: up(x) and weight normalisation."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import down, e1, einf, up
from cgactl.entities import normalize_point, point, sphere
from cgactl.errors import DegenerateGeometryError, InvalidInputError, NonFiniteError, ShapeError


def test_point_and_normalisation() -> None:
    x = np.array([0.2, -0.4, 1.7])
    assert point(x).isclose(up(x))
    for w in (2.5, -0.01):
        X = normalize_point(up(x) * w)
        assert X.isclose(up(x), atol=1e-12)
        assert float(-(X | einf)) == pytest.approx(1.0, abs=1e-15)
    assert np.allclose(down(normalize_point(up(x) * 7.0)), x, atol=1e-15)


def test_point_errors() -> None:
    with pytest.raises(DegenerateGeometryError, match="infinity"):
        normalize_point(einf)
    with pytest.raises(InvalidInputError, match="not a conformal point"):
        normalize_point(sphere(np.zeros(3), 1.0))
    with pytest.raises(InvalidInputError, match="grade"):
        normalize_point(e1 ^ einf)
    with pytest.raises(ShapeError):
        point([1.0, 2.0])
    with pytest.raises(NonFiniteError):
        point([1.0, np.inf, 2.0])
    with pytest.raises(InvalidInputError):
        normalize_point(np.zeros(3))  # type: ignore[arg-type]
