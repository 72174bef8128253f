"""The task registry: every ``type`` a study's ``[[tasks]]`` table may name, with its keys (the
TOML schema the validator checks), its docs and the builder of the task object. Each shipped
type's entry is the ``STUDY`` record in its own file (:mod:`cgactl.control.tasks.schema`
describes the keys every table takes); this module registers them and checks the entries.

Another package adds a type through the entry-point group ``cgactl.tasks`` with a
:class:`TaskKind` whose ``build(values)`` returns a task of ``cgactl.control.tasks``' protocol
(and, for the ``pinocchio`` method, registers its Euclidean twin, a
``baselines.twins.EuclideanTwin`` record, in the entry-point group ``cgactl.euclidean_tasks``).
"""

from __future__ import annotations

import cgactl.control.tasks  # noqa: F401  # each shipped task file adds its kind
from cgactl.control.tasks.schema import (
    COMMON_KEYS,
    ENTITIES,
    EQUALITY_KEYS,
    FRAMES,
    INEQUALITY_KEYS,
    PARAM_TYPES,
    REACH,
    SHIPPED_KINDS,
    UNITS,
    TaskKind,
    TaskParam,
)
from cgactl.errors import InvalidInputError
from cgactl.registry import Registry

__all__ = ["COMMON_KEYS", "ENTITIES", "EQUALITY_KEYS", "FRAMES", "INEQUALITY_KEYS",
           "PARAM_TYPES", "REACH", "TASKS", "UNITS", "TaskKind", "TaskParam"]  # fmt: skip


def _check(kind: TaskKind) -> None:
    if not isinstance(kind, TaskKind):
        raise InvalidInputError(f"a task entry must be a TaskKind, got {type(kind).__name__}")
    bad = [p.type for p in kind.params if p.type not in PARAM_TYPES]
    units = [u.strip() for u in kind.unit.split(",")]
    if not set(units) <= set(UNITS):
        raise InvalidInputError(f"task type {kind.name!r}: units {units} not all in {UNITS}")
    if bad or kind.entity not in ENTITIES or kind.reach not in REACH:
        raise InvalidInputError(
            f"task type {kind.name!r}: bad parameter types {bad}, entity or reach"
        )


TASKS: Registry[TaskKind] = Registry("task type", "cgactl.tasks", _check)
for _kind in SHIPPED_KINDS:
    TASKS.register(_kind.name, _kind)
