"""The joint table of ``cgactl robot show``: every joint under its URDF type, with Pinocchio's.

One row per joint of the URDF, fixed joints included, in the model's order: the name, the type
the URDF gives (``revolute``, ``continuous``, ``prismatic``, ``fixed``, ``floating``,
``planar``, and Drake's ``ball``/``spherical``, ``universal``, ``screw``/``helical``;
``(mimic)`` after the type of a joint that follows another, ``(locked)`` after that of a joint
a robot table locked), then the joint type Pinocchio models it with (``RevoluteUnaligned``,
``RUBX``, ``PX``, ``Spherical``…; ``-`` for a fixed joint, which Pinocchio keeps as a frame),
the configuration and velocity sizes, and the limits of each chain coordinate: lower and upper
[rad or m] (``-`` for none: a continuous joint, the rotation of a planar, ball or floating
joint, a mimic joint, which moves with its leader) and speed [rad/s or m/s].

A joint the URDF does not have (the floating root ``--free-flyer`` adds, a model an
example-robot-data loader builds in code) gets the URDF type of its Pinocchio type, marked
``*``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cgactl.errors import CgaError

#: Pinocchio joint type (without ``JointModel``) → the URDF type that gives it, for joints the
#: URDF does not name. Checked in order: the first prefix that matches.
PINOCCHIO_TO_URDF = (
    ("RevoluteUnboundedUnaligned", "continuous"),
    ("RUB", "continuous"),
    ("RevoluteUnaligned", "revolute"),
    ("R", "revolute"),
    ("PrismaticUnaligned", "prismatic"),
    ("P", "prismatic"),
    ("Helical", "screw"),
    ("H", "screw"),
    ("FreeFlyer", "floating"),
    ("Planar", "planar"),
    ("Spherical", "ball"),
    ("Universal", "universal"),
    ("Translation", "translation"),
    ("Composite", "composite"),
    ("Mimic", "mimic"),
)


@dataclass(frozen=True)
class JointRow:
    """One row of the table; ``lower``/``upper``/``speed`` per chain coordinate (None: none)."""

    name: str
    urdf_type: str
    pinocchio: str
    nq: int
    nv: int
    lower: tuple[float | None, ...]
    upper: tuple[float | None, ...]
    speed: tuple[float | None, ...]
    note: str = ""


def urdf_joint_types(path: Path | None) -> dict[str, str]:
    """Joint name → the ``type`` attribute the URDF file at ``path`` gives it ({} when
    there is no URDF, or it cannot be read: the rows then fall back to Pinocchio's types)."""
    if path is None or Path(path).suffix != ".urdf":
        return {}
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        return {}
    joints = [c for c in root if str(c.tag).rsplit("}", 1)[-1] == "joint" and c.get("type")]
    return {str(j.get("name")): str(j.get("type")) for j in joints}  # not <transmission>'s


def urdf_type_of(kind: str) -> str:
    """The URDF type of a Pinocchio joint type (``RUBX`` → ``continuous``), ``?`` if none."""
    return next((t for prefix, t in PINOCCHIO_TO_URDF if kind.startswith(prefix)), "?")


def _bound(value: float) -> float | None:
    """A limit, or None for none (Pinocchio's ±inf and ±DBL_MAX)."""
    return float(value) if np.isfinite(value) and abs(value) < 1e300 else None


def _coordinates(joint: Any, name: str) -> list[tuple[int | None, int]]:
    """Per chain coordinate: (its offset in the joint's configuration if it has position
    limits, else None; its offset in the joint's velocity)."""
    from cgactl.chain.joint_types import joint_coding

    kind = str(joint.shortname()).removeprefix("JointModel")
    if kind == "FreeFlyer":  # translation x, y, z, then a rotation (quaternion)
        return [(0, 0), (1, 1), (2, 2), (None, 3), (None, 4), (None, 5)]
    try:
        parts = joint_coding(joint, name).parts
    except CgaError:  # mimic (no coordinates of its own), ellipsoid, ...
        return [(None, k) for k in range(int(joint.nv))]
    return [(p.q_offset if p.bounded else None, p.v_offset) for p in parts]


def _joint_row(model: Any, j: int, types: dict[str, str], followers: dict[int, int]) -> JointRow:
    from cgactl.chain.joint_types import joint_coding

    joint, name = model.joints[j], str(model.names[j])
    kind = str(joint.shortname()).removeprefix("JointModel")
    urdf_type = types.get(name) or f"{urdf_type_of(kind)}*"
    iq, iv = int(joint.idx_q), int(joint.idx_v)
    coords = _coordinates(joint, name)
    low, high = model.lowerPositionLimit, model.upperPositionLimit
    lower = tuple(None if q is None else _bound(low[iq + q]) for q, _ in coords)
    upper = tuple(None if q is None else _bound(high[iq + q]) for q, _ in coords)
    speed = tuple(_bound(model.velocityLimit[iv + v]) for _, v in coords)
    note = ""
    if j in followers:
        mimic = joint.extract()
        urdf_type = f"{types[name]} (mimic)" if name in types else "mimic*"
        note = (
            f"mimics {model.names[followers[j]]}: q = {mimic.scaling:g} q_leader + {mimic.offset:g}"
        )
    elif kind == "FreeFlyer":
        note = "floating base: start chains at the body it carries"
    else:
        try:
            parts = len(joint_coding(joint, name).parts)
            note = f"coordinates {name}:0..{parts - 1}" if parts > 1 else ""
        except CgaError:
            note = "(no chain coordinates: lock it)"
    return JointRow(name, urdf_type, kind, int(joint.nq), int(joint.nv), lower, upper, speed, note)


def joint_rows(model: Any, urdf: Path | None = None) -> list[JointRow]:
    """The table's rows for ``model`` built from the URDF at ``urdf`` (None: no URDF)."""
    types = urdf_joint_types(urdf)
    followers = {
        int(f): int(lead)
        for f, lead in zip(model.mimicking_joints, model.mimicked_joints, strict=True)
    }
    import pinocchio as pin

    rows: list[JointRow] = []
    done: set[int] = set()
    for frame in list(model.frames)[1:]:  # the model's order, fixed joints where they sit
        name = str(frame.name)
        if frame.type == pin.FrameType.JOINT and model.existJointName(name):
            j = int(model.getJointId(name))
            if j not in done:
                rows.append(_joint_row(model, j, types, followers))
                done.add(j)
        elif frame.type == pin.FrameType.FIXED_JOINT:
            urdf_type = types.get(name, "fixed")
            shown = urdf_type if urdf_type == "fixed" else f"{urdf_type} (locked)"
            rows.append(JointRow(name, shown, "-", 0, 0, (), (), ()))
    left = [j for j in range(1, model.njoints) if j not in done]  # joints without a frame
    rows += [_joint_row(model, j, types, followers) for j in left]
    return rows


def _fmt(values: tuple[float | None, ...]) -> str:
    """Comma-separated values, ``-`` for none (all ``-``: one ``-``)."""
    text = ["-" if v is None else f"{v:.4g}" for v in values]
    return "-" if all(t == "-" for t in text) else ",".join(text)


def joint_lines(model: Any, urdf: Path | None = None) -> Iterator[str]:
    """The table as text: a header line, then one line per joint (:func:`joint_rows`)."""
    rows = joint_rows(model, urdf)
    width = max([len(r.name) for r in rows] + [27])
    yield (
        f"{'joint':<{width}} {'URDF type':<18} {'Pinocchio':<26} {'nq':>2} {'nv':>2} "
        f"{'lower':>9} {'upper':>9} {'speed':>8}"
    )
    for r in rows:
        yield (
            f"{r.name:<{width}} {r.urdf_type:<18} {r.pinocchio:<26} {r.nq:>2} {r.nv:>2} "
            f"{_fmt(r.lower):>9} {_fmt(r.upper):>9} {_fmt(r.speed):>8}"
            + (f"  {r.note}" if r.note else "")
        ).rstrip()
    if any(r.urdf_type.endswith("*") for r in rows):
        yield "(* not in the URDF: the URDF type of its Pinocchio joint)"
