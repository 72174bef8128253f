"""The result type of forward and differential kinematics, shared by every kinematics provider."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ChainKinematics:
    """Pose and Jacobians of a serial chain's end effector at one or N configurations.

    Leading ``...`` is empty for one configuration and ``(N,)`` for a batch. Lengths in metres
    (or the model's length unit), angles in radians.

    Attributes:
        pose: ``(..., 4, 4)`` homogeneous transform base → tip.
        position: ``(..., 3)`` end-effector point x'_p in the base frame.
        line: ``(..., 6)`` Plücker coordinates ``(n, m)`` of the end-effector line
            (unit direction n, moment m = p × n).
        J_x: ``(..., 3, dof)`` position Jacobian d x'_p / d q (eq. 25, Euclidean rows).
        J_L: ``(..., 6, dof)`` line Jacobian d (n, m) / d q (eq. 26).
        J_w: ``(..., 3, dof)`` angular-velocity Jacobian (world-aligned): the direction of the
            current joint line L'_j for a revolute joint, zero for a prismatic one.
    """

    pose: FloatArray
    position: FloatArray
    line: FloatArray
    J_x: FloatArray
    J_L: FloatArray
    J_w: FloatArray

    @property
    def direction(self) -> FloatArray:
        """``(..., 3)`` unit direction n of the end-effector line."""
        return self.line[..., :3]

    @property
    def J_n(self) -> FloatArray:
        """``(..., 3, dof)`` direction Jacobian d n / d q (the first three rows of J_L)."""
        return self.J_L[..., :3, :]

    @property
    def geometric_jacobian(self) -> FloatArray:
        """``(..., 6, dof)`` world-aligned twist Jacobian ``[v; ω]`` of the end-effector point."""
        return np.concatenate([self.J_x, self.J_w], axis=-2)


class _View:
    """A field of :class:`PackedKinematics`: a non-data descriptor, so it is only consulted
    while the instance dict lacks the name; it then makes all six views at once (no
    AttributeError round trip) and later reads find them in the instance dict."""

    __slots__ = ("name",)

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: Any, owner: type | None = None) -> FloatArray:
        if obj is None:  # looked up on the class
            raise AttributeError(self.name)
        d = obj.__dict__
        buffer = d.get("_packed")
        if buffer is None:
            raise AttributeError(self.name)
        dof = (buffer.shape[0] - 25) // 12
        split = 25 + 6 * dof
        J_xw = buffer[25:split].reshape(6, dof)
        d["pose"] = buffer[:16].reshape(4, 4)
        d["position"] = buffer[16:19]
        d["line"] = buffer[19:25]
        d["J_x"] = J_xw[:3]
        d["J_w"] = J_xw[3:]
        d["J_L"] = buffer[split:].reshape(6, dof)
        view: FloatArray = d[self.name]
        return view


class PackedKinematics(ChainKinematics):
    """A :class:`ChainKinematics` of one configuration held in one flat buffer.

    ``chain.kinematics(q)`` fills one float64 buffer per call (layout of
    :func:`cgactl.chain.kernels.kinematics_packed`: pose 16 | position 3 | line 6 |
    [J_x; J_w] 6·dof | J_L 6·dof) and returns it wrapped in this class; the six fields are
    views of that buffer, made together at the first access of any of them. Each call has its
    own buffer, so results of several calls never alias; ``kinematics(q, out=result)``
    overwrites ``result``'s buffer (and so every view taken from it) in place.
    """

    pose = _View()
    position = _View()
    line = _View()
    J_x = _View()
    J_L = _View()
    J_w = _View()

    @classmethod
    def wrap(cls, packed: FloatArray, owner: Any = None) -> PackedKinematics:
        """The kinematics held in the filled buffer ``packed`` (the layout above; not copied).
        ``owner``: the packed data of the chain whose ``kinematics(q, out=...)`` may overwrite
        it (:attr:`cgactl.SerialChain.packed`), None for a buffer no chain may overwrite."""
        kin = object.__new__(cls)
        d = kin.__dict__
        d["_packed"], d["_owner"] = packed, owner
        return kin
