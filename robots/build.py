"""A :class:`robots.entry.RobotEntry` from a :class:`robots.spec.RobotSpec`: model, visual
geometry, posture, locked joints, chains (with the source of every number) and world placement.

The same code builds the shipped robots (``robots/*.toml``) and a study's ``[robot]`` table.
Every problem with the table or with what it names is a RobotSpecError naming the file, the
key and the valid choices.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.from_pinocchio import chain_path, frame_id
from cgactl.errors import (
    CgaError,
    FrameNotFoundError,
    InvalidInputError,
    ModelLoadError,
    UnsupportedJointError,
)
from cgactl.robots import erd
from cgactl.robots.chains import Overrides, chain_map, make_chain_spec
from cgactl.robots.entry import ChainSpec, RobotEntry
from cgactl.robots.errors import RobotSpecError
from cgactl.robots.moved import moved_hint
from cgactl.robots.spec import ChainTable, PerJoint, RobotSpec
from cgactl.robots.tree import leaf_frames

FloatArray = NDArray[np.float64]
_UP_INDEX = {"x": 0, "y": 1, "z": 2}


@dataclass
class _Model:
    """The model being built: configuration ``q`` and where each joint's entries came from."""

    model: Any
    visual: Any
    q: FloatArray
    q_source: dict[int, str]  # joint id → source of its configuration entries
    model_source: str
    model_file: Path


def _frame_error(spec: RobotSpec, key: str, exc: FrameNotFoundError) -> RobotSpecError:
    if exc.candidates:
        choices = [f"{{ name = {n!r}, type = {t!r} }}" for n, t in exc.candidates]
        return spec.error(key, f"frame {exc.frame!r} names several frames; give its type", choices)
    return spec.error(key, f"frame {exc.frame!r} is not in the model", exc.valid)


def _load_model(spec: RobotSpec, geometry: bool) -> _Model:
    import pinocchio as pin

    from cgactl.urdf import load_geometry, load_urdf

    if spec.urdf is None:  # a loader that builds its model in code
        name = str(spec.example_robot_data)
        try:
            model, visual, q0, path, _ = erd.load_custom(name)
        except Exception as exc:  # the loader's own failure (e.g. SDF without SDFormat)
            raise spec.error("example_robot_data", f"its loader failed: {exc}") from exc
        where = f"example-robot-data {name} ({path.name})"
        return _Model(
            model,
            visual,
            np.array(q0, dtype=np.float64),
            dict.fromkeys(range(1, model.njoints), f"{where} q0"),
            where,
            path,
        )
    key = "example_robot_data" if spec.example_robot_data else "urdf"
    try:
        model, rewritten = load_urdf(spec.urdf, free_flyer=spec.free_flyer, mimic=spec.mimic)
    except ModelLoadError as exc:
        hint = (
            " (set mimic = false to treat mimic joints as independent)"
            if spec.mimic and ("mimic" in exc.reason)
            else ""
        )
        raise spec.error(key, f"{exc.reason}{hint}") from exc
    if geometry:
        try:
            visual = load_geometry(model, spec.urdf, rewritten, "visual", list(spec.package_dirs))
        except (RuntimeError, ValueError, OSError) as exc:
            raise spec.error("package_dirs", f"cannot load the visual meshes: {exc}") from exc
    else:
        visual = pin.GeometryModel()
    where = Path(spec.urdf).name
    if spec.example_robot_data:
        where = f"example-robot-data {spec.example_robot_data} ({where})"
    q = np.array(pin.neutral(model), dtype=np.float64)
    neutral = dict.fromkeys(range(1, model.njoints), "neutral")
    return _Model(model, visual, q, neutral, where, Path(spec.urdf))


def _posture(spec: RobotSpec, built: _Model) -> None:
    """The SRDF reference posture (if any), then the posture hook (if any)."""
    import pinocchio as pin

    model = built.model
    if spec.posture is not None and spec.srdf is not None:
        try:
            pin.loadReferenceConfigurations(model, spec.srdf, False)
        except (RuntimeError, ValueError) as exc:
            raise spec.error("srdf", f"cannot read reference configurations: {exc}") from exc
        postures = sorted(str(item.key()) for item in model.referenceConfigurations)
        if spec.posture not in postures:
            raise spec.error(
                "posture",
                f"no reference configuration {spec.posture!r} in {Path(spec.srdf).name}",
                postures,
            )
        built.q = np.array(model.referenceConfigurations[spec.posture], dtype=np.float64)
        label = f"SRDF {spec.posture!r} ({Path(spec.srdf).name})"
        built.q_source = dict.fromkeys(range(1, model.njoints), label)
    if spec.posture_hook is not None:
        hook = _hook(spec)
        q = np.asarray(hook(model, spec), dtype=np.float64)
        if q.shape != (model.nq,):
            raise spec.error("posture_hook", f"returned shape {q.shape}, expected ({model.nq},)")
        built.q = q
        built.q_source = dict.fromkeys(range(1, model.njoints), f"computed by {spec.posture_hook}")


