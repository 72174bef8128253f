"""The study-file form of a task type, held in the task's own file: its ``[[tasks]]`` keys with
their docs (the TOML schema the study validator checks), how reports draw it and whether the
tool must reach it, and the builder of the task object from the table's values.

A task file ends with ``STUDY = shipped_kind(TaskKind(...))``; the study layer's task registry
registers every shipped kind from :data:`SHIPPED_KINDS`, and plugins from the entry-point group
``cgactl.tasks``.

Every ``[[tasks]]`` table takes ``name`` and ``type``, ``velocity`` [length/s] (the entity
translates: the feed-forward term is exercised), ``frame`` (world | base: the chain's base
frame), ``check_reach`` (default true) and ``tip_offset`` [length] (added to a ``"tip"`` point).
An equality also takes ``gain`` [1/s] (a number or one per row), ``weight`` (default 1) and
``priority`` (0 = highest); an inequality (QP methods only) takes ``rate`` γ [1/s] (its
velocity damper: the distance may shrink at most at the rate γ·distance). Keys marked *tip*
accept ``"tip"``: the tool point (points and centres; a plane's ``offset``: the plane through
it) or the tool direction (``direction``) at the start configuration.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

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
#: What of a task's entity the tool must reach (:attr:`TaskKind.reach`): nothing (an obstacle,
#: a half-space, a point to look at), the entity itself, or the ball of a sphere.
REACH = ("", "entity", "ball")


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
    """A task type's study-file form.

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
        reach: what the tool must reach at every time of the run (:data:`REACH`).
    """

    name: str
    doc: str
    params: tuple[TaskParam, ...]
    build: Callable[[Mapping[str, Any]], Any]
    inequality: bool = False
    entity: str = ""
    reference: bool = False
    unit: str = "length"
    reach: str = ""


#: The shipped task types' kinds, in the order their files register them.
SHIPPED_KINDS: list[TaskKind] = []


def shipped_kind(kind: TaskKind) -> TaskKind:
    """Add a shipped task type's kind (its file's ``STUDY``); returns it."""
    SHIPPED_KINDS.append(kind)
    return kind


def equality_args(values: Mapping[str, Any]) -> dict[str, Any]:
    """The constructor keywords of an equality: name, gain [1/s], weight and priority."""
    return {"name": values["name"], "gain": np.asarray(values["gain"], dtype=float),
            "weight": values["weight"], "priority": values["priority"]}  # fmt: skip


def moving_args(values: Mapping[str, Any]) -> dict[str, Any]:
    """The velocity [length/s] of a translating target."""
    return {"velocity": np.asarray(values["velocity"], dtype=float)}


def inequality_args(values: Mapping[str, Any]) -> dict[str, Any]:
    """The constructor keywords of an inequality: name, rate γ [1/s] and velocity."""
    return {"name": values["name"], "rate": values["rate"], **moving_args(values)}


def target_args(values: Mapping[str, Any], inequality: bool = False) -> dict[str, Any]:
    """The keywords shared by every task with a (possibly moving) target entity."""
    if inequality:
        return inequality_args(values)
    return {**equality_args(values), **moving_args(values)}


NORMAL = TaskParam("normal", "direction", None, "plane normal n (normalised)")
OFFSET = TaskParam("offset", "offset", None, "n·x = offset on the plane [length]", tip=True)
CENTRE = TaskParam("centre", "point", None, "centre [length]", tip=True)
RADIUS = TaskParam("radius", "number", None, "radius > 0 [length]")
POINT = TaskParam("point", "point", None, "a point [length]", tip=True)
DIRECTION = TaskParam("direction", "direction", None, "direction (normalised)", tip=True)
