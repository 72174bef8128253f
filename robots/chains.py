"""Build a :class:`robots.entry.ChainSpec` from a Pinocchio model: coordinates, limits, base.

The chain's coordinates and their model limits come from
:func:`cgactl.chain.from_pinocchio.chain_path` (the same path the CGA chain and the Pinocchio
reference are built from); a robot table may override any limit per coordinate, and every
value carries the name of where it came from (``ChainSpec.sources``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from cgactl.chain.from_pinocchio import ChainPath, PinocchioMap, chain_path, frame_id
from cgactl.robots.entry import ChainSpec, FloatArray

if TYPE_CHECKING:  # pragma: no cover - typing only
    import pinocchio as pin

#: What a value overriding the model's is: coordinate index → (value, source).
Overrides = Mapping[int, tuple[float, str]]


def chain_map(model: pin.Model, path: ChainPath) -> PinocchioMap:
    """The coordinate ↔ configuration map of a chain path."""
    import pinocchio as pin

    return PinocchioMap(path.joints, np.array(pin.neutral(model), dtype=float), path.coordinates)


def _with(
    values: Sequence[float], sources: Sequence[str], changes: Overrides | None
) -> tuple[list[float], list[str]]:
    out, where = list(values), list(sources)
    for k, (value, source) in (changes or {}).items():
        out[k], where[k] = value, source
    return out, where


def make_chain_spec(
    model: pin.Model,
    name: str,
    base_frame: str,
    tip_frame: str,
    q_full_nominal: Any,
    world_from_root: Any,
    *,
    tip_type: str | None = None,
    base_type: str | None = None,
    q_nominal: Sequence[float] | None = None,
    overrides: Mapping[str, Overrides] | None = None,
    model_source: str = "the model",
    posture_source: Sequence[str] | None = None,
) -> ChainSpec:
    """ChainSpec of the chain base_frame → tip_frame.

    ``q_full_nominal`` is the nominal full configuration ``(model.nq,)``; the chain's
    ``q_nominal`` is read from it (or given), and ``base_in_world = world_from_root · (root →
    base at q_full_nominal)`` places the chain's base in the study's world. ``overrides``:
    ``"lower"``/``"upper"``/``"velocity_limit"`` → coordinate index → (value, source).
    ``posture_source``: where each coordinate's nominal value came from.
    """
    import pinocchio as pin

    path = chain_path(model, tip_frame, base_frame, tip_type=tip_type, base_type=base_type)
    mapping = chain_map(model, path)
    coords = path.coordinates
    q_full = np.asarray(q_full_nominal, dtype=np.float64)
    nominal = mapping.from_pinocchio(q_full) if q_nominal is None else np.array(q_nominal)
    changes = overrides or {}
    described = [_describe(model, c, model_source) for c in coords]
    lower, lower_src = _with(
        [c.lower for c in coords], [d[0] for d in described], changes.get("lower")
    )
    upper, upper_src = _with(
        [c.upper for c in coords], [d[0] for d in described], changes.get("upper")
    )
    velocity, velocity_src = _with(
        [c.velocity_limit for c in coords], [d[1] for d in described], changes.get("velocity_limit")
    )
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_full)
    root_to_base = np.array(data.oMf[frame_id(model, base_frame, base_type)].homogeneous)
    base_in_world = np.asarray(world_from_root, dtype=np.float64) @ root_to_base
    sources = {
        "lower": tuple(lower_src),
        "upper": tuple(upper_src),
        "velocity_limit": tuple(velocity_src),
        "q_nominal": tuple(posture_source or ["the nominal configuration"] * len(coords)),
    }
    return ChainSpec(
        name=name,
        base_frame=base_frame,
        tip_frame=tip_frame,
        joint_names=tuple(c.name for c in coords),
        lower=_frozen(lower),
        upper=_frozen(upper),
        velocity_limit=_frozen(velocity),
        q_nominal=_frozen(nominal),
        base_in_world=_frozen(base_in_world),
        idx_q=tuple(c.idx_q for c in coords),
        nq_per_joint=tuple(int(model.joints[c.joint_id].nq) for c in coords),
        idx_v=tuple(c.idx_v for c in coords),
        joint_ids=tuple(c.joint_id for c in coords),
        tip_type=tip_type,
        base_type=base_type,
        sources=sources,
        q_map=mapping,
    )


def _describe(model: pin.Model, coordinate: Any, model_source: str) -> tuple[str, str]:
    """Where a coordinate's model limits come from: (position, velocity)."""
    kind = str(model.joints[coordinate.joint_id].shortname()).removeprefix("JointModel")
    position = (
        f"{model_source} (joint limits)"
        if np.isfinite(coordinate.lower) or np.isfinite(coordinate.upper)
        else f"unbounded ({kind} joint in {model_source})"
    )
    velocity = (
        f"{model_source} (velocity limit)"
        if np.isfinite(coordinate.velocity_limit)
        else f"unbounded (no velocity limit in {model_source})"
    )
    return position, velocity


def _frozen(values: Any) -> FloatArray:
    """A read-only float64 copy (entries are cached and shared)."""
    array = np.array(values, dtype=np.float64)
    array.setflags(write=False)
    return array
