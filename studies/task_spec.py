"""The task part of a study file: ``[[tasks]]`` tables and each method's ``tasks`` list.

- ``[[tasks]]``: ``name``, ``type`` (the task registry, :mod:`studies.tasks`) and the type's
  keys; validated here (unknown keys, degenerate entities: a zero normal or direction, a radius
  ≤ 0), each problem a :class:`StudySpecError` naming the file and the key.
- ``[reference]`` + the methods' ``k1``/``k2`` keep meaning the paper's pair: a study with a
  reference has the implicit tasks ``position`` (gain k1) and ``orientation`` (gain k2, the
  method's ``orientation_mode``; priority 1 under ``combination = "priority"``), which
  ``[[tasks]]`` may not redefine. A study with only ``[[tasks]]`` needs no reference: its
  reference is the tool's start pose (a set-point, for the figures), and its methods take their
  gains from the tasks.
- A method's ``tasks = [names]`` picks the tasks it controls (default: all); the study's other
  tasks are evaluated and recorded as monitors (e.g. the obstacle a pseudo-inverse method does
  not know about). An inequality in a method whose kind cannot keep one (every kind but qp) is
  a StudySpecError saying to use a qp method.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cgactl.errors import CgaError
from cgactl.studies.errors import StudySpecError
from cgactl.studies.tasks import (
    COMMON_KEYS,
    EQUALITY_KEYS,
    FRAMES,
    INEQUALITY_KEYS,
    TASKS,
    TaskKind,
)
from cgactl.studies.toml_reader import TableReader

#: The tasks a [reference] implies, in this order.
IMPLICIT_TASKS = ("position", "orientation")
#: The reference a study with only [[tasks]] gets: the tool's start pose.
START_POSE_REFERENCE = {
    "type": "setpoint", "position": "tip", "direction": "tip", "check_reach": False,
}  # fmt: skip
#: Metrics that exist once per task as ``<metric>:<task name>``.
PER_TASK_METRICS = ("residual_max_ss", "constraint_violation_max", "clearance_min")


@dataclass(frozen=True)
class TaskSpec:
    """One validated ``[[tasks]]`` table: ``values`` holds every key the type uses (defaults
    filled in; ``"tip"`` kept, resolved when a case runs)."""

    name: str
    type: str
    frame: str
    check_reach: bool
    values: tuple[tuple[str, Any], ...]

    @property
    def kind(self) -> TaskKind:
        """The registry entry of the task's type."""
        return TASKS.get(self.type)

    def value(self, key: str) -> Any:
        """The value of a key (None when absent)."""
        return dict(self.values).get(key)


def _param_value(r: TableReader, param: Any) -> Any:
    value = r.table[param.key]
    if param.tip and value == "tip":
        return "tip"
    if param.type in ("point", "direction"):
        vec = r.vector(param.key, (3,))
        if param.type == "direction" and float(np.linalg.norm(vec)) == 0.0:
            raise r.error(param.key, f"must be a non-zero direction, got {list(vec)}")
        return vec
    if param.type == "q":
        if value == "nominal":
            return "nominal"
        return r.vector(param.key, range(1, 64))
    if param.type == "rotation":
        return r.vector(param.key, (3,))
    number = r.number(param.key)
    if param.key == "radius" and not number > 0.0:
        raise r.error(param.key, f"a radius must be > 0 [length], got {number}")
    return number


