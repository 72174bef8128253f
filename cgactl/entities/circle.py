"""Circles: IPNS ``z = s1∧s2`` (two spheres, or a sphere and a plane) and OPNS ``x1∧x2∧x3``
(eq. 12). The constructors return the IPNS form ``opns_to_ipns(x1∧x2∧x3)`` (unnormalised).

For the OPNS blade ``X``: centre ∝ ``X e∞ X``, ``ρ² = X X̂ / (e∞⌋X)²`` (Dorst et al., GA for
Computer Science, ch. 14), carrier plane ``X∧e∞``. The normal is that plane's normal
(see :mod:`cgactl.entities.plane`), so for ``circle_through(x1, x2, x3)`` it points along
``(x2 - x1)×(x3 - x1)``, and for ``circle_from_spheres(s1, s2)`` from the centre of s1 towards
the centre of s2.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cgactl.conformal import down, einf, up
from cgactl.entities._common import (
    DEGENERATE_RTOL,
    STRUCTURE_RTOL,
    FloatArray,
    multivector,
    scale_of,
    single_grade,
    vec3,
)
from cgactl.entities.duality import ipns_to_opns, opns_to_ipns
from cgactl.entities.plane import plane_normal_distance
from cgactl.errors import DegenerateGeometryError
from cgactl.multivector import Multivector


def circle_from_spheres(s1: Multivector, s2: Multivector) -> Multivector:
    """IPNS circle ``s1∧s2`` where two IPNS spheres (or a sphere and a plane) meet.

    Raises:
        DegenerateGeometryError: the spheres do not meet in a real circle (disjoint, tangent,
            concentric or equal).
    """
    a = multivector(s1, "s1")
    b = multivector(s2, "s2")
    single_grade(a, (1,), "s1", "a circle from spheres")
    single_grade(b, (1,), "s2", "a circle from spheres")
    z = a ^ b
    circle_center_radius_normal(z)  # raises when imaginary or degenerate
    return z


def circle_through(x1: Any, x2: Any, x3: Any) -> Multivector:
    """IPNS circle through three points [m]: ``opns_to_ipns(x1∧x2∧x3)`` (eq. 12).

    Raises:
        DegenerateGeometryError: the points are collinear (or two coincide).
    """
    p1, p2, p3 = (vec3(p, f"x{i + 1}") for i, p in enumerate((x1, x2, x3)))
    cross = np.cross(p2 - p1, p3 - p1)
    size = max(float(np.linalg.norm(p2 - p1)), float(np.linalg.norm(p3 - p1)), 1e-300)
    if float(np.linalg.norm(cross)) <= DEGENERATE_RTOL * size**2:
        raise DegenerateGeometryError(
            "a circle through 3 points", "the points are collinear (or two coincide)"
        )
    return opns_to_ipns(up(p1) ^ up(p2) ^ up(p3))


def circle_center_radius_normal(z: Multivector) -> tuple[FloatArray, float, FloatArray]:
    """Centre [m], radius [m] and unit normal of a circle (IPNS grade 2 or OPNS grade 3).

    Raises:
        DegenerateGeometryError: the blade is a line (through e∞) or a flat point, or the
            circle is imaginary (ρ² < 0) or has zero radius.
    """
    z = multivector(z, "z")
    X = ipns_to_opns(z) if single_grade(z, (2, 3), "z", "a circle") == 2 else z
    scale = scale_of(X)
    carrier = X ^ einf
    if scale_of(carrier) <= STRUCTURE_RTOL * scale:
        raise DegenerateGeometryError(
            "circle centre", "X∧e∞ = 0: the blade contains e∞, it is a line (use line_plucker)"
        )
    contraction = einf << X
    denom = float((contraction * contraction).coefficients[0])
    if abs(denom) <= DEGENERATE_RTOL * scale**2:
        raise DegenerateGeometryError("circle radius", "(e∞⌋X)² = 0: not a round")
    rho_sq = float((X * X.involute()).coefficients[0]) / denom
    center = np.asarray(down(X * einf * X), dtype=np.float64)
    if rho_sq <= STRUCTURE_RTOL * max(1.0, float(np.dot(center, center))):
        raise DegenerateGeometryError(
            "circle radius", f"ρ² = {rho_sq:.6g}: the circle is imaginary or a single point"
        )
    normal, _ = plane_normal_distance(opns_to_ipns(carrier))
    return center, float(np.sqrt(rho_sq)), normal
