"""Build a :class:`robots.entry.ChainSpec` from a Pinocchio model: joint path, limits, base."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from cgactl.errors import FrameNotFoundError, InvalidInputError, UnsupportedJointError
from robots.entry import ChainSpec, FloatArray

if TYPE_CHECKING:  # pragma: no cover - typing only
    import pinocchio as pin

# Joint models a chain may contain: (short name, nq). Unbounded revolutes store (cos, sin).
_ONE_DOF_JOINTS = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")
_UNBOUNDED_JOINTS = (
    "JointModelRUBX",
    "JointModelRUBY",
    "JointModelRUBZ",
    "JointModelRevoluteUnboundedUnaligned",
)


def frame_id(model: pin.Model, frame: str) -> int:
    """Index of ``frame`` in ``model`` (FrameNotFoundError listing the valid names)."""
    if not model.existFrame(frame):
        raise FrameNotFoundError(frame, [f.name for f in model.frames])
    return int(model.getFrameId(frame))


def chain_joint_ids(model: pin.Model, base_frame: str, tip_frame: str) -> list[int]:
    """Joint ids on the tree path base_frame → tip_frame, in chain order base → tip.

    Joints between the base and the common ancestor are walked against the tree (from the
    base upward), then the joints from the ancestor down to the tip.
    """
    base_joint = int(model.frames[frame_id(model, base_frame)].parentJoint)
    tip_joint = int(model.frames[frame_id(model, tip_frame)].parentJoint)
    base_support = [int(j) for j in model.supports[base_joint]]
    tip_support = [int(j) for j in model.supports[tip_joint]]
    common = 0
    while (
        common < min(len(base_support), len(tip_support))
        and base_support[common] == tip_support[common]
    ):
        common += 1
    return list(reversed(base_support[common:])) + tip_support[common:]


def make_chain_spec(
    model: pin.Model,
    name: str,
    base_frame: str,
    tip_frame: str,
    q_full_nominal: Any,
    world_from_root: Any,
) -> ChainSpec:
    """ChainSpec of the chain base_frame → tip_frame.

    ``q_full_nominal`` is the nominal full configuration ``(model.nq,)``; the chain's
    ``q_nominal`` is read from it, and ``base_in_world = world_from_root · (root → base at
    q_full_nominal)`` places the chain's base in the study's world.
    """
    import pinocchio as pin

    joint_ids = chain_joint_ids(model, base_frame, tip_frame)
    if not joint_ids:
        raise InvalidInputError(f"chain {name!r}: no joint between {base_frame} and {tip_frame}")
    q_full = np.asarray(q_full_nominal, dtype=np.float64)
    names, idx_q, nq_per, idx_v = [], [], [], []
    lower, upper, velocity, q_nominal = [], [], [], []
    for jid in joint_ids:
        joint = model.joints[jid]
        kind = joint.shortname()
        iq, iv = int(joint.idx_q), int(joint.idx_v)
        names.append(str(model.names[jid]))
        idx_q.append(iq)
        idx_v.append(iv)
        velocity.append(float(model.velocityLimit[iv]))
        if kind in _ONE_DOF_JOINTS:
            nq_per.append(1)
            lower.append(float(model.lowerPositionLimit[iq]))
            upper.append(float(model.upperPositionLimit[iq]))
            q_nominal.append(float(q_full[iq]))
        elif kind in _UNBOUNDED_JOINTS:
            nq_per.append(2)
            lower.append(-np.inf)
            upper.append(np.inf)
            q_nominal.append(float(np.arctan2(q_full[iq + 1], q_full[iq])))
        else:
            raise UnsupportedJointError(names[-1], kind, "revolute joints (bounded or unbounded)")
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_full)
    root_to_base = np.array(data.oMf[frame_id(model, base_frame)].homogeneous)
    base_in_world = np.asarray(world_from_root, dtype=np.float64) @ root_to_base
    return ChainSpec(
        name=name,
        base_frame=base_frame,
        tip_frame=tip_frame,
        joint_names=tuple(names),
        lower=_frozen(lower),
        upper=_frozen(upper),
        velocity_limit=_frozen(velocity),
        q_nominal=_frozen(q_nominal),
        base_in_world=_frozen(base_in_world),
        idx_q=tuple(idx_q),
        nq_per_joint=tuple(nq_per),
        idx_v=tuple(idx_v),
    )


def _frozen(values: Any) -> FloatArray:
    """A read-only float64 copy (entries are cached and shared)."""
    array = np.array(values, dtype=np.float64)
    array.setflags(write=False)
    return array