def parse_task(file: str, index: int, table: Any, reference: bool) -> TaskSpec:
    """A validated ``[[tasks]]`` table (``reference``: whether the study has a [reference])."""
    prefix = f"tasks[{index}]"
    head = TableReader(file, table, prefix, list(table) if isinstance(table, Mapping) else [])
    type_name = head.string("type", choices=TASKS.names())
    kind = TASKS.get(type_name)
    solver_keys = INEQUALITY_KEYS if kind.inequality else EQUALITY_KEYS
    r = TableReader(file, table, prefix,
                    COMMON_KEYS + solver_keys + tuple(p.key for p in kind.params))  # fmt: skip
    name = r.string("name")
    if not name.replace("_", "").replace("-", "").isalnum():
        raise r.error("name", f"{name!r} must use letters, digits, '-' and '_' only")
    values: dict[str, Any] = {"name": name}
    for param in kind.params:
        if r.has(param.key):
            values[param.key] = _param_value(r, param)
        elif param.default is None:
            raise r.error(param.key, f"is required for a {type_name!r} task")
        elif param.default != "absent":
            values[param.key] = param.default
    targets = [p.key for p in kind.params if p.type in ("point", "direction")]
    if kind.reference and not any(k in values for k in targets) and not reference:
        raise r.error(
            "type",
            f"a {type_name!r} task without a target follows the study's "
            "[reference], and this study has none: give the target or a [reference]",
        )
    values["velocity"] = r.vector("velocity", (3,), [0.0, 0.0, 0.0])
    values["tip_offset"] = r.vector("tip_offset", (3,), [0.0, 0.0, 0.0])
    if kind.inequality:
        values["rate"] = r.number("rate", 1.0, positive=True)
    else:
        values["gain"] = r.gain("gain", 1.0, range(1, 64))
        values["weight"] = r.number("weight", 1.0, positive=True)
        priority = r.number("priority", 0)
        if priority < 0 or priority != int(priority):
            raise r.error("priority", f"must be an integer ≥ 0 (0 = highest), got {priority}")
        values["priority"] = int(priority)
    spec = TaskSpec(name, type_name, r.string("frame", "world", FRAMES),
                    r.boolean("check_reach", True), tuple(values.items()))  # fmt: skip
    if not any(v in ("tip", "nominal") for v in values.values()):
        try:  # everything else the task object checks (a zero normal after all...)
            kind.build(values)
        except CgaError as exc:
            raise StudySpecError(file, prefix, f"the task cannot be built: {exc}") from exc
    return spec


def parse_tasks(file: str, data: Mapping[str, Any]) -> tuple[TaskSpec, ...]:
    """Every ``[[tasks]]`` table of a study document (empty when it has none)."""
    raw = data.get("tasks")
    if raw is None:
        return ()
    if not isinstance(raw, list) or not raw:
        raise StudySpecError(file, "tasks", "must be one or more [[tasks]] tables", TASKS.names())
    reference = "reference" in data
    specs = tuple(parse_task(file, k, table, reference) for k, table in enumerate(raw))
    seen: set[str] = set()
    for k, spec in enumerate(specs):
        if spec.name in seen:
            raise StudySpecError(file, f"tasks[{k}].name", f"duplicate task name {spec.name!r}")
        seen.add(spec.name)
        if reference and spec.name in IMPLICIT_TASKS:
            raise StudySpecError(
                file, f"tasks[{k}].name",
                f"{spec.name!r} is the task the [reference] implies; name this one otherwise",
            )  # fmt: skip
    return specs


def study_task_names(tasks: Sequence[TaskSpec], reference: bool) -> list[str]:
    """Every task name of a study: the implicit pair (with a reference), then [[tasks]]."""
    return [*(IMPLICIT_TASKS if reference else ()), *(t.name for t in tasks)]


def check_method_tasks(
    file: str, methods: Sequence[Any], tasks: Sequence[TaskSpec], reference: bool
) -> None:
    """Each method's ``tasks`` list against the study's tasks and the method's kind."""
    from cgactl.studies.methods import METHODS

    names = study_task_names(tasks, reference)
    by_name = {t.name: t for t in tasks}
    for k, method in enumerate(methods):
        if not tasks and method.tasks is None:
            continue  # the paper's law (TaskLaw), as before tasks existed
        key = f"methods[{k}].tasks"
        kind = METHODS.get(method.kind)
        if kind.build_tasks is None:
            raise StudySpecError(file, f"methods[{k}].kind",
                                 f"kind {method.kind!r} cannot run task lists",
                                 [n for n, e in METHODS.items() if e.build_tasks])  # fmt: skip
        chosen = list(names if method.tasks is None else method.tasks)
        for name in chosen:
            if name not in names:
                raise StudySpecError(file, key, f"unknown task {name!r}", names)
            spec = by_name.get(name)
            if spec is not None and spec.kind.inequality and not kind.inequalities:
                raise StudySpecError(
                    file, key,
                    f"task {name!r} is an inequality ({spec.type}): a {method.kind!r} method "
                    "cannot keep it; use a qp method (kind = 'qp') or leave it out of tasks",
                )  # fmt: skip
        if len(set(chosen)) != len(chosen):
            raise StudySpecError(file, key, f"lists a task twice: {chosen}")
        equalities = [n for n in chosen if n not in by_name or not by_name[n].kind.inequality]
        if not equalities:
            raise StudySpecError(file, key, "needs at least one equality task", names)


def task_metric_known(name: str, tasks: Sequence[TaskSpec], reference: bool) -> bool:
    """Whether ``name`` is a per-task metric ``<metric>:<task>`` of this study."""
    metric, _, task = name.partition(":")
    return metric in PER_TASK_METRICS and task in study_task_names(tasks, reference)
