"""Lines: IPNS ``L = n Ie - e∞∧m`` (eq. 14 corrected, ERRATA), Plücker ``(n, m)``, ``m = p×n``.

Coefficients: ``n1 e23 + n2 e31 + n3 e12 + m1 e1∞ + m2 e2∞ + m3 e3∞`` (e_i∞ = e_i∧e∞), which
equals ``T_p (n Ie) T̃_p`` for ``T_p = 1 - ½ p e∞``. A unit line (|n| = 1) has ``L² = -1``.
``line_through(a, b)`` is ``opns_to_ipns(up(a)∧up(b)∧e∞) / |b - a|`` (eq. 13): direction
``(b - a)/|b - a|``. Extraction accepts IPNS (grade 2) or OPNS (grade 3) and any positive or
negative scale; a negative scale flips (n, m) together (the same set, opposite orientation).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.basis import NAME_TO_INDEX
from cgactl.conformal import einf, up
from cgactl.entities._common import (
    DEGENERATE_RTOL,
    STRUCTURE_RTOL,
    FloatArray,
    multivector,
    scale_of,
    single_grade,
)
from cgactl.entities.duality import opns_to_ipns
from cgactl.errors import DegenerateGeometryError, InvalidInputError, ShapeError
from cgactl.multivector import Multivector
from cgactl.validation import unit_vector, vector3

_N_SLOTS = ((NAME_TO_INDEX["e23"], 1.0), (NAME_TO_INDEX["e13"], -1.0), (NAME_TO_INDEX["e12"], 1.0))
MOMENT_E4 = tuple(NAME_TO_INDEX[f"e{i}4"] for i in (1, 2, 3))
MOMENT_E5 = tuple(NAME_TO_INDEX[f"e{i}5"] for i in (1, 2, 3))


DIRECTION_INDEX = tuple(idx for idx, _ in _N_SLOTS)
DIRECTION_SIGN = tuple(sign for _, sign in _N_SLOTS)


def plucker_to_blades(plucker: Any) -> NDArray[Any]:
    """The 32 coefficients of ``n Ie − e∞ ∧ m`` for Plücker ``(n, m)`` ``(6,)``, as given (no
    normalisation or checks: the conversion every hot path and the chains use;
    :func:`line_from_plucker` validates). Numbers give float64, casadi symbols an object
    array. A joint's generator ``(ω, v)`` (a screw, not always a line) converts the same way."""
    symbolic = any(type(x).__module__.startswith("casadi") for x in plucker)
    arr: NDArray[Any] = np.zeros(32, dtype=object if symbolic else np.float64)
    for k in range(3):
        arr[DIRECTION_INDEX[k]] = DIRECTION_SIGN[k] * plucker[k]
        arr[MOMENT_E4[k]] = plucker[3 + k]  # m_i e_i∧e∞ = m_i (e_i4 + e_i5)
        arr[MOMENT_E5[k]] = plucker[3 + k]
    return arr


def blades_to_plucker(c: Any) -> NDArray[Any]:
    """Plücker ``(n, m)`` read from the 32 coefficients of a line (or screw) bivector, the
    inverse of :func:`plucker_to_blades`: n from e23, e31, e12 and m_i = ½(c_i4 + c_i5), the
    e_i∞ part (an e_i∧e0 part would show as c_i5 − c_i4 and is not read). No checks. A
    ``(32, n)`` array of n bivectors (e.g. Jacobian columns) gives ``(6, n)`` Plücker rows."""
    out: NDArray[Any] = np.empty((6, *c.shape[1:]), dtype=c.dtype)
    for k in range(3):
        out[k] = DIRECTION_SIGN[k] * c[DIRECTION_INDEX[k]]
        out[3 + k] = 0.5 * (c[MOMENT_E4[k]] + c[MOMENT_E5[k]])
    return out


