"""Input checks shared by the entity modules (numeric float64 values only); the generic ones
(vectors, numbers, directions) are :mod:`cgactl.validation`'s."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.basis import GRADES
from cgactl.errors import DegenerateGeometryError, InvalidInputError, NonFiniteError
from cgactl.multivector import Multivector

FloatArray = NDArray[np.float64]

#: Relative tolerance under which a length, area, volume or weight counts as zero.
DEGENERATE_RTOL = 1e-12
#: Relative tolerance for "this multivector has no part of that grade / kind".
STRUCTURE_RTOL = 1e-9


def multivector(value: Any, name: str) -> Multivector:
    """A numeric, finite Multivector, or InvalidInputError / NonFiniteError."""
    if not isinstance(value, Multivector):
        raise InvalidInputError(f"{name} must be a cgactl.Multivector, got {type(value).__name__}")
    if value.is_symbolic:
        raise InvalidInputError(f"{name} has symbolic coefficients; this function is numeric")
    bad = np.flatnonzero(~np.isfinite(value.coefficients))
    if bad.size:
        raise NonFiniteError(name, int(bad[0]))
    return value


def scale_of(value: Multivector) -> float:
    """Largest absolute coefficient (0 for the zero multivector)."""
    return float(np.max(np.abs(value.coefficients)))


def single_grade(value: Multivector, allowed: tuple[int, ...], name: str, what: str) -> int:
    """The one grade of ``value`` (which must be in ``allowed``); errors say what was found."""
    scale = scale_of(value)
    if scale == 0.0:
        raise DegenerateGeometryError(what, f"{name} is the zero multivector")
    present = sorted({int(g) for g in GRADES[np.abs(value.coefficients) > STRUCTURE_RTOL * scale]})
    if len(present) != 1 or present[0] not in allowed:
        forms = " or ".join(str(g) for g in allowed)
        raise InvalidInputError(
            f"{name} must be a blade of grade {forms} for {what}, but it has grades {present}"
        )
    return present[0]


def translated(X: Multivector, a: FloatArray) -> Multivector:
    """``T X T̃`` with ``T = 1 − ½ a e∞`` (corrected eq. 18): the entity X moved by +a [m].

    The constructors through points build their blade from points taken relative to a local
    origin (the first point) and move it back with this translator: the same CGA
    construction, without the cancellation of ½|x|² terms that loses everything far from the
    origin when the blade is built from the original points directly."""
    from cgactl.conformal import einf

    c = X.coefficients
    if not np.any(c[GRADES != 1]):
        # grade 1 (points, spheres, planes): the sandwich in closed form, which keeps full
        # precision: x + β e0 + α e∞ ↦ (x + β a) + β e0 + (α + x·a + ½β|a|²) e∞
        x, beta = c[1:4], float(c[5] - c[4])
        alpha = 0.5 * float(c[4] + c[5])
        x_new = x + beta * a
        alpha_new = alpha + float(x @ a) + 0.5 * beta * float(a @ a)
        out = np.zeros_like(c)
        out[1:4] = x_new
        out[4] = alpha_new - 0.5 * beta  # α e∞ + β e0 = (α − ½β) e4 + (α + ½β) e5
        out[5] = alpha_new + 0.5 * beta
        return Multivector.wrap(out)
    T = 1.0 - 0.5 * (Multivector.vector(a) * einf)
    return T.sandwich(X)
