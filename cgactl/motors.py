"""Rigid motions of G(4,1) (paper section 4): translators, rotors, motors, exp/log, 4×4.

Conventions (ERRATA, docs/conventions.md):

- Translator by +a [m]: ``T = 1 - ½ a e∞`` (eq. 18 corrected; the printed ``1 + ½ a e∞``
  translates by -a). Apply with ``X' = T X T̃``.
- Rotor about the unit axis n through the origin by θ [rad]: ``R = exp(-θ/2 l)`` with
  ``l = n Ie`` (eq. 20), right-handed: ``R e1 R̃ = e2`` for n = e3, θ = π/2.
- Motor about the unit IPNS line L by q [rad]: ``M = exp(-q L/2) = cos(q/2) - sin(q/2) L``
  (eq. 22) = ``T R T̃`` with ``M̃ = T R̃ T̃`` (eq. 21 corrected). Right-handed about the line's
  direction n: the URDF / Pinocchio revolute-joint sign.
- A rigid-motion bivector is ``B = B_e + t∧e∞`` (B_e in e12, e13, e23); ``motor_exp(B)`` is
  its closed-form exponential, ``motor_log`` the inverse on motors with ``<M>_0 ≥ 0``.
- ``compose(A, B) = A B`` applies B first: ``motor_to_matrix(A B) = H_A @ H_B``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import reduce
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.basis import N_BLADES, NAME_TO_INDEX, blade_index
from cgactl.chain import kernels as ck
from cgactl.conformal import down, einf, euclidean_array, up
from cgactl.entities._common import STRUCTURE_RTOL, multivector, scale_of
from cgactl.entities.line import line_from_plucker, line_plucker
from cgactl.errors import InvalidInputError, NonFiniteError, ShapeError
from cgactl.multivector import Multivector
from cgactl.scalars import is_symbol
from cgactl.validation import real_number, rigid_transform, unit_vector

FloatArray = NDArray[np.float64]

_E12, _E13, _E23 = NAME_TO_INDEX["e12"], NAME_TO_INDEX["e13"], NAME_TO_INDEX["e23"]
_EUCLIDEAN_BIVECTORS = np.array([_E12, _E13, _E23])
_INF4 = tuple(NAME_TO_INDEX[f"e{i}4"] for i in (1, 2, 3))
_INF5 = tuple(NAME_TO_INDEX[f"e{i}5"] for i in (1, 2, 3))
_N4, _N5 = NAME_TO_INDEX["e1234"], NAME_TO_INDEX["e1235"]
_N = Multivector.from_blades({"e1234": 1.0, "e1235": 1.0})  # Ie e∞, N² = 0
_SMALL_ANGLE = 1e-3


# Blades (e1..e5 basis) of the motor subalgebra: e_i∞ = e_i4 + e_i5, e123∞ = e1234 + e1235.
_MOTOR_BLADES = (("1",), ("e23",), ("e31",), ("e12",), ("e14", "e15"), ("e24", "e25"),
                 ("e34", "e35"), ("e1234", "e1235"))  # fmt: skip
_MOTOR_INDEX = [[blade_index(n) for n in names] for names in _MOTOR_BLADES]


def motor_coefficients(c: Any) -> list[Any]:
    """The eight motor coefficients of a 32-blade array (e∞ parts read from the e_i4 blade)."""
    return [sign * c[idx] for (idx, sign), *_ in _MOTOR_INDEX]


def motor_multivector(coefficients: Sequence[Any] | NDArray[Any]) -> Multivector:
    """Multivector of an element of the motor subalgebra given by its eight coefficients on
    (1, e23, e31, e12, e1∞, e2∞, e3∞, e123∞) (numbers or casadi expressions)."""
    symbolic = any(type(x).__module__.startswith("casadi") for x in coefficients)
    arr: NDArray[Any] = np.zeros(N_BLADES, dtype=object if symbolic else np.float64)
    for value, blades in zip(coefficients, _MOTOR_INDEX, strict=True):
        for idx, sign in blades:
            arr[idx] = sign * value
    return Multivector.wrap(arr)


def _cos_sin(angle: Any) -> tuple[Any, Any]:
    if is_symbol(angle):
        import casadi

        return casadi.cos(angle), casadi.sin(angle)
    a = real_number(angle, "angle", finite=False)
    if not math.isfinite(a):
        raise NonFiniteError("angle")
    return math.cos(a), math.sin(a)


def _scaled_plus_scalar(scalar: Any, bivector: FloatArray, factor: Any) -> Multivector:
    """``scalar + factor * bivector`` with numeric or symbolic scalar/factor."""
    if is_symbol(scalar) or is_symbol(factor):
        arr = np.zeros(N_BLADES, dtype=object)
        for i in np.flatnonzero(bivector):
            arr[i] = factor * float(bivector[i])
        arr[0] = scalar
        return Multivector(arr)
    out = bivector * float(factor)
    out[0] = float(scalar)
    return Multivector.wrap(out)


def translator(a: Any) -> Multivector:
    """Translator ``1 - ½ a e∞`` moving by +a [m] (eq. 18 corrected); ``a`` may be symbolic."""
    v = euclidean_array(a, "a")
    arr = np.zeros(N_BLADES, dtype=object if v.dtype == object else np.float64)
    arr[0] = 1.0
    for i in range(3):  # a_i e_i∧e∞ = a_i (e_i4 + e_i5)
        arr[_INF4[i]] = -0.5 * v[i]
        arr[_INF5[i]] = -0.5 * v[i]
    return Multivector.wrap(arr)


def rotor(axis: Any, angle: Any) -> Multivector:
    """Rotor ``cos(θ/2) - sin(θ/2) n Ie`` (eq. 20), right-handed by ``angle`` [rad] about
    the unit ``axis`` through the origin; ``angle`` may be a casadi symbol."""
    n, _ = unit_vector(axis, "axis", "a rotor")
    if not is_symbol(angle):
        angle = real_number(angle, "angle", finite=False)
    c, s = _cos_sin(angle * 0.5)
    biv = np.zeros(N_BLADES)
    biv[_E23], biv[_E13], biv[_E12] = n[0], -n[1], n[2]  # n Ie = n1 e23 + n2 e31 + n3 e12
    return _scaled_plus_scalar(c, biv, -s)


def _unit_line(line: Any) -> tuple[Multivector, FloatArray]:
    if isinstance(line, Multivector):
        n, m = line_plucker(line)
    else:
        six = np.asarray(line)
        if six.shape != (6,):
            raise ShapeError("line", "a Multivector or a Plücker 6-vector (n, m)", six.shape)
        n, m = line_plucker(line_from_plucker(six))
    return line_from_plucker(n, m), n


def motor_from_line(line: Any, angle: Any) -> Multivector:
    """Motor ``cos(q/2) - sin(q/2) L`` (eq. 22) rotating by ``angle`` [rad] right-handed
    about ``line`` (IPNS line or Plücker 6-vector, normalised here); angle may be symbolic."""
    unit, _ = _unit_line(line)
    if not is_symbol(angle):
        angle = real_number(angle, "angle", finite=False)
    c, s = _cos_sin(angle * 0.5)
    return _scaled_plus_scalar(c, unit.coefficients, -s)


def screw_motor(line: Any, angle: Any, pitch: float) -> Multivector:
    """Screw motion: rotation by ``angle`` [rad] about ``line`` and translation by
    ``pitch * angle`` [m] along its direction n (``pitch`` in m/rad).

    Equals ``exp(-½(q L + pitch q n e∞))``; the two factors commute."""
    unit, n = _unit_line(line)
    pitch = real_number(pitch, "pitch", finite=False)
    if not math.isfinite(pitch):
        raise NonFiniteError("pitch")
    if not is_symbol(angle):
        angle = real_number(angle, "angle", finite=False)
    c, s = _cos_sin(angle * 0.5)
    rotation = _scaled_plus_scalar(c, unit.coefficients, -s)
    shift = np.empty(3, dtype=object) if is_symbol(angle) else np.empty(3)
    for i in range(3):
        shift[i] = float(pitch) * float(n[i]) * angle
    return rotation * translator(shift)


def _rigid_bivector(B: Multivector) -> tuple[FloatArray, float]:
    """Euclidean part and φ = |B_e| of a rigid-motion bivector, after checks."""
    B = multivector(B, "B")
    scale = scale_of(B)
    if scale == 0.0:
        return B.coefficients[_EUCLIDEAN_BIVECTORS], 0.0
    if set(B.grades(STRUCTURE_RTOL * scale)) - {2}:
        raise InvalidInputError(f"B must be a bivector, it has grades {B.grades()}")
    if scale_of(einf << B) > STRUCTURE_RTOL * scale:
        raise InvalidInputError(
            "B is not a rigid-motion bivector B_e + t∧e∞: it has e0 or e4∧e5 parts "
            "(e∞⌋B ≠ 0), which generate dilations or transversions"
        )
    be = B.coefficients[_EUCLIDEAN_BIVECTORS]
    with np.errstate(over="ignore"):  # an overflowing angle is reported by the caller
        return be, float(np.linalg.norm(be))


def _sinc_and_g(phi: float) -> tuple[float, float]:
    """``sin φ/φ`` and ``g = (φ cos φ - sin φ)/φ³`` with their series near 0."""
    if phi < _SMALL_ANGLE:
        p2 = phi * phi
        return 1.0 - p2 / 6.0 + p2 * p2 / 120.0, -1.0 / 3.0 + p2 / 30.0
    return math.sin(phi) / phi, (phi * math.cos(phi) - math.sin(phi)) / phi**3


def motor_exp(B: Multivector) -> Multivector:
    """Closed-form ``exp(B)`` of a rigid-motion bivector ``B = B_e + t∧e∞``.

    With ``B² = -φ² + 2h N`` (N = Ie e∞, N² = 0, N commutes with B):
    ``exp(B) = cos φ + h sinc(φ) N + sinc(φ) B - h g(φ) B N``, ``g = (φ cos φ - sin φ)/φ³``.
    For a unit line L, ``motor_exp(-q/2 L) = cos(q/2) - sin(q/2) L``.

    Raises:
        InvalidInputError: B is not a bivector of that form.
    """
    _, phi = _rigid_bivector(B)
    h = 0.5 * float((B * B).coefficients[_N4])
    if not (math.isfinite(phi) and math.isfinite(h)):
        raise NonFiniteError(
            "motor_exp(B)", detail="B is too large: its angle or pitch overflows float64"
        )
    sinc, g = _sinc_and_g(phi)
    out = B * sinc + _N * (h * sinc) - (B * _N) * (h * g)
    out.coefficients[0] += math.cos(phi)
    return out


def _check_motor(M: Multivector, name: str = "M") -> Multivector:
    """Normalise a rigid motor to ``M M̃ = 1`` or raise if it is not one."""
    M = multivector(M, name)
    scale = scale_of(M)
    norm = M * ~M
    n0 = float(norm.coefficients[0])
    rest = float(np.max(np.abs(norm.coefficients[1:])))
    if n0 <= 0.0 or rest > STRUCTURE_RTOL * max(n0, scale**2):
        raise InvalidInputError(
            f"{name} is not a motor: M M̃ = {n0:.3g} + (non-scalar parts up to {rest:.3g}); "
            "a motor needs M M̃ = 1"
        )
    Mn = M * (1.0 / math.sqrt(n0))
    size = max(1.0, scale_of(Mn))
    moved = Mn.sandwich(einf) - einf
    if scale_of(moved) > STRUCTURE_RTOL * size**2 or set(Mn.grades(STRUCTURE_RTOL * size)) - {
        0,
        2,
        4,
    }:
        raise InvalidInputError(
            f"{name} is not a rigid motor: it is odd or does not fix e∞ (M e∞ M̃ ≠ e∞)"
        )
    return Mn


def motor_log(M: Multivector) -> Multivector:
    """Bivector ``B = B_e + t∧e∞`` of the shortest screw with ``motor_exp(B) = ±M``.

    ``M`` is first normalised to ``M M̃ = 1`` and its sign chosen so that ``<M>_0 ≥ 0``
    (M and -M are the same rigid motion), so the rotation angle ``2|B_e|`` is in [0, π].
    ``motor_log(motor_from_line(L, q)) = -q L/2`` for |q| ≤ π.

    Raises:
        InvalidInputError: M is not a rigid motor.
    """
    Mn = _check_motor(M)
    if Mn.coefficients[0] < 0.0:
        Mn = -Mn
    c = Mn.coefficients
    phi = math.atan2(float(np.linalg.norm(c[_EUCLIDEAN_BIVECTORS])), float(c[0]))
    sinc, g = _sinc_and_g(phi)
    h = float(c[_N4]) / sinc
    euclid = np.zeros(N_BLADES)
    euclid[_EUCLIDEAN_BIVECTORS] = c[_EUCLIDEAN_BIVECTORS] / sinc
    b_e = Multivector.wrap(euclid)
    infinite = Mn.grade(2)  # a fresh array
    infinite.coefficients[_EUCLIDEAN_BIVECTORS] = 0.0
    t_inf = (infinite + (b_e * _N) * (h * g)) * (1.0 / sinc)
    return b_e + t_inf.grade(2)


def motor_to_matrix(M: Multivector) -> FloatArray:
    """4×4 homogeneous transform of a rigid motor (``X' = M X M̃``): the motor normalised, then
    its eight coefficients through the compiled rigid map the chains use.

    Raises:
        InvalidInputError: M is not a rigid motor.
    """
    c = motor_coefficients(_check_motor(M).coefficients)
    out = np.empty((4, 4))
    ck.write_pose((c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]), out)
    return out


def motor_from_matrix(H: Any) -> Multivector:
    """Rigid motor ``T R`` (``<M>_0 ≥ 0``) of a 4×4 homogeneous transform.

    Raises:
        ShapeError, NonFiniteError: H is not a finite 4×4 array.
        InvalidInputError: the rotation block is not orthonormal with det +1 (tolerance
            1e-9), or the last row is not (0, 0, 0, 1).
    """
    m = ck.motor_from_pose(rigid_transform(H, "H"))
    return motor_multivector(m if m[0] >= 0.0 else [-x for x in m])


def apply(M: Multivector, X: Any) -> Any:
    """Apply motor (or any versor) ``M``: ``M X M̃`` for a multivector ``X`` (any entity);
    for positions (3,) or (N, 3) [m] returns the moved positions (a symbolic motor takes
    one (3,) position and returns its symbolic image)."""
    if not isinstance(M, Multivector):
        raise InvalidInputError(f"M must be a cgactl.Multivector (a motor), got {type(M).__name__}")
    if isinstance(X, Multivector):
        return M.sandwich(X)
    if M.is_symbolic:  # symbolic motor: positions come back as an object array of symbols
        return down(M.sandwich(up(X)))
    raw = np.asarray(X)
    if raw.dtype.kind not in "fiu":
        raise InvalidInputError(f"X must be a Multivector or real positions, got {X!r}")
    pts = raw.astype(np.float64)
    if pts.shape == (3,):
        return np.asarray(down(M.sandwich(up(pts))), dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ShapeError("X", "a Multivector, (3,) or (N, 3)", tuple(pts.shape))
    if not np.all(np.isfinite(pts)):
        raise NonFiniteError("X")
    try:
        H = motor_to_matrix(M)
    except InvalidInputError:  # another versor (a reflection e1, ...): point by point as for (3,)
        return np.array([down(M.sandwich(up(p))) for p in pts], dtype=np.float64).reshape(-1, 3)
    return np.asarray(pts @ H[:3, :3].T + H[:3, 3], dtype=np.float64)


def compose(*motors: Multivector) -> Multivector:
    """Product ``M1 M2 … Mn``: applies Mn first and M1 last (like ``H1 @ H2 @ … @ Hn``)."""
    if not motors:
        raise InvalidInputError("compose needs at least one motor")
    for i, M in enumerate(motors):
        if not isinstance(M, Multivector):
            raise InvalidInputError(
                f"compose argument {i} must be a motor (cgactl.Multivector), got {type(M).__name__}"
            )
        if not M.is_symbolic:
            _check_motor(M, f"compose argument {i}")
    return reduce(lambda a, b: a * b, motors)