def plucker_multivector(plucker: Any) -> Multivector:
    """:func:`plucker_to_blades` as a :class:`~cgactl.Multivector` (numbers or casadi)."""
    return Multivector.wrap(plucker_to_blades(plucker))


def _line_from_unit(n: FloatArray, m: FloatArray) -> Multivector:
    return plucker_multivector(np.concatenate([n, m]))


def line(point: Any, direction: Any) -> Multivector:
    """Unit IPNS line through ``point`` [m] along ``direction`` (normalised)."""
    p = vector3(point, "point")
    n, _ = unit_vector(direction, "direction", "a line")
    return _line_from_unit(n, np.cross(p, n))


def line_through(a: Any, b: Any) -> Multivector:
    """Unit IPNS line through points ``a`` and ``b`` [m], directed from a to b (eq. 13).

    Raises:
        DegenerateGeometryError: the points coincide.
    """
    pa, pb = vector3(a, "a"), vector3(b, "b")
    length = float(np.linalg.norm(pb - pa))
    if length <= DEGENERATE_RTOL * max(1.0, float(np.linalg.norm(pa))):
        raise DegenerateGeometryError("a line through 2 points", "the points coincide")
    return opns_to_ipns(up(pa) ^ up(pb) ^ einf) * (1.0 / length)


def line_from_plucker(n: Any, m: Any = None) -> Multivector:
    """Unit IPNS line from Plücker ``(n, m)`` (or one 6-vector ``(n1, n2, n3, m1, m2, m3)``).

    ``n`` is normalised and ``m`` divided by the same length [m].

    Raises:
        DegenerateGeometryError: ``n`` is zero.
        InvalidInputError: ``n·m ≠ 0`` (not a line).
    """
    if m is None:
        six = np.asarray(n)
        if six.shape != (6,):
            raise ShapeError("plucker", "(6,) or n (3,) and m (3,)", tuple(six.shape))
        n, m = six[:3], six[3:]
    unit_n, length = unit_vector(n, "n", "a line from Plücker coordinates")
    moment = vector3(m, "m") / length
    tol = STRUCTURE_RTOL * max(1.0, float(np.linalg.norm(moment)))
    if abs(float(np.dot(unit_n, moment))) > tol:
        raise InvalidInputError(
            f"Plücker coordinates of a line need n·m = 0, got n·m = {np.dot(unit_n, moment):.3g}"
        )
    return _line_from_unit(unit_n, moment)


def line_plucker(L: Multivector) -> tuple[FloatArray, FloatArray]:
    """Unit direction ``n`` and moment ``m = p×n`` [m] of a line (IPNS grade 2 or OPNS grade 3).

    Raises:
        InvalidInputError: the bivector has e0 or e4∧e5 parts (a circle or a point pair), or
            n·m ≠ 0 (a screw, not a line).
        DegenerateGeometryError: the direction part is zero.
    """
    L = multivector(L, "L")
    if single_grade(L, (2, 3), "L", "a line") == 3:
        L = opns_to_ipns(L)
    scale = scale_of(L)
    off = float(np.max(np.abs((einf << L).coefficients)))
    if off > STRUCTURE_RTOL * scale:
        raise InvalidInputError(
            f"L is not a line: e∞⌋L = {off:.3g} is not 0 (a circle or point pair; lines contain e∞)"
        )
    plucker = blades_to_plucker(L.coefficients)
    n, m = plucker[:3], plucker[3:]
    length = float(np.linalg.norm(n))
    if length <= DEGENERATE_RTOL * scale:
        raise DegenerateGeometryError("line direction", "the direction part n Ie is zero")
    n, m = n / length, m / length
    if abs(float(np.dot(n, m))) > STRUCTURE_RTOL * max(1.0, float(np.linalg.norm(m))):
        raise InvalidInputError(
            f"L is not a line: n·m = {np.dot(n, m):.3g} ≠ 0 (a screw); use motor_log for twists"
        )
    return n, m
