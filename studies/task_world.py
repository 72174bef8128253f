"""A task study's tasks at case time: ``"tip"`` values resolved from the start configuration,
entities moved from the world (or base) frame into the chain's base frame, the reach of each
entity checked, and the :class:`~cgactl.control.tasks.TaskStack` a method controls.

Frames: a ``[[tasks]]`` table's points and directions are in its ``frame`` (world by default);
the controllers work in the chain's base frame, so points p map to ``Rᵀ(p − t)``, directions to
``Rᵀ n`` and a plane's offset d (n·x = d, unit n) to ``d − n·t`` for the base placement (R, t).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.studies.errors import UnreachableReferenceError
from cgactl.studies.spec import StudySpec
from cgactl.studies.task_spec import TaskSpec
from cgactl.studies.tasks import TASKS
from cgactl.studies.world import REACH_SAMPLES, chain_reach, tip_in_world

FloatArray = NDArray[np.float64]


def resolved_values(spec: TaskSpec, tip: FloatArray, q0: FloatArray) -> dict[str, Any]:
    """The task's values in its own frame with ``"tip"`` (``tip``: the tool pose there) and
    ``"nominal"`` (q0) resolved."""
    values = dict(spec.values)
    kind = TASKS.get(spec.type)
    point = tip[:3, 3] + np.asarray(values["tip_offset"])
    for param in kind.params:
        value = values.get(param.key)
        if param.type == "rotation" and not isinstance(value, str):
            values[param.key] = rpy_matrix(value)
        elif isinstance(value, str) and value == "tip":
            if param.type == "point":
                values[param.key] = point
            elif param.type == "direction":
                values[param.key] = tip[:3, 2]
            elif param.type == "rotation":
                values[param.key] = tip[:3, :3]
            else:  # a plane's offset: the plane through the tool point
                normal = np.asarray(values["normal"], dtype=float)
                values[param.key] = float(normal @ point / np.linalg.norm(normal))
        elif isinstance(value, str) and value == "nominal":
            values[param.key] = np.asarray(q0, dtype=float)
    return values


def rpy_matrix(rpy: Any) -> FloatArray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` of roll, pitch, yaw [rad] (the URDF convention)."""
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])  # fmt: skip


def to_frame(values: dict[str, Any], spec: TaskSpec, frame: FloatArray) -> dict[str, Any]:
    """Values moved by the inverse of the rigid placement ``frame`` (see the module docstring)."""
    R, t = frame[:3, :3], frame[:3, 3]
    out = dict(values)
    for param in TASKS.get(spec.type).params:
        value = values.get(param.key)
        if value is None:
            continue
        if param.type == "point":
            out[param.key] = R.T @ (np.asarray(value, dtype=float) - t)
        elif param.type == "direction" or param.type == "rotation":
            out[param.key] = R.T @ np.asarray(value, dtype=float)
    for param in TASKS.get(spec.type).params:
        if param.type == "offset":
            normal = np.asarray(values["normal"], dtype=float)
            out[param.key] = float(values[param.key]) - float(normal @ t / np.linalg.norm(normal))
    out["velocity"] = R.T @ np.asarray(values["velocity"], dtype=float)
    return out


def _entity_distance(
    entity: str, values: dict[str, Any], shift: FloatArray, o: FloatArray
) -> float:
    """Distance [length] from the point o to the entity translated by ``shift``."""
    if entity == "plane":
        n = np.asarray(values["normal"], dtype=float)
        n = n / np.linalg.norm(n)
        return abs(float(n @ o) - float(values["offset"]) - float(n @ shift))
    if entity in ("sphere", "circle"):
        c = np.asarray(values["centre"], dtype=float) + shift
        if entity == "sphere":
            return abs(float(np.linalg.norm(c - o)) - float(values["radius"]))
        n = np.asarray(values["normal"], dtype=float)
        n = n / np.linalg.norm(n)
        v = o - c
        height = float(n @ v)
        radial = float(np.linalg.norm(v - height * n))
        return float(np.hypot(height, radial - float(values["radius"])))
    if entity == "line":
        n = np.asarray(values["direction"], dtype=float)
        n = n / np.linalg.norm(n)
        return float(np.linalg.norm(np.cross(o - np.asarray(values["point"]) - shift, n)))
    if values.get("point") is None:
        return 0.0
    return float(np.linalg.norm(np.asarray(values["point"], dtype=float) + shift - o))


