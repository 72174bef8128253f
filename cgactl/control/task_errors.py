"""Tracking errors of section 6, in CGA (Multivectors) and as the equivalent fast numpy path.

Position (eq. 29, ERRATA): ``ε_p = (x_ref ∧ x'_p)·e∞`` with conformal points and ``·`` the
Hestenes inner product equals ``x'_p − x_ref + ½(|x'_p|² − |x_ref|²) e∞``: its Euclidean part is
the position error ``x'_p − x_ref`` (no e0 part, so it is not itself a conformal point).

Orientation (eq. 38, ``ε_L = L'_p − L_ref``) in two modes (ERRATA, section 7):

- ``"direction"``: ``e_o = n − n_ref`` (3 rows), Jacobian ``J_n = J_L[:3]``, rate ``ṅ_ref``;
- ``"line"``: all six Plücker coordinates against the line through x_ref(t) along n_ref,
  Jacobian ``J_L``, rate ``line_rate = (ṅ_ref, ẋ_ref × n_ref + x_ref × ṅ_ref)``.

The position control law in CGA (ERRATA eq. 31) is
``u₁ = −J_x⁺ [(x_ref ∧ (k₁ ε_p − ẋ_ref))·e∞]``; the printed form
``−J_x⁺ [(ẋ_ref ∧ (k₁ ε_p))·e∞]`` is identically zero (:func:`printed_eq31_command`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

from cgactl import kernels
from cgactl.conformal import E, einf, up, up_coefficients
from cgactl.entities.line import blades_to_plucker, plucker_multivector, plucker_to_blades
from cgactl.errors import UnknownNameError
from cgactl.multivector import Multivector

FloatArray = NDArray[np.float64]
OrientationMode = Literal["direction", "line"]
ORIENTATION_MODES = ("direction", "line")


def orientation_angle(direction: FloatArray, ref_direction: FloatArray) -> FloatArray:
    """Angle [rad] between unit directions (robust atan2 form); works on ``(..., 3)``."""
    cross = np.linalg.norm(np.cross(direction, ref_direction), axis=-1)
    dot = np.sum(direction * ref_direction, axis=-1)
    return np.asarray(np.arctan2(cross, dot), dtype=np.float64)


# ------------------------------------------------------------------ CGA path (Multivectors)
def position_error_cga(position: FloatArray, ref_position: FloatArray) -> Multivector:
    """Eq. 29 with Multivectors: ``(up(x_ref) ∧ up(x'_p)) | e∞`` (a grade-1 multivector)."""
    return (up(ref_position) ^ up(position)) | einf


def euclidean_part(mv: Multivector) -> FloatArray:
    """The e1, e2, e3 coefficients of a multivector (``(ε∧E)E`` for a vector ε, eq. 35)."""
    return np.array(mv.coefficients[1:4], dtype=np.float64)


def position_lyapunov_cga(position: FloatArray, ref_position: FloatArray) -> float:
    """Corrected eq. 35: ``V_p = ½ |(ε_p ∧ E) E|²`` with E = e4e5 (= ½|x'_p − x_ref|²)."""
    eps = position_error_cga(position, ref_position)
    euclid = (eps ^ E) * E
    return 0.5 * float((euclid * euclid).coefficients[0])


def position_command_cga(
    position: FloatArray, ref_position: FloatArray, ref_velocity: FloatArray, k1: float
) -> FloatArray:
    """Corrected eq. 31 before J_x⁺: Euclidean part of ``−[(x_ref ∧ (k₁ε_p − ẋ_ref))·e∞]``.

    Equals the task velocity ``ẋ_ref − k₁ (x'_p − x_ref)`` [length/s].
    """
    eps = position_error_cga(position, ref_position)
    inner = eps * k1 - Multivector.vector(ref_velocity)
    return -euclidean_part((up(ref_position) ^ inner) | einf)


def printed_eq31_command(
    position: FloatArray, ref_position: FloatArray, ref_velocity: FloatArray, k1: float
) -> FloatArray:
    """Eq. 31 as printed, before J_x⁺: ``−[(ẋ_ref ∧ (k₁ ε_p))·e∞]`` (all five e1..e5 rows).

    It is identically zero because ẋ_ref·e∞ = 0 and ε_p·e∞ = 0 (ERRATA); kept to show it.
    """
    eps = position_error_cga(position, ref_position)
    cmd = -((Multivector.vector(ref_velocity) ^ (eps * k1)) | einf)
    return np.array(cmd.coefficients[1:6], dtype=np.float64)


# ------------------------------------------------------------------ CGA path, per step
# The same algebra as the Multivector functions above, run directly on 32-coefficient arrays
# with the compiled product kernels (no Multivector objects per step): a few µs per step.
_EINF = einf.coefficients


def position_error_cga_fast(position: FloatArray, ref_position: FloatArray) -> FloatArray:
    """Eq. 29, ``(up(x_ref) ∧ up(x'_p))·e∞``, on coefficient arrays: its e1..e3 part [m].

    The full grade-1 result (with its e∞ part) is :func:`position_error_cga`; tests hold the
    two equal."""
    eps = kernels.inner(
        kernels.outer(up_coefficients(ref_position), up_coefficients(position)), _EINF
    )
    return np.array(eps[1:4])


def orientation_error_cga_fast(mode: str, line: FloatArray, ref_line: FloatArray) -> FloatArray:
    """Eq. 38, ``ε_L = L'_p − L_ref`` as a bivector difference, read back as Plücker rows."""
    plucker = blades_to_plucker(plucker_to_blades(line) - plucker_to_blades(ref_line))
    if mode == "direction":
        return plucker[:3]
    if mode == "line":
        return plucker
    raise UnknownNameError("orientation mode", mode, ORIENTATION_MODES)


def orientation_error_cga(mode: str, line: FloatArray, ref_line: FloatArray) -> FloatArray:
    """Eq. 38 with Multivectors, ``ε_L = L'_p − L_ref``, read back as Plücker coefficients."""
    eps = blades_to_plucker(
        (plucker_multivector(line) - plucker_multivector(ref_line)).coefficients
    )
    if mode == "direction":
        return eps[:3]
    if mode == "line":
        return eps
    raise UnknownNameError("orientation mode", mode, ORIENTATION_MODES)


def orientation_lyapunov(e_o: FloatArray) -> float:
    """Corrected eq. 42: ``V_o = ½ ‖ε_o‖²`` on the coefficients (ε_L² is not positive)."""
    return 0.5 * float(e_o @ e_o)
