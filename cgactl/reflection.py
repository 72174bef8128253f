"""Reflection in a plane (paper eq. 16).

``reflect(π, X) = π X̂ π⁻¹`` with X̂ the grade involution: the outermorphism of the point
reflection ``x ↦ -π x π⁻¹ = x - 2(π·x)π⁻¹`` (section 4.2). It maps a point ``up(p)`` to
``up(p')`` with weight +1, an IPNS sphere or plane (grade 1) to the reflected sphere or plane
with its weight kept, and an OPNS blade ``x1∧…∧xk`` to ``x1'∧…∧xk'`` (points in the same
order). The printed eq. 16, ``π Q π⁻¹``, differs by the sign (-1)^grade (the same set).

Orientation: a reflection has determinant -1 and maps I to -I, so for IPNS blades of grade ≥ 2
(lines, circles, point pairs) ``reflect`` keeps the outer-product-of-IPNS-factors orientation:
``line_plucker(reflect(π, L)) = (-n', -m')`` where (n', m') is the line through the reflected
points in the original order. Both describe the same set.
"""

from __future__ import annotations

from cgactl.entities._common import multivector
from cgactl.entities.plane import plane, plane_normal_distance
from cgactl.multivector import Multivector


def reflect(pi: Multivector, X: Multivector) -> Multivector:
    """Reflect ``X`` (any entity or multivector) in the plane ``π`` (IPNS or OPNS, any scale).

    Raises:
        InvalidInputError / DegenerateGeometryError: ``π`` is not a plane.
    """
    normal, distance = plane_normal_distance(pi)
    unit = plane(normal, distance)  # unit planes satisfy π² = 1, so π⁻¹ = π
    X = multivector(X, "X")
    return unit * X.involute() * unit
