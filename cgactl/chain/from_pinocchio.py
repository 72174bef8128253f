"""Build a :class:`~cgactl.chain.SerialChain` from a Pinocchio model (pinocchio imported lazily).

The chain is the product of exponentials at Pinocchio's neutral configuration, expressed in the
base frame: each one-dof screw's home generator is its WORLD joint-Jacobian column ``[v; ω]``
at the neutral configuration, which is ``[m; n]`` for a revolute screw (unit axis n through p,
m = p × n), ``[d; 0]`` for a prismatic one and ``[m + h n; n]`` for a helical one of pitch h,
moved into the base frame at neutral. Joints with several degrees of freedom are sequences of
screws (:mod:`cgactl.chain.joint_types`). Joints on the base side of the common ancestor of
base and tip (a chain that runs against the tree, e.g. foot → pelvis) enter from the base
upwards with negated generators and their screws in reverse order; the tip side follows
root → tip. Fixed frames and fixed joints in between are folded into the home placements.

Chain coordinates: one per screw, the joint's own coordinate (angle [rad] or displacement
[m]); ``<joint>:<k>`` for the k-th screw of a joint with several. A mimic joint
(``q_m = scaling · q_leader + offset``, Pinocchio models built with ``mimic=True``) has no
coordinate of its own: its screw moves with its leader's coordinate (scaled), so the chain is
a :class:`~cgactl.chain.coupled.CoupledChain` whose Jacobian column of the leader is the sum of
both screws' columns. A free-flyer joint on the path is refused (the chain's base should be
the body it carries).

Frames are found by name, or by name and type (``body``, ``joint``, ``fixed``, ``op``,
``sensor``) when several frames share a name.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.coordinates import (
    ChainPath,
    Coordinate,
    JointOnPath,
    PinocchioMap,
    PinocchioMapped,
    Screw,
)
from cgactl.chain.coupled import CoupledChain
from cgactl.chain.joint_types import MIMIC, JointCoding, joint_coding
from cgactl.chain.serial_chain import FROM_PINOCCHIO, SerialChain
from cgactl.errors import (
    FrameNotFoundError,
    FreeFlyerRootError,
    InvalidInputError,
    MimicLeaderError,
    UnknownNameError,
)

__all__ = [
    "FRAME_TYPES",
    "NO_LIMIT",
    "ChainPath",
    "Coordinate",
    "JointOnPath",
    "PinocchioMap",
    "PinocchioMapped",
    "Screw",
    "chain_from_pinocchio",
    "chain_path",
    "frame_id",
    "frame_type_name",
    "home_geometry",
]

FloatArray = NDArray[np.float64]
FRAME_TYPES = ("body", "joint", "fixed", "op", "sensor")
_PIN_FRAME_TYPES = {
    "BODY": "body",
    "JOINT": "joint",
    "FIXED_JOINT": "fixed",
    "OP_FRAME": "op",
    "SENSOR": "sensor",
}
#: Pinocchio stores "no limit" as ±DBL_MAX; values beyond this are read as ±inf.
NO_LIMIT = 1e300


def frame_type_name(frame: Any) -> str:
    """``body`` | ``joint`` | ``fixed`` | ``op`` | ``sensor`` of a Pinocchio frame."""
    return _PIN_FRAME_TYPES[str(frame.type.name)]


def frame_id(model: Any, name: str, frame_type: str | None = None) -> int:
    """Index of the frame called ``name`` (of type ``frame_type`` if given).

    Raises FrameNotFoundError listing the valid names for an unknown name, and the frames
    carrying that name with their types when the name is ambiguous without a type;
    UnknownNameError for a type not in :data:`FRAME_TYPES`.
    """
    if frame_type is not None and frame_type not in FRAME_TYPES:
        raise UnknownNameError("frame type", str(frame_type), FRAME_TYPES)
    if not isinstance(name, str):
        raise FrameNotFoundError(str(name), sorted({f.name for f in model.frames}))
    matches = [i for i, f in enumerate(model.frames) if f.name == name]
    if not matches:
        raise FrameNotFoundError(name, sorted({f.name for f in model.frames}))
    chosen = [i for i in matches if frame_type in (None, frame_type_name(model.frames[i]))]
    if len(chosen) == 1:
        return chosen[0]
    candidates = [(name, frame_type_name(model.frames[i])) for i in matches]
    raise FrameNotFoundError(
        name, sorted({f.name for f in model.frames}), frame_type=frame_type, candidates=candidates
    )


def _limit(value: float) -> float:
    return float(np.inf if value > NO_LIMIT else -np.inf if value < -NO_LIMIT else value)


def _root_body(model: Any, joint_id: int) -> str:
    """The body a joint carries (the first body frame attached to it)."""
    for frame in model.frames:
        if int(frame.parentJoint) == joint_id and frame_type_name(frame) == "body":
            return str(frame.name)
    return str(model.names[joint_id])


def _mimic_leader(model: Any, joint_id: int) -> tuple[int, float, float]:
    """(leader joint id, scaling, offset) of a mimic joint."""
    followers = [int(j) for j in model.mimicking_joints]
    leader = int(list(model.mimicked_joints)[followers.index(joint_id)])
    mimic = model.joints[joint_id].extract()
    return leader, float(mimic.scaling), float(mimic.offset)


def _twist_kind(twist: FloatArray) -> str:
    """revolute | prismatic | helical from a joint twist [v; ω] (a mimic joint's screw)."""
    v, w = twist[:3], twist[3:]
    if np.linalg.norm(w) < 1e-12:
        return "prismatic"
    return "helical" if abs(float(v @ w)) > 1e-12 else "revolute"


def _supports(model: Any, frame: int) -> list[int]:
    return [int(j) for j in model.supports[model.frames[frame].parentJoint]]


def chain_path(
    model: Any,
    tip_frame: str,
    base_frame: str | None = None,
    *,
    tip_type: str | None = None,
    base_type: str | None = None,
) -> ChainPath:
    """Screws and coordinates from the base frame (default the root, 'universe') to the tip
    frame, in chain order.

    Raises:
        FrameNotFoundError: unknown or ambiguous frame. FreeFlyerRootError: a free-flyer
        joint on the path. UnsupportedJointError: another joint type without screws.
        InvalidInputError: no joint on the path.
    """
    tip = frame_id(model, tip_frame, tip_type)
    base = 0 if base_frame is None else frame_id(model, base_frame, base_type)
    tip_support, base_support = _supports(model, tip), _supports(model, base)
    common = 0
    while (
        common < min(len(tip_support), len(base_support))
        and tip_support[common] == base_support[common]
    ):
        common += 1
    walk = [(j, -1.0) for j in reversed(base_support[common:])]
    walk += [(j, 1.0) for j in tip_support[common:]]
    if not walk:
        raise InvalidInputError(
            f"no joint between base frame {base_frame or 'universe'!r} and tip frame "
            f"{tip_frame!r}: pick frames on different links"
        )
    twists: FloatArray | None = None  # joint twists at neutral, for mimic joints
    drivers: dict[int, tuple[JointCoding, list[int]]] = {}  # joint id → coding, coordinates
    coordinates: list[Coordinate] = []
    screws: list[Screw] = []

    def coordinate_of(joint_id: int, part: int) -> int:
        if joint_id not in drivers:
            coding = joint_coding(model.joints[joint_id], str(model.names[joint_id]))
            drivers[joint_id] = (coding, [-1] * len(coding.parts))
        coding, owned = drivers[joint_id]
        if owned[part] < 0:
            owned[part] = len(coordinates)
            coordinates.append(_coordinate(model, joint_id, coding, part))
        return owned[part]

    for joint_id, sign in walk:
        joint = model.joints[joint_id]
        name = str(model.names[joint_id])
        kind = str(joint.shortname())
        if kind == "JointModelFreeFlyer":
            raise FreeFlyerRootError(name, kind, _root_body(model, joint_id))
        if kind == MIMIC:
            leader, scaling, _ = _mimic_leader(model, joint_id)
            if joint_coding(model.joints[leader], str(model.names[leader])).nv != 1:
                raise MimicLeaderError(name, str(model.names[leader]), "its leader is not 1-dof")
            column = int(joint.idx_vExtended)
            twists = _neutral_twists(model) if twists is None else twists
            # Pinocchio's Jacobian column of a mimic joint is scaling × its own twist
            screws.append(
                Screw(
                    name,
                    joint_id,
                    _twist_kind(twists[:, column]),
                    column,
                    sign / scaling,
                    coordinate_of(leader, 0),
                    scaling,
                )
            )
            continue
        coding = joint_coding(joint, name)
        order = range(len(coding.parts)) if sign > 0 else reversed(range(len(coding.parts)))
        for k in order:
            part = coding.parts[k]
            label = name if len(coding.parts) == 1 else f"{name}:{k}"
            column = int(joint.idx_vExtended) + part.v_offset
            screws.append(
                Screw(label, joint_id, part.kind, column, sign, coordinate_of(joint_id, k), 1.0)
            )
    joints = tuple(
        JointOnPath(
            j,
            str(model.names[j]),
            coding,
            int(model.joints[j].idx_q),
            int(model.joints[j].idx_v),
            tuple(owned),
        )
        for j, (coding, owned) in drivers.items()
    )
    return ChainPath(tuple(screws), tuple(coordinates), joints, tip, base)


def _neutral_twists(model: Any) -> FloatArray:
    """WORLD joint-Jacobian columns ``(6, nv_extended)`` at the neutral configuration."""
    import pinocchio as pin

    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    return np.array(data.J).reshape(6, -1)


def _coordinate(model: Any, joint_id: int, coding: JointCoding, part: int) -> Coordinate:
    joint = model.joints[joint_id]
    name = str(model.names[joint_id])
    p = coding.parts[part]
    iq, iv = int(joint.idx_q) + p.q_offset, int(joint.idx_v) + p.v_offset
    lower = _limit(model.lowerPositionLimit[iq]) if p.bounded else -np.inf
    upper = _limit(model.upperPositionLimit[iq]) if p.bounded else np.inf
    return Coordinate(
        name=name if len(coding.parts) == 1 else f"{name}:{part}",
        joint_id=joint_id,
        joint=name,
        part=part,
        lower=lower,
        upper=upper,
        velocity_limit=_limit(model.velocityLimit[iv]),
        idx_q=int(joint.idx_q),
        idx_v=iv,
    )


def home_geometry(model: Any, path: ChainPath) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Screw generators ``(n_screws, 6)`` in Plücker order (n, m) (prismatic: (d, 0), the
    direction in the first three entries as :class:`SerialChain` expects; helical: the axis
    line), their pitches [m/rad] and the base → tip pose at Pinocchio's neutral
    configuration."""
    import pinocchio as pin

    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    pin.updateFramePlacements(model, data)
    b_M_o = data.oMf[path.base].inverse()
    jacobian = np.array(data.J).reshape(6, -1)
    lines = np.zeros((len(path.screws), 6))
    pitch = np.zeros(len(path.screws))
    for k, screw in enumerate(path.screws):
        twist = b_M_o.act(pin.Motion(jacobian[:, screw.column].copy()))  # [v; ω], base frame
        v, w = screw.sign * twist.linear, screw.sign * twist.angular
        if screw.kind == "prismatic":
            lines[k] = np.concatenate([v, np.zeros(3)])
        elif screw.kind == "helical":
            pitch[k] = float(v @ w) / float(w @ w)
            lines[k] = np.r_[w, v - pitch[k] * w]
        else:
            lines[k] = np.r_[w, v]
    tip_home = (b_M_o * data.oMf[path.tip]).homogeneous
    return lines, pitch, np.array(tip_home, dtype=np.float64)


def chain_from_pinocchio(
    model: Any,
    tip_frame: str,
    base_frame: str | None = None,
    *,
    tip_type: str | None = None,
    base_type: str | None = None,
    ee_point: Any = None,
    ee_line: Any = None,
) -> SerialChain | CoupledChain:
    """Chain base frame (default the root) → tip frame of a Pinocchio model, with joint
    limits and the Pinocchio q mapping attached: a :class:`~cgactl.chain.SerialChain`, or a
    :class:`~cgactl.chain.coupled.CoupledChain` when a mimic joint is on the path."""
    import pinocchio as pin

    if isinstance(model, (str, os.PathLike)):
        raise InvalidInputError(
            f"model must be a pinocchio.Model, got the path {os.fspath(model)!r}: build the "
            "model first, e.g. model, _ = cgactl.urdf.load_urdf(path)"
        )
    path = chain_path(model, tip_frame, base_frame, tip_type=tip_type, base_type=base_type)
    lines, pitch, tip_home = home_geometry(model, path)
    coords = path.coordinates
    lower = np.array([c.lower for c in coords])
    upper = np.array([c.upper for c in coords])
    mapping = PinocchioMap(path.joints, np.array(pin.neutral(model), dtype=float), coords)
    kinds = [s.kind for s in path.screws]
    options = {"ee_point": ee_point, "ee_line": ee_line, "pitch": pitch if any(pitch) else None}
    if not path.coupled:
        chain = SerialChain(
            lines,
            kinds,
            tip_home,
            joint_names=[c.name for c in coords],
            lower=lower,
            upper=upper,
            **options,
        )
        chain.pinocchio_map = mapping
        return chain
    screws = SerialChain(
        lines, kinds, tip_home, joint_names=[s.name for s in path.screws], **options
    )
    coupling = np.zeros((len(path.screws), len(coords)))
    for k, screw in enumerate(path.screws):
        coupling[k, screw.coordinate] += screw.scale
    coupled = CoupledChain(screws, coupling, [c.name for c in coords], lower, upper)
    coupled.pinocchio_map = mapping
    return coupled


FROM_PINOCCHIO.append(chain_from_pinocchio)  # the hook of SerialChain.from_pinocchio