def task_reach_check(study: StudySpec, entry: Any, chain: str, spec: TaskSpec,
                     values: dict[str, Any]) -> None:  # fmt: skip
    """UnreachableReferenceError when the task's (world-frame) entity leaves the chain's reach
    bound at some time of the run."""
    kind = TASKS.get(spec.type)
    if not kind.reach or (kind.reference and values.get("point") is None):
        return
    origin, reach = chain_reach(entry, chain)
    velocity = np.asarray(values["velocity"], dtype=float)
    times = np.linspace(0.0, study.duration, REACH_SAMPLES)
    entity = kind.entity
    dist = np.array([_entity_distance(entity, values, t * velocity, origin) for t in times])
    if kind.reach == "ball":  # the ball must come within reach, not its surface
        centre = np.asarray(values["centre"], dtype=float)
        dist = np.array(
            [float(np.linalg.norm(centre + t * velocity - origin)) - float(values["radius"])
             for t in times]
        ).clip(min=0.0)  # fmt: skip
    worst = int(np.argmax(dist))
    if dist[worst] > reach:
        raise UnreachableReferenceError(
            f"task {spec.name!r} ({spec.type}): {study.robot} chain {chain!r} reaches at most "
            f"{reach:.4g} from its first joint at {np.round(origin, 4).tolist()}, but the "
            f"task's {kind.entity or 'target'} is {dist[worst]:.4g} away at t = "
            f"{times[worst]:.3g} s; move the entity (tasks.{spec.name})",
            float(dist[worst] - reach),
        )


def task_stack(
    study: StudySpec, method: Any, entry: Any, chain: str, q0: FloatArray
) -> tuple[Any, list[dict[str, Any]]]:
    """The method's :class:`TaskStack` for one chain (the tasks it controls; the study's others
    as monitors) and, for the reports, each [[tasks]] entity in the world frame."""
    from cgactl.control import DampedPinv, PlainPinv
    from cgactl.control.tasks import TaskStack

    spec_chain = entry.chain(chain)
    base = np.asarray(spec_chain.base_in_world, dtype=float)
    tip_world = tip_in_world(entry, chain, q0)
    tasks: dict[str, Any] = {}
    if study.reference_given:
        for task in method_law_tasks(method):
            tasks[task.name] = task
    drawn = []
    for spec in study.tasks:
        frame = base if spec.frame == "base" else np.eye(4)
        tip = np.linalg.inv(frame) @ tip_world
        values = resolved_values(spec, tip, q0)
        world = to_frame(values, spec, np.linalg.inv(frame))
        if spec.check_reach:
            task_reach_check(study, entry, chain, spec, world)
        tasks[spec.name] = TASKS.get(spec.type).build(to_frame(world, spec, base))
        drawing = _drawing(spec, world, tip_world[:3, 3])
        if drawing is not None:
            drawn.append(drawing)
    chosen = default_tasks(method, list(tasks)) if method.tasks is None else list(method.tasks)
    p = method.pinv
    pinv = PlainPinv() if p.type == "plain" else DampedPinv(p.alpha0, p.h_s, p.schedule)
    stack = TaskStack(
        [tasks[n] for n in chosen], pinv=pinv, h_measure=method.h_measure,
        monitors=[t for n, t in tasks.items() if n not in chosen],
    )  # fmt: skip
    return stack, drawn


def method_law_tasks(method: Any) -> list[Any]:
    """The implicit ``position`` (gain k1) and ``orientation`` (gain k2: a direction or line
    task by the method's orientation mode; priority 1 under ``combination = "priority"``) tasks
    of a [reference]."""
    from cgactl.control.tasks import DirectionTask, LineTask, PositionTask

    priority = 1 if method.combination == "priority" else 0
    k2 = np.asarray(method.k2, dtype=float)
    orientation: Any = (
        DirectionTask(name="orientation", gain=k2, priority=priority)
        if method.orientation_mode == "direction"
        else LineTask(name="orientation", gain=k2, priority=priority)
    )
    return [PositionTask(name="position", gain=np.asarray(method.k1, dtype=float)), orientation]


def default_tasks(method: Any, names: list[str]) -> list[str]:
    """The tasks a method without a ``tasks`` list controls: all, but under ``combination =
    "position"`` (``"orientation"``) only that one of the implicit pair."""
    left_out = {"position": "orientation", "orientation": "position"}.get(method.combination)
    return [n for n in names if n != left_out]


#: The parameters each drawn entity needs.
DRAWN_KEYS = {"plane": ("normal", "offset"), "sphere": ("centre", "radius"),
              "line": ("point", "direction"), "circle": ("centre", "normal", "radius"),
              "point": ("point",)}  # fmt: skip


def _drawing(spec: TaskSpec, world: dict[str, Any], anchor: FloatArray) -> dict[str, Any] | None:
    """A JSON-ready description of a task's entity in the world frame (for the replays;
    ``anchor``: the tool point at the start, where a plane or a line is drawn), or None for a
    task with nothing to draw (a posture, a direction, a position that follows the reference)."""
    kind = TASKS.get(spec.type)
    keys = DRAWN_KEYS.get(kind.entity, ())
    if not keys or any(world.get(k) is None for k in keys):
        return None
    params = {k: np.asarray(world[k], dtype=float).tolist() for k in keys}
    return {
        "name": spec.name, "type": spec.type, "entity": kind.entity,
        "inequality": kind.inequality, "params": params,
        "velocity": np.asarray(world["velocity"], dtype=float).tolist(),
        "anchor": np.asarray(anchor, dtype=float).tolist(),
    }  # fmt: skip
