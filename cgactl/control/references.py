"""Task references with analytic derivatives: the paper's eq. 46 circle and section 7.2 hip paths.

A *reference* is any object with ``sample(t) -> ReferenceSample``. Positions are in the model's
length unit (metres for the arm, the paper's scene units for the biped), times in seconds,
directions are unit 3-vectors.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.errors import (
    InvalidInputError,
    NonFiniteError,
    ShapeError,
    UnknownNameError,
)
from cgactl.validation import real_number, rigid_transform, unit_vector, vector3

FloatArray = NDArray[np.float64]

#: Tolerance on |n_ref| - 1 and on n_ref·ṅ_ref (relative to max(1, |ṅ_ref|)).
UNIT_TOL = 1e-9


@dataclass(frozen=True)
class ReferenceSample:
    """The reference at one instant.

    Attributes:
        t: time [s].
        position: ``(3,)`` target point x_ref [length unit].
        velocity: ``(3,)`` its derivative ẋ_ref [length/s].
        direction: ``(3,)`` unit target direction n_ref (|n_ref| = 1 within 1e-9).
        direction_rate: ``(3,)`` its derivative ṅ_ref [1/s], orthogonal to n_ref.

    Raises ``NonFiniteError`` (naming ``t``) if any entry is NaN or inf, ``ShapeError`` /
    ``InvalidInputError`` for wrong shapes or non-numbers, and ``InvalidInputError`` when
    n_ref is not unit or ṅ_ref·n_ref ≠ 0 (a non-unit n_ref would make the orientation error
    n - n_ref never vanish while the angle between them does).
    """

    t: float
    position: FloatArray
    velocity: FloatArray
    direction: FloatArray
    direction_rate: FloatArray

    def __post_init__(self) -> None:
        if isinstance(self.t, (bool, np.bool_)) or not isinstance(
            self.t, (int, float, np.integer, np.floating)
        ):
            raise InvalidInputError(
                f"reference sample time t must be a real number, got {self.t!r}"
            )
        for name in ("position", "velocity", "direction", "direction_rate"):
            arr = np.array(vector3(getattr(self, name), name, finite=False))
            object.__setattr__(self, name, arr)
        stacked = np.concatenate(
            [self.position, self.velocity, self.direction, self.direction_rate]
        )
        finite = np.isfinite(stacked)
        if not (finite.all() and np.isfinite(self.t)):
            bad = None if finite.all() else int(np.flatnonzero(~finite)[0])
            names = ("position", "velocity", "direction", "direction_rate")
            detail = f"{names[bad // 3]}[{bad % 3}]" if bad is not None else "t"
            raise NonFiniteError(
                f"reference sample at t = {self.t!r}",
                bad,
                f"bad entry {detail}; check the reference function near this time",
            )
        norm = float(np.linalg.norm(self.direction))
        if abs(norm - 1.0) > UNIT_TOL:
            raise InvalidInputError(
                f"reference direction at t = {self.t!r} must be a unit vector, got "
                f"{self.direction.tolist()} with norm {norm:.12g}; normalise it (and its rate)"
            )
        along = float(np.dot(self.direction, self.direction_rate))
        if abs(along) > UNIT_TOL * max(1.0, float(np.linalg.norm(self.direction_rate))):
            raise InvalidInputError(
                f"reference direction_rate at t = {self.t!r} must be orthogonal to the unit "
                f"direction (d/dt |n| = 0), got n·ṅ = {along:.3g}"
            )

    @property
    def line(self) -> FloatArray:
        """``(6,)`` Plücker coordinates ``(n, p × n)`` of the line through x_ref along n_ref."""
        return np.concatenate([self.direction, np.cross(self.position, self.direction)])

    @property
    def line_rate(self) -> FloatArray:
        """``(6,)`` derivative of :attr:`line`: ``(ṅ, ṗ × n + p × ṅ)``."""
        moment_rate = np.cross(self.velocity, self.direction) + np.cross(
            self.position, self.direction_rate
        )
        return np.concatenate([self.direction_rate, moment_rate])


def check_sample(ref: object) -> ReferenceSample:
    """``ref`` if it is a :class:`ReferenceSample`, else InvalidInputError naming its type."""
    if not isinstance(ref, ReferenceSample):
        raise InvalidInputError(
            f"ref must be a ReferenceSample (what reference.sample(t) returns, e.g. "
            f"CircleReference().sample(t)), got {type(ref).__name__}"
        )
    return ref


class Reference(Protocol):
    """Anything that yields a :class:`ReferenceSample` for a time t [s]."""

    def sample(self, t: float) -> ReferenceSample: ...


def _direction(value: ArrayLike) -> FloatArray:
    """The unit tool direction of a reference (DegenerateGeometryError for a zero vector)."""
    return unit_vector(value, "direction", "a reference direction")[0]


_ZERO3 = np.zeros(3)


@dataclass(frozen=True)
class SetPoint:
    """A constant target: position [length unit] and unit direction, zero derivatives."""

    position: FloatArray
    direction: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, -1.0]))

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", np.array(vector3(self.position, "position")))
        object.__setattr__(self, "direction", _direction(self.direction))

    def sample(self, t: float) -> ReferenceSample:
        """The constant sample at time t [s]."""
        return ReferenceSample(float(t), self.position, _ZERO3, self.direction, _ZERO3)


_PLANES = {"xy": (0, 1), "yz": (1, 2), "zx": (2, 0), "xz": (0, 2), "yx": (1, 0), "zy": (2, 1)}


@dataclass(frozen=True)
class CircleReference:
    """A circle traced at angular rate ω, with a fixed tool direction (paper eq. 46).

    ``x(t) = centre + radius (cos(ωt + phase) a + sin(ωt + phase) b)`` where ``a, b`` are the
    unit axes named by ``plane`` (``"yz"``: a = ŷ, b = ẑ). The defaults are eq. 46:
    ``[0.75, 0.45 cos 2t, 0.75 + 0.45 sin 2t]`` with direction ``[0, 0, -1]``.

    Attributes: centre [m], radius [m], omega [rad/s], plane, phase [rad], direction (unit).
    """

    centre: FloatArray = field(default_factory=lambda: np.array([0.75, 0.0, 0.75]))
    radius: float = 0.45
    omega: float = 2.0
    plane: str = "yz"
    phase: float = 0.0
    direction: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, -1.0]))

    def __post_init__(self) -> None:
        if self.plane not in _PLANES:
            raise UnknownNameError("circle plane", str(self.plane), list(_PLANES))
        object.__setattr__(self, "centre", np.array(vector3(self.centre, "centre")))
        object.__setattr__(self, "direction", _direction(self.direction))
        for name in ("radius", "omega", "phase"):
            object.__setattr__(self, name, real_number(getattr(self, name), name))

    def sample(self, t: float) -> ReferenceSample:
        """Position and velocity on the circle at time t [s]."""
        ia, ib = _PLANES[self.plane]
        angle = self.omega * t + self.phase
        c, s = np.cos(angle), np.sin(angle)
        pos = self.centre.copy()
        pos[ia] += self.radius * c
        pos[ib] += self.radius * s
        vel = np.zeros(3)
        vel[ia] = -self.radius * self.omega * s
        vel[ib] = self.radius * self.omega * c
        return ReferenceSample(float(t), pos, vel, self.direction, _ZERO3)


@dataclass(frozen=True)
class BipedHipReference:
    """Sinusoidal pelvis (hip-centre) paths of section 7.2, in the paper's scene units.

    ``x(t) = offset + Σ_i amplitude_i · f_i(ω_i t)`` per axis, where each axis term is
    ``amplitude * sin(ω t)`` or ``amplitude * cos(ω t)`` (``kinds`` holds ``"sin"``/``"cos"``).
    Use :meth:`vertical`, :meth:`lateral` and :meth:`elliptical` for x_ref, x_ref1, x_ref2.
    """

    offset: FloatArray
    amplitude: FloatArray
    omega: FloatArray
    kinds: tuple[str, str, str] = ("sin", "sin", "sin")
    direction: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))

    def __post_init__(self) -> None:
        for name in ("offset", "amplitude", "omega"):
            object.__setattr__(self, name, np.array(vector3(getattr(self, name), name)))
        object.__setattr__(self, "direction", _direction(self.direction))
        if len(self.kinds) != 3:
            raise ShapeError("kinds", "3 of 'sin'/'cos'", (len(self.kinds),))
        for kind in self.kinds:
            if kind not in ("sin", "cos"):
                raise UnknownNameError("hip reference term", kind, ["sin", "cos"])

    @classmethod
    def vertical(cls) -> BipedHipReference:
        """x_ref = [0.3238, 4.2 − 0.3 sin(0.5πt), 1.1]: raise and lower the hip."""
        return cls(
            np.array([0.3238, 4.2, 1.1]), np.array([0.0, -0.3, 0.0]), np.full(3, 0.5 * np.pi)
        )

    @classmethod
    def lateral(cls) -> BipedHipReference:
        """x_ref1 = [0.32, 4, 1.1 − 0.4 sin 2t]: sway sideways (0.32 as printed)."""
        return cls(np.array([0.32, 4.0, 1.1]), np.array([0.0, 0.0, -0.4]), np.full(3, 2.0))

    @classmethod
    def elliptical(cls) -> BipedHipReference:
        """x_ref2 = [0.32, 4 − 0.2 cos 2t, 1.1 − 0.2 sin 2t]: a circle in the y-z plane."""
        return cls(
            np.array([0.32, 4.0, 1.1]),
            np.array([0.0, -0.2, -0.2]),
            np.full(3, 2.0),
            ("sin", "cos", "sin"),
        )

    def sample(self, t: float) -> ReferenceSample:
        """Hip position and velocity at time t [s]."""
        phase = self.omega * t
        is_sin = np.array([k == "sin" for k in self.kinds])
        value = np.where(is_sin, np.sin(phase), np.cos(phase))
        rate = np.where(is_sin, np.cos(phase), -np.sin(phase)) * self.omega
        pos = self.offset + self.amplitude * value
        vel = self.amplitude * rate
        return ReferenceSample(float(t), pos, vel, self.direction, _ZERO3)


def _motion_fields(reference: Any, numbers: tuple[str, ...]) -> None:
    """Validate and normalise a reference that moves along an axis: centre [length], unit
    axis and tool direction, and the named real numbers."""
    object.__setattr__(reference, "centre", np.array(vector3(reference.centre, "centre")))
    axis = unit_vector(reference.axis, "axis", "a reference axis")[0]
    object.__setattr__(reference, "axis", axis)
    object.__setattr__(reference, "direction", _direction(reference.direction))
    for name in numbers:
        object.__setattr__(reference, name, real_number(getattr(reference, name), name))


@dataclass(frozen=True)
class OscillationReference:
    """``x(t) = centre + amplitude · sin(ω t) · axis`` with a fixed unit tool direction."""

    centre: FloatArray
    axis: FloatArray
    amplitude: float
    omega: float
    direction: FloatArray

    def __post_init__(self) -> None:
        _motion_fields(self, ("amplitude", "omega"))

    def sample(self, t: float) -> ReferenceSample:
        """Position and velocity at t [s]."""
        s, c = np.sin(self.omega * t), np.cos(self.omega * t)
        position = self.centre + self.amplitude * s * self.axis
        velocity = self.amplitude * self.omega * c * self.axis
        return ReferenceSample(float(t), position, velocity, self.direction, np.zeros(3))


@dataclass(frozen=True)
class OutAndBackReference:
    """``x(t) = centre + amplitude · sin²(π t / period) · axis`` for t < period, then centre.

    Out along ``axis`` and back once, then hold (C¹: the velocity is continuous)."""

    centre: FloatArray
    axis: FloatArray
    amplitude: float
    period: float
    direction: FloatArray

    def __post_init__(self) -> None:
        _motion_fields(self, ("amplitude", "period"))
        if not self.period > 0.0:
            raise InvalidInputError(f"period must be > 0 s, got {self.period}")

    def sample(self, t: float) -> ReferenceSample:
        """Position and velocity at t [s]."""
        if t < self.period:
            phase = np.pi * t / self.period
            offset = self.amplitude * np.sin(phase) ** 2
            rate = self.amplitude * (np.pi / self.period) * np.sin(2.0 * phase)
        else:
            offset, rate = 0.0, 0.0
        position = self.centre + offset * self.axis
        return ReferenceSample(float(t), position, rate * self.axis, self.direction, np.zeros(3))


@dataclass(frozen=True)
class CallableReference:
    """Wrap ``fn(t) -> (position, velocity, direction, direction_rate)`` as a reference.

    The direction must be unit and its rate orthogonal to it (``InvalidInputError``
    otherwise, see :class:`ReferenceSample`); non-finite output raises ``NonFiniteError``
    naming t.
    """

    fn: Callable[[float], Any]

    def sample(self, t: float) -> ReferenceSample:
        """Call ``fn(t)`` and validate its four 3-vectors."""
        out = self.fn(float(t))
        if isinstance(out, ReferenceSample):
            return out
        try:
            position, velocity, direction, direction_rate = out
        except (TypeError, ValueError) as exc:
            raise ShapeError(
                "CallableReference output", "(position, velocity, direction, rate)", str(exc)
            ) from exc
        return ReferenceSample(float(t), position, velocity, direction, direction_rate)


@dataclass(frozen=True)
class TransformedReference:
    """``reference`` expressed through the rigid transform ``T`` (4×4): x' = R x + p."""

    reference: Reference
    T: FloatArray

    def sample(self, t: float) -> ReferenceSample:
        """The wrapped sample with points mapped by T and vectors rotated by its R."""
        s = self.reference.sample(t)
        R, p = self.T[:3, :3], self.T[:3, 3]
        return ReferenceSample(
            s.t, R @ s.position + p, R @ s.velocity, R @ s.direction, R @ s.direction_rate
        )


def transformed(reference: Reference, T: ArrayLike) -> TransformedReference:
    """Map a reference through the 4×4 rigid transform T (points: R x + p, vectors: R v)."""
    return TransformedReference(reference, rigid_transform(T, "T"))


def in_base_frame(reference: Reference, base_in_world: ArrayLike) -> TransformedReference:
    """Express a world-frame reference in a chain's base frame (applies base_in_world⁻¹)."""
    B = rigid_transform(base_in_world, "base_in_world")
    inv = np.eye(4)
    inv[:3, :3] = B[:3, :3].T
    inv[:3, 3] = -B[:3, :3].T @ B[:3, 3]
    return TransformedReference(reference, inv)
