"""The task registry: every ``type`` a study's ``[[tasks]]`` table may name, with its keys (the
TOML schema the validator checks), its docs and the builder of the task object.

Every ``[[tasks]]`` table takes ``name`` and ``type``, ``velocity`` [length/s] (the entity
translates: the feed-forward term is exercised), ``frame`` (world | base: the chain's base
frame), ``check_reach`` (default true) and ``tip_offset`` [length] (added to a ``"tip"`` point).
An equality also takes ``gain`` [1/s] (a number or one per row), ``weight`` (default 1) and
``priority`` (0 = highest); an inequality (QP methods only) takes ``rate`` γ [1/s] (its
velocity damper: the distance may shrink at most at the rate γ·distance). Keys marked *tip*
accept ``"tip"``: the tool point (points and centres; a plane's ``offset``: the plane through
it) or the tool direction (``direction``) at the start configuration.

Another package adds a type through the entry-point group ``cgactl.tasks`` with a
:class:`TaskKind` whose ``build(values)`` returns a task of ``cgactl.control.tasks``' protocol
(and, for the ``pinocchio`` method, registers its Euclidean twin in
``baselines.euclidean_tasks.EUCLIDEAN_TWINS``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from cgactl.errors import InvalidInputError
from cgactl.registry import Registry

#: Keys of every [[tasks]] table; EQUALITY_KEYS / INEQUALITY_KEYS add the solver's ones.
COMMON_KEYS = ("name", "type", "velocity", "frame", "check_reach", "tip_offset")
EQUALITY_KEYS = ("gain", "weight", "priority")
INEQUALITY_KEYS = ("rate",)
FRAMES = ("world", "base")
#: ``point``: a position [length] (moves with the frame); ``direction``: a direction (rotates);
#: ``offset``: a plane's offset along its ``normal`` [length]; ``number``; ``q``: a joint list
#: or "nominal"; ``rotation``: roll, pitch, yaw [rad] (R = Rz(yaw) Ry(pitch) Rx(roll)), or
#: "tip" (the tool's orientation at the start).
PARAM_TYPES = ("point", "direction", "offset", "number", "q", "rotation")
#: The units a residual's rows may have (:attr:`TaskKind.unit`).
UNITS = ("length", "rad", "1")
#: How reports draw a task's entity and how its reach is checked.
ENTITIES = ("plane", "sphere", "line", "circle", "point", "")


@dataclass(frozen=True)
class TaskParam:
    """One key of a task type: ``type`` (:data:`PARAM_TYPES`), ``default`` (None: required;
    ``"absent"``: optional, left out when not given), a ``doc`` line with the unit, and
    whether ``"tip"`` is accepted."""

    key: str
    type: str
    default: Any
    doc: str
    tip: bool = False


@dataclass(frozen=True)
class TaskKind:
    """A registered task type.

    Attributes:
        name: the study ``type``.
        doc: one-line description (residual and units).
        params: its own keys.
        build: ``values -> task``, with every parameter present (defaults filled in, "tip"
            resolved, everything in the chain's base frame) and ``name``, ``velocity`` and
            ``gain``/``weight``/``priority`` or ``rate``.
        inequality: a QP-only constraint.
        entity: what the reports draw and the reach check measures (:data:`ENTITIES`).
        reference: the task follows the study's [reference] when its target keys are absent.
        unit: the residual's unit, per group of rows in order: ``"length"`` (the robot's
            length unit), ``"rad"`` or ``"1"`` (a difference of unit vectors), e.g. ``"1,
            length"`` for the six Plücker rows (direction, moment) of a line.
    """

    name: str
    doc: str
    params: tuple[TaskParam, ...]
    build: Callable[[Mapping[str, Any]], Any]
    inequality: bool = False
    entity: str = ""
    reference: bool = False
    unit: str = "length"


def _check(kind: TaskKind) -> None:
    if not isinstance(kind, TaskKind):
        raise InvalidInputError(f"a task entry must be a TaskKind, got {type(kind).__name__}")
    bad = [p.type for p in kind.params if p.type not in PARAM_TYPES]
    units = [u.strip() for u in kind.unit.split(",")]
    if not set(units) <= set(UNITS):
        raise InvalidInputError(f"task type {kind.name!r}: units {units} not all in {UNITS}")
    if bad or kind.entity not in ENTITIES:
        raise InvalidInputError(f"task type {kind.name!r}: bad parameter types {bad} or entity")


TASKS: Registry[TaskKind] = Registry("task type", "cgactl.tasks", _check)


def _equality(values: Mapping[str, Any]) -> dict[str, Any]:
    return {"name": values["name"], "gain": np.asarray(values["gain"], dtype=float),
            "weight": values["weight"], "priority": values["priority"]}  # fmt: skip


def _moving(values: Mapping[str, Any]) -> dict[str, Any]:
    return {"velocity": np.asarray(values["velocity"], dtype=float)}


def _inequality(values: Mapping[str, Any]) -> dict[str, Any]:
    return {"name": values["name"], "rate": values["rate"], **_moving(values)}


def _plane_task(cls_name: str, inequality: bool = False) -> Callable[[Mapping[str, Any]], Any]:
    def build(v: Mapping[str, Any]) -> Any:
        from cgactl.control import tasks

        cls = getattr(tasks, cls_name)
        common = _inequality(v) if inequality else {**_equality(v), **_moving(v)}
        return cls(normal=v["normal"], offset=v["offset"], **common)

    return build


def _sphere_task(cls_name: str, inequality: bool = False) -> Callable[[Mapping[str, Any]], Any]:
    def build(v: Mapping[str, Any]) -> Any:
        from cgactl.control import tasks

        cls = getattr(tasks, cls_name)
        common = _inequality(v) if inequality else {**_equality(v), **_moving(v)}
        return cls(centre=v["centre"], radius=v["radius"], **common)

    return build


def _line_task(cls_name: str) -> Callable[[Mapping[str, Any]], Any]:
    def build(v: Mapping[str, Any]) -> Any:
        from cgactl.control import tasks

        cls = getattr(tasks, cls_name)
        return cls(point=v["point"], direction=v["direction"], **_equality(v), **_moving(v))

    return build


def _circle(v: Mapping[str, Any]) -> Any:
    from cgactl.control.tasks import PointOnCircle

    return PointOnCircle(centre=v["centre"], normal=v["normal"], radius=v["radius"],
                         **_equality(v), **_moving(v))  # fmt: skip


def _look_at(v: Mapping[str, Any]) -> Any:
    from cgactl.control.tasks import AxisThroughPoint

    return AxisThroughPoint(v["point"], **_equality(v), **_moving(v))


def _position(v: Mapping[str, Any]) -> Any:
    from cgactl.control.tasks import PositionTask

    if v.get("point") is None:
        return PositionTask(**_equality(v))
    return PositionTask(v["point"], **_equality(v), **_moving(v))


def _direction(v: Mapping[str, Any]) -> Any:
    from cgactl.control.tasks import DirectionTask

    return DirectionTask(v.get("direction"), **_equality(v))


def _line(v: Mapping[str, Any]) -> Any:
    from cgactl.control.tasks import LineTask

    return LineTask(**_equality(v))


def _pose(v: Mapping[str, Any]) -> Any:
    from cgactl.control.tasks import PoseTask

    if v.get("point") is None:
        return PoseTask(rotation=v["rotation"], **_equality(v))
    return PoseTask(v["point"], rotation=v["rotation"], **_equality(v), **_moving(v))


def _posture(v: Mapping[str, Any]) -> Any:
    from cgactl.control.tasks import PostureTask

    return PostureTask(v["q"], **_equality(v))


def _param(key: str, type_: str, default: Any, doc: str, tip: bool = False) -> TaskParam:
    return TaskParam(key, type_, default, doc, tip)


_NORMAL = _param("normal", "direction", None, "plane normal n (normalised)")
_OFFSET = _param("offset", "offset", None, "n·x = offset on the plane [length]", tip=True)
_CENTRE = _param("centre", "point", None, "centre [length]", tip=True)
_RADIUS = _param("radius", "number", None, "radius > 0 [length]")
_POINT = _param("point", "point", None, "a point [length]", tip=True)
_DIRECTION = _param("direction", "direction", None, "direction (normalised)", tip=True)

for _name, _doc, _params, _build, _extra in (
    ("position", "tool point at a point (or the reference): x' − x_ref [length], 3 rows",
     (_param("point", "point", "absent", "target point [length] (absent: the reference)",
             tip=True),), _position, {"entity": "point", "reference": True}),
    ("direction", "tool direction along a direction (or the reference's): n' − n_ref, 3 rows "
     "(2 independent)", (_param("direction", "direction", "absent", "target direction "
                                "(absent: the reference)", tip=True),), _direction,
     {"reference": True, "unit": "1"}),
    ("line", "tool line on the reference line: L' − L_ref on six Plücker rows (4 independent)",
     (), _line, {"reference": True, "unit": "1, length"}),
    ("pose", "tool frame at a pose: (x' − x_ref [length], 2 sgn(w) v of the error rotor w + v "
     "[rad]), 6 rows", (_param("point", "point", "absent", "target point [length] (absent: the "
                               "reference)", tip=True),
                        _param("rotation", "rotation", None, "target orientation: roll, pitch, "
                               "yaw [rad] or 'tip'", tip=True)), _pose,
     {"entity": "point", "reference": True, "unit": "length, rad"}),
    ("posture", "joints toward q_ref: q − q_ref [rad], dof rows (for the lowest priority)",
     (_param("q", "q", "nominal", "q_ref [rad]: a list or 'nominal'"),), _posture,
     {"unit": "rad"}),
    ("point_on_plane", "tool point on a plane: X'·π = n·x' − d [length], 1 row",
     (_NORMAL, _OFFSET), _plane_task("PointOnPlane"), {"entity": "plane"}),
    ("point_on_sphere", "tool point on a sphere: |x' − c| − ρ [length], 1 row",
     (_CENTRE, _RADIUS), _sphere_task("PointOnSphere"), {"entity": "sphere"}),
    ("point_on_line", "tool point on a line: X'·L = n × (x' − p) [length], 3 rows (2 "
     "independent)", (_POINT, _DIRECTION), _line_task("PointOnLine"), {"entity": "line"}),
    ("point_on_circle", "tool point on a circle: (height above its plane, |x' − c| − ρ) "
     "[length], 2 rows", (_CENTRE, _NORMAL, _RADIUS), _circle, {"entity": "circle"}),
    ("axis_through_point", "tool axis through a point ('look at'): P·L' = n' × (p − c') "
     "[length], 3 rows (2 independent)", (_POINT,), _look_at, {"entity": "point"}),
    ("axis_on_line", "tool axis onto a line, same orientation: L' − L on six Plücker rows "
     "(4 independent)", (_POINT, _DIRECTION), _line_task("AxisOnLine"),
     {"entity": "line", "unit": "1, length"}),
    ("axis_in_plane", "tool axis in a plane: (n'·n_π [1], n_π·x' − d [length]), 2 rows",
     (_NORMAL, _OFFSET), _plane_task("AxisInPlane"),
     {"entity": "plane", "unit": "1, length"}),
    ("axis_tangent_to_sphere", "tool axis tangent to a sphere: |s·L'| − ρ = distance from c to "
     "the axis − ρ [length], 1 row (c off the tool axis: 'tip' needs a sideways tip_offset)",
     (_CENTRE, _RADIUS), _sphere_task("AxisTangentToSphere"),
     {"entity": "sphere"}),
    ("inside_sphere", "tool point inside a sphere: ρ − |x' − c| ≥ 0 [length] (QP only)",
     (_CENTRE, _RADIUS), _sphere_task("InsideSphere", True),
     {"entity": "sphere", "inequality": True}),
    ("outside_sphere", "tool point outside a spherical obstacle: |x' − c| − ρ ≥ 0 [length] "
     "(QP only)", (_CENTRE, _RADIUS), _sphere_task("OutsideSphere", True),
     {"entity": "sphere", "inequality": True}),
    ("above_plane", "tool point in the half-space n·x ≥ d: n·x' − d ≥ 0 [length] (QP only)",
     (_NORMAL, _OFFSET), _plane_task("AbovePlane", True),
     {"entity": "plane", "inequality": True}),
):  # fmt: skip
    TASKS.register(_name, TaskKind(_name, _doc, _params, _build, **_extra))
