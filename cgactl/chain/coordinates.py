"""Chain coordinates, the screws they drive, and their map to Pinocchio's configuration vector.

:func:`cgactl.chain.from_pinocchio.chain_path` finds a :class:`ChainPath` in a Pinocchio model
(its screws and :class:`Coordinate` s); :class:`PinocchioMap` converts chain coordinates ↔
Pinocchio's q (continuous joints as (cos, sin), spherical ones as quaternions, …) and chain
rates → Pinocchio velocities; :class:`PinocchioMapped` gives a chain ``to_pinocchio_q`` /
``from_pinocchio_q`` through it. Nothing here imports pinocchio.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.joint_types import JointCoding
from cgactl.errors import InvalidInputError
from cgactl.validation import real_array

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Coordinate:
    """One chain coordinate: its ``name``, the Pinocchio joint that owns it (``joint_id``,
    ``joint``) and which screw of that joint (``part``), its limits [rad or m, rad/s or m/s]
    and ``idx_v``, its column in Pinocchio's velocity vector."""

    name: str
    joint_id: int
    joint: str
    part: int
    lower: float
    upper: float
    velocity_limit: float
    idx_q: int
    idx_v: int


@dataclass(frozen=True)
class Screw:
    """One one-dof screw of the chain (chain order): ``kind`` revolute | prismatic | helical,
    ``column`` of Pinocchio's joint Jacobian ``data.J`` holding its twist, ``sign`` (the
    factor on that column: -1 against the tree, and 1/scaling for a mimic joint, whose
    column Pinocchio scales), the chain ``coordinate`` (index) that drives it and the
    ``scale`` (the mimic multiplier; 1 otherwise)."""

    name: str
    joint_id: int
    kind: str
    column: int
    sign: float
    coordinate: int
    scale: float


@dataclass(frozen=True)
class JointOnPath:
    """A Pinocchio joint whose configuration the chain coordinates set: ``joint_id``,
    ``name``, its ``coding`` (screws and q/v maps), ``idx_q``/``idx_v`` in Pinocchio's
    vectors and the chain coordinate of each of its screws (joint order)."""

    joint_id: int
    name: str
    coding: JointCoding
    idx_q: int
    idx_v: int
    coordinates: tuple[int, ...]


@dataclass(frozen=True)
class ChainPath:
    """The screws from the base frame to the tip frame and the coordinates that drive them."""

    screws: tuple[Screw, ...]
    coordinates: tuple[Coordinate, ...]
    joints: tuple[JointOnPath, ...]
    tip: int
    base: int

    @property
    def coupled(self) -> bool:
        """Whether some coordinate drives a screw other than its own (a mimic joint)."""
        return len(self.screws) != len(self.coordinates) or any(
            s.coordinate != k or s.scale != 1.0 for k, s in enumerate(self.screws)
        )


@dataclass(frozen=True)
class PinocchioMap:
    """Chain coordinates ↔ a Pinocchio configuration vector of ``nq`` entries, and chain
    coordinate rates → Pinocchio velocity (``velocity_basis``)."""

    joints: tuple[JointOnPath, ...]
    neutral: FloatArray
    coordinates: tuple[Coordinate, ...] = ()

    @property
    def nq(self) -> int:
        return int(self.neutral.shape[0])

    @property
    def identity_basis(self) -> bool:
        """True when Pinocchio's velocity of every chain joint is the chain coordinate rate."""
        return all(j.coding.identity_basis for j in self.joints)

    def to_pinocchio(self, q: Any, q_full: Any = None, only: Any = None) -> FloatArray:
        """Pinocchio q from chain q ``(dof,)``; other joints from ``q_full`` (default neutral).
        ``only``: a collection of coordinate indices; joints with none of them keep their
        ``q_full`` entries."""
        if q_full is None:
            out = self.neutral.copy()
        else:
            out = np.array(real_array(q_full, "q_full", (self.nq,), expected=f"({self.nq},)"))
        for joint in self.joints:
            if only is not None and not set(joint.coordinates) & set(only):
                continue
            coding = joint.coding
            if coding.nq == 1:
                out[joint.idx_q] = q[joint.coordinates[0]]
            else:
                values = np.array([q[c] for c in joint.coordinates])
                out[joint.idx_q : joint.idx_q + coding.nq] = coding.to_q(values)
        return out

    def from_pinocchio(self, q_pin: Any) -> FloatArray:
        """Chain q from a Pinocchio q ``(nq,)`` (θ = atan2(sin, cos) for continuous joints,
        Euler angles for spherical joints)."""
        arr = real_array(q_pin, "q_pin", (self.nq,), expected=f"({self.nq},)")
        out = np.empty(len(self.coordinates))
        for joint in self.joints:
            coding = joint.coding
            if coding.nq == 1:
                out[joint.coordinates[0]] = arr[joint.idx_q]
            else:
                values = coding.from_q(arr[joint.idx_q : joint.idx_q + coding.nq])
                out[list(joint.coordinates)] = values
        return out

    @property
    def columns(self) -> tuple[int, ...]:
        """Pinocchio velocity indices the chain's Jacobian is made of (see velocity_basis)."""
        if self.identity_basis:
            return tuple(c.idx_v for c in self.coordinates)
        return tuple(j.idx_v + r for j in self.joints for r in range(j.coding.nv))

    def velocity_basis(self, q: Any) -> FloatArray:
        """``(len(columns), dof)`` matrix E at chain q: Pinocchio's velocity on ``columns`` =
        E · q̇ (the identity when :attr:`identity_basis`). A Pinocchio Jacobian J compares
        with the chain's as ``J[:, columns] @ E``."""
        dof = len(self.coordinates)
        if self.identity_basis:
            return np.eye(dof)
        out = np.zeros((len(self.columns), dof))
        row = 0
        for joint in self.joints:
            coding = joint.coding
            values = np.array([q[c] for c in joint.coordinates])
            out[row : row + coding.nv, list(joint.coordinates)] = coding.velocity_basis(values)
            row += coding.nv
        return out


class PinocchioMapped:
    """``to_pinocchio_q`` / ``from_pinocchio_q`` of a chain, through the :class:`PinocchioMap`
    that :func:`chain_from_pinocchio` attaches as ``pinocchio_map``."""

    dof: int
    pinocchio_map: Any = None

    def to_pinocchio_q(self, q: Any, q_full: Any = None) -> FloatArray:
        """Pinocchio configuration vector for chain coordinates q ``(dof,)``; joints not on the
        chain come from ``q_full`` (default the model's neutral configuration)."""
        coordinates = real_array(q, "q", (self.dof,), expected=f"({self.dof},)")
        q_pin: FloatArray = self._require_map().to_pinocchio(coordinates, q_full)
        return q_pin

    def from_pinocchio_q(self, q_pin: Any) -> FloatArray:
        """Chain coordinates from a Pinocchio configuration vector (θ = atan2(sin, cos) for a
        continuous joint, Euler angles for a spherical one)."""
        q: FloatArray = self._require_map().from_pinocchio(q_pin)
        return q

    def _require_map(self) -> PinocchioMap:
        if self.pinocchio_map is None:
            raise InvalidInputError(
                "this chain was not built by SerialChain.from_pinocchio, so it has no mapping "
                "to a Pinocchio configuration vector"
            )
        mapping: PinocchioMap = self.pinocchio_map
        return mapping
