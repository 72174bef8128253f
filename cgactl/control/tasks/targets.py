"""Task targets: conformal entities (from :mod:`cgactl.entities`, or numbers that build them),
normalised, with their Euclidean parameters, optionally translating at a constant velocity.

A moving target is ``E(t) = T E T̃`` with the translator ``T = 1 − ½ (v t) e∞`` (corrected
eq. 18) and ``v`` [m/s]; its rate is the commutator ``Ė = E(t) ×̄ (v e∞)`` (since
``dT/dt = −½ v e∞ T``). Planes carry ``(normal, offset)`` (``n·x = offset`` on the plane),
spheres ``(centre, radius)``, lines ``(point, direction)`` with ``point`` the one closest to
the origin, circles ``(centre, normal, radius)``; the Euclidean twins read those numbers, the
CGA tasks the entity.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl import kernels
from cgactl.conformal import einf
from cgactl.entities.circle import circle_center_radius_normal
from cgactl.entities.duality import ipns_to_opns, opns_to_ipns
from cgactl.entities.line import line, line_plucker
from cgactl.entities.plane import plane, plane_normal_distance
from cgactl.entities.point import as_position
from cgactl.entities.sphere import sphere, sphere_center_radius
from cgactl.errors import DegenerateGeometryError, InvalidInputError
from cgactl.multivector import Multivector
from cgactl.validation import real_number, unit_vector, vector3

FloatArray = NDArray[np.float64]
_ZERO32 = np.zeros(32)


class MovingEntity:
    """An entity (32 coefficients) translating at ``velocity`` [m/s] from its pose at t = 0;
    ``generator`` is v∧e∞ (32 coefficients), the translation's generator."""

    __slots__ = ("entity", "generator", "moving", "velocity")

    def __init__(self, entity: Multivector, velocity: FloatArray) -> None:
        self.entity = np.array(entity.coefficients, dtype=np.float64)
        self.velocity = velocity
        self.moving = bool(np.any(velocity != 0.0))
        self.generator = (Multivector.vector(velocity) * einf).coefficients  # v e∞ = v∧e∞

    def at(self, t: float) -> tuple[FloatArray, FloatArray]:
        """``(E(t), Ė(t))`` as 32 coefficients each."""
        if not self.moving:
            return self.entity, _ZERO32
        shift = (Multivector.vector(self.velocity * t) * einf).coefficients
        T = -0.5 * shift
        T[0] += 1.0
        T_rev = 0.5 * shift
        T_rev[0] += 1.0
        now = kernels.sandwich(T, self.entity, T_rev)
        rate = 0.5 * (kernels.gp(now, self.generator) - kernels.gp(self.generator, now))
        return now, rate


def velocity_vector(value: ArrayLike | None, what: str) -> FloatArray:
    """A finite translation velocity [m/s] (zero when None)."""
    return np.zeros(3) if value is None else np.array(vector3(value, f"{what} velocity"))


def _exclusive(entity: Any, numbers: dict[str, Any], what: str) -> None:
    given = [k for k, v in numbers.items() if v is not None]
    if entity is not None and given:
        raise InvalidInputError(f"{what}: give the entity or {', '.join(numbers)}, not both")
    if entity is None and len(given) != len(numbers):
        missing = [k for k in numbers if numbers[k] is None]
        raise InvalidInputError(f"{what}: needs the entity or {', '.join(missing)}")
    if entity is not None and not isinstance(entity, Multivector):
        raise InvalidInputError(f"{what}: the entity must be a cgactl Multivector, got "
                                f"{type(entity).__name__}")  # fmt: skip


def plane_target(entity: Any, normal: Any, offset: Any, what: str) -> tuple[FloatArray, float]:
    """Unit normal and offset [m] of a plane entity or of ``normal`` + ``offset``."""
    _exclusive(entity, {"normal": normal, "offset": offset}, what)
    if entity is not None:
        return plane_normal_distance(entity)
    n, _ = unit_vector(normal, "normal", what)
    return n, real_number(offset, "offset")


def sphere_target(entity: Any, centre: Any, radius: Any, what: str) -> tuple[FloatArray, float]:
    """Centre [m] and radius > 0 [m] of a sphere entity or of ``centre`` + ``radius``."""
    _exclusive(entity, {"centre": centre, "radius": radius}, what)
    if entity is not None:
        c, rho = sphere_center_radius(entity)
    else:
        c, rho = vector3(centre, "centre"), real_number(radius, "radius")
    if not rho > 0.0:
        raise DegenerateGeometryError(what, f"the sphere radius must be > 0, got {rho}")
    return np.array(c), float(rho)


def line_target(
    entity: Any, point: Any, direction: Any, what: str
) -> tuple[FloatArray, FloatArray]:
    """Unit direction n and moment m [m] of a line entity or of ``point`` + ``direction``."""
    _exclusive(entity, {"point": point, "direction": direction}, what)
    if entity is not None:
        return line_plucker(entity)
    n, _ = unit_vector(direction, "direction", what)
    return n, np.cross(vector3(point, "point"), n)


def line_entity(n: FloatArray, m: FloatArray) -> Multivector:
    """Unit IPNS line of Plücker ``(n, m)``, through its point ``n × m`` closest to the origin."""
    return line(np.cross(n, m), n)


def circle_target(
    entity: Any, centre: Any, normal: Any, radius: Any, what: str
) -> tuple[FloatArray, FloatArray, float]:
    """Centre [m], unit normal and radius > 0 [m] of a circle entity or of the numbers."""
    _exclusive(entity, {"centre": centre, "normal": normal, "radius": radius}, what)
    if entity is not None:
        c, rho, n = circle_center_radius_normal(entity)
        return np.array(c), np.array(n), float(rho)
    c = np.array(vector3(centre, "centre"))
    n, _ = unit_vector(normal, "normal", what)
    rho = real_number(radius, "radius")
    if not rho > 0.0:
        raise DegenerateGeometryError(what, f"the circle radius must be > 0, got {rho}")
    return c, n, float(rho)


def circle_entity(c: FloatArray, n: FloatArray, rho: float) -> Multivector:
    """IPNS circle ``z = s ∧ π`` of the sphere (c, ρ) and the carrier plane (n, n·c)."""
    return sphere(c, rho) ^ plane(n, float(n @ c))


def circle_parts(z: Multivector) -> tuple[Multivector, Multivector]:
    """The carrier plane ``π_z`` (unit, normal along the circle's orientation) and the sphere
    ``s_z`` (weight 1) centred on it with ``z ∝ s_z ∧ π_z``, computed in the algebra:
    ``π_z ∝ (z I⁻¹ ∧ e∞) I`` (the OPNS circle joined with e∞ is the OPNS plane) and, because
    ``s_z·π_z = 0``, ``s_z ∝ ⟨z π_z⟩₁``."""
    pi = opns_to_ipns(ipns_to_opns(z) ^ einf)
    size = float(np.linalg.norm(pi.coefficients[1:4]))
    if size == 0.0:
        raise DegenerateGeometryError("a circle's carrier plane", "z ∧ e∞ vanishes (a line?)")
    pi = pi * (1.0 / size)
    s = (z * pi).grade(1)
    weight = -float((s | einf).coefficients[0])
    if weight == 0.0:
        raise DegenerateGeometryError("a circle's sphere", "its weight is zero")
    return pi, s * (1.0 / weight)


def point_target(entity: Any, what: str) -> FloatArray:
    """Position [m] of a conformal point (any weight) or of a 3-vector."""
    if entity is None:
        raise InvalidInputError(f"{what}: needs a point (a 3-vector or a conformal point)")
    return np.array(as_position(entity, "point"))
