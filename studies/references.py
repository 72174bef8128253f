"""The reference registry: every ``type`` a study's ``[reference]`` table may name, with its
keys (the TOML schema the validator checks), docs and the builder of the reference object.

Every ``[reference]`` also takes ``frame`` (world | base: the chain's base frame),
``check_reach`` and ``reach_margin`` [length]. Keys marked *tip* accept the string ``"tip"``:
the tool point (``centre``, ``offset``, ``position``; plus ``centre_offset``) or the tool
direction (``direction``) at the start configuration. Lengths are in the robot's unit, times in
s, angles in rad. Another package adds a type through the entry-point group
``cgactl.references`` with a :class:`ReferenceKind`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from cgactl.errors import InvalidInputError
from cgactl.registry import Registry
from cgactl.studies.errors import StudySpecError
from cgactl.studies.toml_reader import TableReader

COMMON_KEYS = ("type", "frame", "check_reach", "reach_margin")
FRAMES = ("world", "base")
PLANES = ("xy", "yz", "zx", "xz", "yx", "zy")
PARAM_TYPES = ("vector", "number", "vector_or_number", "plane", "kinds")
TIP_KEYS = ("centre", "offset", "position", "direction")
Vector = tuple[float, float, float]


@dataclass(frozen=True)
class Param:
    """One key of a reference type: ``type`` (vector: 3 numbers; number; vector_or_number;
    plane: one of :data:`PLANES`; kinds: three of "sin"/"cos"), its ``default`` (None:
    required), a ``doc`` line with the unit, and whether ``"tip"`` is accepted."""

    key: str
    type: str
    default: Any
    doc: str
    tip: bool = False

    def read(self, reader: TableReader) -> Any:
        """The value from a [reference] table (StudySpecError naming file and key)."""
        value = reader.table[self.key]
        if self.tip and value == "tip":
            return "tip"  # resolved from the start configuration when the case runs
        if self.type == "vector" or (self.type == "vector_or_number" and isinstance(value, list)):
            return reader.vector(self.key, (3,))
        if self.type == "plane":
            return reader.string(self.key, choices=PLANES)
        if self.type == "kinds":
            ok = isinstance(value, list) and len(value) == 3 and set(value) <= {"sin", "cos"}
            if not ok:
                raise reader.error(self.key, f"must be 3 of 'sin'/'cos', got {value!r}",
                                   ["sin", "cos"])  # fmt: skip
            return tuple(value)
        return reader.number(self.key)


@dataclass(frozen=True)
class ReferenceKind:
    """A registered reference type: ``doc`` line, its ``params`` and ``build(values)`` with
    every parameter present (defaults filled in, "tip" resolved), returning an object with
    ``sample(t) -> cgactl.control.ReferenceSample``."""

    name: str
    doc: str
    params: tuple[Param, ...]
    build: Callable[[Mapping[str, Any]], Any]


def _check(kind: ReferenceKind) -> None:
    if not isinstance(kind, ReferenceKind):
        raise InvalidInputError(
            f"a reference entry must be a ReferenceKind, got {type(kind).__name__}"
        )
    bad = [p.type for p in kind.params if p.type not in PARAM_TYPES]
    if bad:
        raise InvalidInputError(f"reference {kind.name!r}: unknown parameter types {bad}")


REFERENCES: Registry[ReferenceKind] = Registry("reference type", "cgactl.references", _check)

_DOWN: Vector = (0.0, 0.0, -1.0)
_UP: Vector = (0.0, 0.0, 1.0)
_ZERO: Vector = (0.0, 0.0, 0.0)


def _direction(default: Vector = _DOWN) -> Param:
    return Param("direction", "vector", default, "unit tool direction n_ref", tip=True)


def _offset() -> Param:
    return Param("centre_offset", "vector", _ZERO, "added to a 'tip' centre [length]")


def _circle(v: Mapping[str, Any]) -> Any:
    from cgactl.control import CircleReference

    return CircleReference(
        centre=np.asarray(v["centre"]), radius=float(v["radius"]), omega=float(v["omega"]),
        plane=str(v["plane"]), phase=float(v["phase"]), direction=np.asarray(v["direction"]),
    )  # fmt: skip


def _biped(motion: str) -> Callable[[Mapping[str, Any]], Any]:
    def build(v: Mapping[str, Any]) -> Any:
        from dataclasses import replace

        from cgactl.control import BipedHipReference

        ref = getattr(BipedHipReference, motion)()
        return replace(ref, direction=np.asarray(v["direction"])) if v.get("given") else ref

    return build


def _hip(v: Mapping[str, Any]) -> Any:
    from cgactl.control import BipedHipReference

    return BipedHipReference(
        np.asarray(v["offset"]), np.asarray(v["amplitude"]),
        np.broadcast_to(np.asarray(v["omega"], dtype=float), (3,)).copy(), tuple(v["kinds"]),
        np.asarray(v["direction"]),
    )  # fmt: skip


def _setpoint(v: Mapping[str, Any]) -> Any:
    from cgactl.control import SetPoint

    return SetPoint(np.asarray(v["position"]), np.asarray(v["direction"]))


def _oscillation(v: Mapping[str, Any]) -> Any:
    from cgactl.control import OscillationReference

    return OscillationReference(
        centre=np.asarray(v["centre"], dtype=float), axis=np.asarray(v["axis"], dtype=float),
        amplitude=float(v["amplitude"]), omega=float(v["omega"]),
        direction=np.asarray(v["direction"], dtype=float),
    )  # fmt: skip


def _out_and_back(v: Mapping[str, Any]) -> Any:
    from cgactl.control import OutAndBackReference

    return OutAndBackReference(
        centre=np.asarray(v["centre"], dtype=float), axis=np.asarray(v["axis"], dtype=float),
        amplitude=float(v["amplitude"]), period=float(v["period"]),
        direction=np.asarray(v["direction"], dtype=float),
    )  # fmt: skip


REFERENCES.register("circle", ReferenceKind(
    "circle", "x(t) = centre + radius (cos(ωt + phase) a + sin(ωt + phase) b), fixed direction "
    "(eq. 46 by default)",
    (Param("centre", "vector", (0.75, 0.0, 0.75), "circle centre [length]", tip=True),
     _offset(), Param("radius", "number", 0.45, "radius [length]"),
     Param("omega", "number", 2.0, "angular rate [rad/s]"),
     Param("plane", "plane", "yz", "the two axes (a, b) of the circle's plane"),
     Param("phase", "number", 0.0, "phase at t = 0 [rad]"), _direction()),
    _circle))  # fmt: skip
_BIPED_MOTIONS = (
    ("vertical", "x_ref of section 7.2: raise and lower the hip"),
    ("lateral", "x_ref1 of section 7.2: sway sideways"),
    ("elliptical", "x_ref2 of section 7.2: a circle in the y-z plane"),
)
for _motion, _text in _BIPED_MOTIONS:
    REFERENCES.register(f"biped_{_motion}", ReferenceKind(
        f"biped_{_motion}", f"{_text} (paper scene units)", (_direction(_UP),),
        _biped(_motion)))  # fmt: skip
REFERENCES.register("hip", ReferenceKind(
    "hip", "x(t) = offset + amplitude · f(ω t) per axis, f = sin or cos (a custom hip path)",
    (Param("offset", "vector", _ZERO, "centre of the motion [length]", tip=True),
     Param("amplitude", "vector", _ZERO, "per-axis amplitude [length]"),
     Param("omega", "vector_or_number", 1.0, "angular rate, scalar or per axis [rad/s]"),
     Param("kinds", "kinds", ("sin", "sin", "sin"), "sin or cos per axis"),
     _direction(_UP)),
    _hip))  # fmt: skip
REFERENCES.register("setpoint", ReferenceKind(
    "setpoint", "a constant target point and direction",
    (Param("position", "vector", None, "target point [length]", tip=True), _direction()),
    _setpoint))  # fmt: skip
REFERENCES.register("oscillation", ReferenceKind(
    "oscillation", "x(t) = centre + amplitude · sin(ω t) · axis, fixed direction",
    (Param("centre", "vector", _ZERO, "centre of the motion [length]", tip=True), _offset(),
     Param("axis", "vector", (1.0, 0.0, 0.0), "direction of the motion (normalised)"),
     Param("amplitude", "number", 0.1, "amplitude [length]"),
     Param("omega", "number", 1.0, "angular rate [rad/s]"), _direction()),
    _oscillation))  # fmt: skip
REFERENCES.register("out_and_back", ReferenceKind(
    "out_and_back", "x(t) = centre + amplitude · sin²(π t / period) · axis for t < period, "
    "then centre: out and back once (C¹)",
    (Param("centre", "vector", _ZERO, "start and end point [length]", tip=True), _offset(),
     Param("axis", "vector", (1.0, 0.0, 0.0), "direction of the motion (normalised)"),
     Param("amplitude", "number", 0.1, "how far out [length]"),
     Param("period", "number", 4.0, "duration of the excursion [s]"), _direction()),
    _out_and_back))  # fmt: skip


def parse_reference(file: str, table: Any) -> dict[str, Any]:
    """A validated [reference] table: ``type``, ``frame``, ``check_reach``, ``reach_margin``
    and the type's parameters that the file sets (StudySpecError names the key)."""
    if not isinstance(table, Mapping) or "type" not in table:
        raise StudySpecError(file, "reference.type", "is required", REFERENCES.names())
    kind_name = table["type"]
    if not isinstance(kind_name, str) or kind_name not in REFERENCES:
        raise StudySpecError(
            file, "reference.type", f"unknown value {kind_name!r}", REFERENCES.names()
        )
    kind = REFERENCES.get(kind_name)
    r = TableReader(file, table, "reference", COMMON_KEYS + tuple(p.key for p in kind.params))
    out: dict[str, Any] = {"type": kind_name}
    out["frame"] = r.string("frame", "world", FRAMES)
    out["check_reach"] = r.boolean("check_reach", True)
    out["reach_margin"] = r.number("reach_margin", 0.0)
    for param in kind.params:
        if r.has(param.key):
            out[param.key] = param.read(r)
        elif param.default is None:
            raise r.error(param.key, f"is required for a {kind_name!r} reference")
    return out


def build_reference(reference: Mapping[str, Any], tip: Any) -> Any:
    """The reference object of a parsed [reference] table, "tip" values resolved from the
    ``(4, 4)`` tool pose ``tip`` (in the reference's frame)."""
    kind = REFERENCES.get(reference["type"])
    values: dict[str, Any] = {"given": "direction" in reference}
    for param in kind.params:
        values[param.key] = reference.get(param.key, param.default)
    for key in ("centre", "offset", "position"):  # "tip": the tool point at the start
        if values.get(key) == "tip":
            values[key] = tip[:3, 3] + np.asarray(values.get("centre_offset", _ZERO))
    if values.get("direction") == "tip":  # the tool direction at the start (pose z axis)
        values["direction"] = tip[:3, 2]
    return kind.build(values)
