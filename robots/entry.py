"""What `robots.load` returns: a Pinocchio model with named serial chains and their study data.

Conventions (see robots/README.md):

- A *chain* runs from ``base_frame`` (fixed in the study's world) to ``tip_frame`` (the end
  effector). Leg chains run foot → pelvis, against the URDF tree (whose root is the pelvis).
- Chain coordinates: one per one-dof screw, in chain order base → tip (a spherical joint
  ``hip`` has ``hip:0``, ``hip:1``, ``hip:2``, see :mod:`cgactl.chain.joint_types`; a mimic
  joint none of its own), and each coordinate is the URDF joint angle [rad] even where the
  chain runs against the tree (there the tip moves relative to the base by +q about the
  *negated* URDF axis).
- ``base_in_world`` is the constant (4, 4) placement of the base frame in the study's world;
  chain quantities (pose, position, line) are expressed in the base frame.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import UnknownNameError
from cgactl.validation import real_array

if TYPE_CHECKING:  # pragma: no cover - typing only
    import pinocchio as pin

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class ChainSpec:
    """One serial chain of a robot model.

    Attributes:
        name: chain name (``"arm"``, ``"left_leg"``, ``"right_leg"``).
        base_frame: Pinocchio frame the chain starts from (fixed in the world).
        tip_frame: Pinocchio frame of the end effector.
        joint_names: chain joints in chain order, base → tip.
        lower, upper: ``(dof,)`` position limits [rad] in chain order (±inf if unbounded).
        velocity_limit: ``(dof,)`` joint speed limits [rad/s] in chain order.
        q_nominal: ``(dof,)`` nominal / start configuration in chain coordinates [rad].
        base_in_world: ``(4, 4)`` placement of ``base_frame`` in the study's world.
        idx_q: index of each coordinate's joint in the full Pinocchio configuration vector.
        nq_per_joint: that joint's number of configuration entries (1 for bounded joints, 2
            for unbounded (cos θ, sin θ) joints, 4 for a spherical joint's quaternion, ...).
        idx_v: index of each coordinate in the Pinocchio velocity vector.
        joint_ids: the Pinocchio joint id of each coordinate's joint.
        tip_type, base_type: frame types (body, joint, fixed, op, sensor) where several
            frames share the name, else None.
        sources: ``"lower"``/``"upper"``/``"velocity_limit"``/``"q_nominal"`` → where each
            coordinate's value came from (the URDF, the robot file, the SRDF posture, ...).
        q_map: the coordinate ↔ configuration map (``cgactl.chain.from_pinocchio``).
    """

    name: str
    base_frame: str
    tip_frame: str
    joint_names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray
    velocity_limit: FloatArray
    q_nominal: FloatArray
    base_in_world: FloatArray
    idx_q: tuple[int, ...]
    nq_per_joint: tuple[int, ...]
    idx_v: tuple[int, ...]
    joint_ids: tuple[int, ...] = ()
    tip_type: str | None = None
    base_type: str | None = None
    sources: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    q_map: Any = None

    @property
    def dof(self) -> int:
        """Number of chain joints."""
        return len(self.joint_names)


@dataclass(frozen=True, eq=False)
class RobotEntry:
    """A loaded robot: Pinocchio model, visual geometry and its serial chains.

    Attributes:
        name: registry name.
        urdf_path: URDF the model was built from.
        model: Pinocchio model (fixed base). Shared by the cache: do not modify it.
        visual_model: Pinocchio visual ``GeometryModel`` (meshes resolved via package_dirs).
        chains: chain name → :class:`ChainSpec`.
        up_axis: ``"z"`` (URDF default) or ``"y"`` (paper_biped), for viewers.
        q_default: ``(model.nq,)`` full configuration with every chain at ``q_nominal``.
        root_chain: chain whose fixed base defines the world placement of the model root.
        package_dirs: directories used to resolve ``package://`` mesh paths.
        length_unit: ``"m"`` or ``"paper units"`` (paper_biped: the paper's scene units).
        source: where the robot came from: ``robot_file``, ``model_file``, ``srdf``,
            ``example_robot_data``, ``sha256`` (of the model files), ``posture``.
    """

    name: str
    urdf_path: Path
    model: pin.Model
    visual_model: pin.GeometryModel
    chains: Mapping[str, ChainSpec]
    up_axis: str
    q_default: FloatArray
    root_chain: str
    package_dirs: tuple[Path, ...] = ()
    length_unit: str = "m"
    source: Mapping[str, str] = field(default_factory=dict)
    _frames: dict[tuple[str, str | None], int] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def frame_index(self, frame: str, frame_type: str | None = None) -> int:
        """Index of a frame in ``model.frames`` (FrameNotFoundError as
        :func:`cgactl.chain.from_pinocchio.frame_id`), looked up once per name and type."""
        key = (frame, frame_type)
        index = self._frames.get(key)
        if index is None:
            from cgactl.chain.from_pinocchio import frame_id

            index = self._frames[key] = frame_id(self.model, frame, frame_type)
        return index

    def chain(self, chain_name: str) -> ChainSpec:
        """The :class:`ChainSpec` called ``chain_name`` (UnknownNameError otherwise)."""
        if chain_name not in self.chains:
            raise UnknownNameError(f"chain of robot {self.name!r}", chain_name, list(self.chains))
        return self.chains[chain_name]

    def configuration(self, chain_q: Mapping[str, Any]) -> FloatArray:
        """Full Pinocchio configuration ``(model.nq,)`` from chain coordinates.

        ``chain_q`` maps chain names to ``(dof,)`` coordinates [rad or m]; chains left out
        stay at their nominal configuration (``q_default``).
        """
        q = np.array(self.q_default, dtype=np.float64)
        for chain_name, values in chain_q.items():
            spec = self.chain(chain_name)
            coordinates = real_array(values, f"chain_q[{chain_name!r}]", (spec.dof,))
            q = spec.q_map.to_pinocchio(coordinates, q)
        return q

    def chain_configuration(self, q: Any, chain_name: str) -> FloatArray:
        """Chain coordinates ``(dof,)`` of ``chain_name`` read from a full configuration."""
        spec = self.chain(chain_name)
        q_full = real_array(q, "q", (self.model.nq,))
        out: FloatArray = spec.q_map.from_pinocchio(q_full)
        return out

    def frame_placement(
        self, chain_q: Mapping[str, Any], frame: str, frame_type: str | None = None
    ) -> FloatArray:
        """``(4, 4)`` placement of a frame in the model root's coordinates (Pinocchio);
        ``frame_type`` picks one of several frames sharing the name."""
        import pinocchio as pin

        index = self.frame_index(frame, frame_type)
        data = self.model.createData()
        pin.forwardKinematics(self.model, data, self.configuration(chain_q))
        return np.array(pin.updateFramePlacement(self.model, data, index).homogeneous)

    def root_in_world(
        self, chain_q: Mapping[str, Any], chain_name: str | None = None
    ) -> FloatArray:
        """``(4, 4)`` world placement of the model root at ``chain_q``.

        The chain ``chain_name`` (default ``root_chain``) has its base fixed in the world, so
        root_in_world = base_in_world · (placement of the base frame in the root at q)⁻¹.
        For a leg chain this is where the pelvis is when that foot stays put.
        """
        spec = self.chain(self.root_chain if chain_name is None else chain_name)
        frame = self.model.frames[self.frame_index(spec.base_frame, spec.base_type)]
        if frame.parentJoint == 0:  # a base fixed to the root: its placement needs no q
            root_to_base = np.array(frame.placement.homogeneous)
        else:
            root_to_base = self.frame_placement(chain_q, spec.base_frame, spec.base_type)
        return np.asarray(spec.base_in_world @ np.linalg.inv(root_to_base))

    def cga_chain(self, chain_name: str) -> Any:
        """The CGA chain of ``chain_name`` (base-frame coordinates): a ``cgactl.SerialChain``,
        or a ``CoupledChain`` when a mimic joint is on it."""
        spec = self.chain(chain_name)
        from cgactl.chain.serial_chain import SerialChain

        return SerialChain.from_pinocchio(
            self.model, spec.tip_frame, spec.base_frame, tip_type=spec.tip_type,
            base_type=spec.base_type,
        )  # fmt: skip

    def pinocchio_kinematics(self, chain_name: str) -> Any:
        """The Pinocchio kinematics provider of ``chain_name`` (base-frame coordinates)."""
        spec = self.chain(chain_name)
        from cgactl.baselines.pinocchio_kinematics import PinocchioKinematics

        return PinocchioKinematics(
            self.model, spec.tip_frame, spec.base_frame, tip_type=spec.tip_type,
            base_type=spec.base_type,
        )  # fmt: skip
