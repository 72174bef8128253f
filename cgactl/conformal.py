"""The conformal model: basis vectors, e0/e∞, pseudoscalars, and the point embedding.

Metric: e1..e4 square to +1, e5 to -1. ``einf = e4 + e5`` and ``e0 = (e5 - e4)/2`` (ERRATA,
eq. 4: the printed e0 = (e4 - e5)/2 gives einf·e0 = +1 and non-null points), so
einf² = e0² = 0 and einf·e0 = -1.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.basis import N_BLADES, blade_index
from cgactl.errors import DegenerateGeometryError, InvalidInputError, NonFiniteError, ShapeError
from cgactl.multivector import PSEUDOSCALAR, Multivector

FloatArray = NDArray[np.float64]


def _blade(name: str) -> Multivector:
    arr = np.zeros(N_BLADES)
    idx, sign = blade_index(name)
    arr[idx] = sign
    return Multivector(arr)


e1 = _blade("e1")
e2 = _blade("e2")
e3 = _blade("e3")
e4 = _blade("e4")
e5 = _blade("e5")
einf = e4 + e5
e0 = (e5 - e4) * 0.5
Ie = _blade("e123")
E = _blade("e45")
I = PSEUDOSCALAR  # e12345
I_INV = -I  # I² = -1


def euclidean_array(x: Any, name: str = "x") -> Any:
    """Validate a 3-vector (numeric or casadi symbols) and return it as an array of 3."""
    if type(x).__module__.startswith("casadi"):
        if x.shape not in ((3, 1), (1, 3)):
            raise ShapeError(name, "(3,)", tuple(x.shape))
        arr = np.empty(3, dtype=object)
        for i in range(3):
            arr[i] = x[i]
        return arr
    arr = np.asarray(x)
    if arr.shape != (3,):
        raise ShapeError(name, "(3,)", tuple(arr.shape))
    if arr.dtype == object:
        for item in arr:
            if not (
                isinstance(item, (int, float, np.number))
                or type(item).__module__.startswith("casadi")
            ) or isinstance(item, bool):
                raise InvalidInputError(
                    f"{name} must be 3 real numbers or casadi symbols, got {type(item).__name__}"
                )
        return arr
    if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
        raise InvalidInputError(f"{name} must be 3 real numbers, got {arr.tolist()!r}")
    arr = arr.astype(np.float64)
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise NonFiniteError(name, int(bad[0]))
    return arr


def up_coefficients(x: FloatArray) -> FloatArray:
    """The 32 coefficients of ``up(x)`` for a float64 3-vector, without checks (hot paths)."""
    c = np.zeros(N_BLADES)
    c[1:4] = x
    half = 0.5 * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
    c[4] = half - 0.5  # ½|x|² (e4 + e5) + ½ (e5 - e4)
    c[5] = half + 0.5
    return c


def up(x: Any) -> Multivector:
    """Conformal point ``x + ½|x|² e∞ + e0`` (eq. 5) of a Euclidean 3-vector ``x`` [m]."""
    v = euclidean_array(x)
    with np.errstate(over="ignore"):  # an overflow is reported below, not warned about
        half_sq = 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if v.dtype != object and not np.isfinite(half_sq):
        with np.errstate(over="ignore"):
            size = float(np.max(np.abs(v)))
        raise NonFiniteError("x", detail=f"½|x|² overflows float64 (max |x_i| = {size:.3g})")
    if v.dtype != object:
        return Multivector.wrap(up_coefficients(v))
    arr = np.zeros(N_BLADES, dtype=object)  # casadi symbols
    arr[1:4] = v
    # ½|x|² (e4 + e5) + ½ (e5 - e4)
    arr[4] = half_sq - 0.5
    arr[5] = half_sq + 0.5
    return Multivector.wrap(arr)


def point_weight(X: Multivector) -> Any:
    """The weight ``-X·e∞`` of a (possibly scaled) conformal point (1 for ``up(x)``)."""
    c = X.coefficients
    # X·einf for the vector part: x4*1 + x5*(-1) with einf = e4 + e5
    with np.errstate(invalid="ignore", over="ignore"):  # callers check the result
        return -(c[4] - c[5])


def down(X: Multivector) -> Any:
    """Euclidean position [m] of a conformal point with any non-zero weight.

    ``down`` reads only the e1..e3 part and the weight, and does not test that ``X`` is null:
    for a sphere ``up(c) - ½ρ² e∞`` (any vector of non-zero weight) it returns the centre
    ``c``. Use :func:`cgactl.normalize_point` to insist on a point, or
    :func:`cgactl.sphere_center_radius` for spheres.

    Raises:
        InvalidInputError: X is not a Multivector.
        DegenerateGeometryError: the weight -X·e∞ is zero (a point at infinity or not a point).
        NonFiniteError: the position overflows float64 (or X has NaN/inf coefficients).
    """
    if not isinstance(X, Multivector):
        raise InvalidInputError(
            f"down() needs a conformal point (cgactl.Multivector), got {type(X).__name__}; "
            "build one with up(x)"
        )
    w = point_weight(X)
    c = X.coefficients
    if not X.is_symbolic:
        scale = max(1.0, float(np.max(np.abs(c[1:6]))))
        if abs(float(w)) <= 1e-12 * scale:
            raise DegenerateGeometryError("a Euclidean point", "its weight -X·e∞ is zero")
        with np.errstate(over="ignore", invalid="ignore"):
            position = np.array(c[1:4] / w, dtype=np.float64)
        bad = np.flatnonzero(~np.isfinite(position))
        if bad.size:
            raise NonFiniteError("down(X)", int(bad[0]), "the position overflows float64")
        return position
    return c[1:4] / w