def _hook(spec: RobotSpec) -> Callable[[Any, RobotSpec], Any]:
    module, _, name = str(spec.posture_hook).partition(":")
    try:
        fn: Callable[[Any, RobotSpec], Any] = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as exc:
        raise spec.error(
            "posture_hook", f"cannot import {spec.posture_hook!r}: {exc}{moved_hint(module)}"
        ) from exc
    return fn


def _lock(spec: RobotSpec, built: _Model, geometry: bool) -> None:
    """Replace the model by the reduced model with ``spec.locked_joints`` fixed."""
    import pinocchio as pin

    if not spec.locked_joints:
        return
    model, q = built.model, built.q.copy()
    joints = [str(n) for n in list(model.names)[1:]]
    ids = []
    for name, value in spec.locked_joints:
        if name not in joints:
            raise spec.error(f"locked_joints.{name}", f"no joint {name!r} in the model", joints)
        jid = int(model.getJointId(name))
        joint = model.joints[jid]
        if value is not None:
            if joint.nv != 1:
                raise spec.error(
                    f"locked_joints.{name}",
                    f"{name!r} has {joint.nv} degrees of "
                    "freedom: list it to lock it at the posture",
                )
            iq = int(joint.idx_q)
            if joint.nq == 2:
                q[iq], q[iq + 1] = np.cos(value), np.sin(value)
            else:
                q[iq] = value
        ids.append(jid)
    full, full_q, full_source = model, built.q, built.q_source
    if geometry:
        built.model, built.visual = pin.buildReducedModel(full, built.visual, ids, q)
    else:
        built.model = pin.buildReducedModel(full, ids, q)
    built.model.name = spec.name
    reduced = built.model
    built.q = np.array(pin.neutral(reduced), dtype=np.float64)
    built.q_source = {}
    for jid in range(1, reduced.njoints):  # the kept joints keep their posture entries
        old = full.joints[full.getJointId(reduced.names[jid])]
        new = reduced.joints[jid]
        built.q[new.idx_q : new.idx_q + new.nq] = full_q[old.idx_q : old.idx_q + old.nq]
        built.q_source[jid] = full_source[int(old.id)]


def _values(
    spec: RobotSpec, table: ChainTable, key: str, given: PerJoint | None, names: tuple[str, ...]
) -> Overrides:
    """Coordinate index → (value, source) from a per-joint table entry."""
    if given is None:
        return {}
    rel = f"{_rel(spec, table)}.{key}"
    where = f"{Path(spec.file).name} {table.key}.{key}"
    if given.uniform is not None:
        return dict.fromkeys(range(len(names)), (given.uniform, where))
    if given.values:
        if len(given.values) != len(names):
            raise spec.error(
                rel,
                f"needs {len(names)} values, one per coordinate in chain order: {', '.join(names)}",
            )
        return {k: (v, where) for k, v in enumerate(given.values)}
    out = {}
    for name, value in given.named:
        if name not in names:
            raise spec.error(
                f"{rel}.{name}", f"{name!r} is not a coordinate of chain {table.name!r}", names
            )
        out[names.index(name)] = (value, where)
    return out


def _rel(spec: RobotSpec, table: ChainTable) -> str:
    """A chain table's key relative to the spec's prefix."""
    return table.key.removeprefix(f"{spec.prefix}.") if spec.prefix else table.key


def _nominal(spec: RobotSpec, built: _Model, table: ChainTable) -> Overrides:
    """Write a chain's ``q_nominal`` into the configuration; coordinate → (value, source)."""
    path = _path(spec, built.model, table)
    names = tuple(c.name for c in path.coordinates)
    given = _values(spec, table, "q_nominal", table.q_nominal, names)
    if given:
        mapping = chain_map(built.model, path)
        q_chain = mapping.from_pinocchio(built.q)
        for k, (value, _) in given.items():
            q_chain[k] = value
        built.q = mapping.to_pinocchio(q_chain, built.q, only=list(given))
    return given


