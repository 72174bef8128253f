"""What every chain built from a model offers (:meth:`SerialChain.from_pinocchio` returns a
:class:`~cgactl.chain.serial_chain.SerialChain`, or a
:class:`~cgactl.chain.coupled.CoupledChain` when a mimic joint is on the path): the one
contract both satisfy, so that a caller's types hold whichever it gets."""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.result import ChainKinematics
from cgactl.multivector import Multivector

FloatArray = NDArray[np.float64]


class ModelChain(Protocol):
    """A chain in its own coordinates q ``(dof,)`` [rad or m], base frame → tip frame."""

    dof: int
    joint_names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray
    pinocchio_map: Any

    def pose(self, q: Any, out: FloatArray | None = None) -> FloatArray:
        """``(…, 4, 4)`` base → tip pose at q ``(dof,)`` or ``(N, dof)`` [m]."""
        ...

    def kinematics(self, q: Any, out: ChainKinematics | None = None) -> ChainKinematics:
        """Pose, tool point and line, J_x, J_L and J_w at q."""
        ...

    def position_jacobian(self, q: Any) -> FloatArray:
        """``(…, 3, dof)`` d x'/d q [m/rad]."""
        ...

    def line_jacobian(self, q: Any) -> FloatArray:
        """``(…, 6, dof)`` d(n, m)/d q of the tool line."""
        ...

    def motor(self, q: Any) -> Multivector:
        """The tool motor at one configuration."""
        ...

    def carry(self, entity: Multivector, q: Any) -> Multivector:
        """``M X M̃``: an entity given in the tip frame, in the base frame at q."""
        ...

    def multivector_kinematics(self, q: Any) -> ChainKinematics:
        """:meth:`kinematics` at one configuration by generic Multivector products."""
        ...

    def to_pinocchio_q(self, q: Any, q_full: Any = None) -> FloatArray:
        """Pinocchio's configuration vector for chain coordinates q."""
        ...

    def from_pinocchio_q(self, q_pin: Any) -> FloatArray:
        """Chain coordinates from Pinocchio's configuration vector."""
        ...