def _path(spec: RobotSpec, model: Any, table: ChainTable) -> Any:
    rel = _rel(spec, table)
    base = table.base
    for key, frame in (("tip", table.tip), ("base", base)):
        if frame is not None:
            try:
                frame_id(model, frame.name, frame.type)
            except FrameNotFoundError as exc:
                raise _frame_error(spec, f"{rel}.{key}", exc) from exc
    try:
        return chain_path(
            model,
            table.tip.name,
            base.name if base else None,
            tip_type=table.tip.type,
            base_type=base.type if base else None,
        )
    except InvalidInputError as exc:
        if isinstance(exc, UnsupportedJointError):  # says what to do (use base = ..., lock)
            raise spec.error(rel, str(exc)) from exc
        tips = sorted({str(model.frames[i].name) for i in leaf_frames(model)})
        raise spec.error(rel, f"{exc}; the ends of the model's kinematic tree", tips) from exc


def _world(spec: RobotSpec, built: _Model) -> FloatArray:
    """Placement of the model root in the study's world."""
    import pinocchio as pin

    world = np.eye(4)
    if spec.root_position is not None:
        world[:3, 3] = spec.root_position
    elif spec.ground_frame is not None:
        try:
            index = frame_id(built.model, spec.ground_frame.name, spec.ground_frame.type)
        except FrameNotFoundError as exc:
            raise _frame_error(spec, "ground_frame", exc) from exc
        data = built.model.createData()
        pin.framesForwardKinematics(built.model, data, built.q)
        height = float(data.oMf[index].translation[_UP_INDEX[spec.up_axis]])
        world[_UP_INDEX[spec.up_axis], 3] = -height
    return world


def build_robot(spec: RobotSpec, geometry: bool = True) -> RobotEntry:
    """The robot of ``spec``: model (reduced if joints are locked), visual geometry (unless
    ``geometry`` is False: an empty GeometryModel, for checks), chains and world placement."""
    built = _load_model(spec, geometry)
    _posture(spec, built)
    _lock(spec, built, geometry)
    nominal = {table.name: _nominal(spec, built, table) for table in spec.chains}
    world = _world(spec, built)
    chains: dict[str, ChainSpec] = {}
    for table in spec.chains:
        path = _path(spec, built.model, table)
        names = tuple(c.name for c in path.coordinates)
        given = nominal[table.name]
        posture = [
            given[k][1] if k in given else built.q_source.get(c.joint_id, "neutral")
            for k, c in enumerate(path.coordinates)
        ]
        q_nominal = None
        if given:
            q_nominal = list(chain_map(built.model, path).from_pinocchio(built.q))
            for k, (value, _) in given.items():
                q_nominal[k] = value
        overrides = {
            key: _values(spec, table, key, getattr(table, key), names)
            for key in ("lower", "upper", "velocity_limit")
        }
        try:
            chains[table.name] = make_chain_spec(
                built.model,
                table.name,
                table.base.name if table.base else "universe",
                table.tip.name,
                built.q,
                world,
                tip_type=table.tip.type,
                base_type=table.base.type if table.base else None,
                q_nominal=q_nominal,
                overrides=overrides,
                model_source=built.model_source,
                posture_source=posture,
            )
        except CgaError as exc:
            raise spec.error(_rel(spec, table), str(exc)) from exc
        chain = chains[table.name]
        if np.any(chain.lower > chain.upper):
            bad = [n for n, lo, up in zip(names, chain.lower, chain.upper, strict=True) if lo > up]
            raise spec.error(_rel(spec, table), f"lower > upper for {bad}")
    q_default = np.array(built.q, dtype=np.float64)
    q_default.setflags(write=False)
    source = {"robot_file": spec.file, "model_file": str(built.model_file), "sha256": spec.digest}
    if spec.srdf:
        source["srdf"] = spec.srdf
    if spec.posture:
        source["posture"] = spec.posture
    if spec.example_robot_data:
        source["example_robot_data"] = spec.example_robot_data
    return RobotEntry(
        name=spec.name,
        urdf_path=built.model_file,
        model=built.model,
        visual_model=built.visual,
        chains=chains,
        up_axis=spec.up_axis,
        q_default=q_default,
        root_chain=spec.root_chain or spec.chains[0].name,
        package_dirs=tuple(Path(p) for p in spec.package_dirs),
        length_unit=spec.length_unit,
        source=source,
    )
