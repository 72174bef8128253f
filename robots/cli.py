"""``cgactl robot show URDF|ROBOT.toml|NAME``: a robot's joints, frames and candidate chains.

Lists every joint, fixed ones included, under its URDF type with Pinocchio's type beside it
(:mod:`robots.joint_table`), its configuration/velocity sizes, the limits of its chain
coordinates (none for a continuous joint) and the coordinates' names (``hip:0``… for joints
with several), every frame with its type and parent joint
(names that several frames share are marked: give ``{ name = ..., type = ... }``), and the
candidate chains — root body → each leaf, and for legged robots leaf → root body and
leaf → leaf — each checked (``ok`` with its coordinates, or why it is refused), followed by a
``[robot]`` table to paste into a study. NAME is a shipped robot (``robots.names()``) or an
example-robot-data model. Exit status 0, or 2 for bad input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cgactl.errors import CgaError
from cgactl.robots.joint_table import joint_lines
from cgactl.robots.tree import candidates


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cgactl robot",
        description="Inspect a robot model: joints, frames and candidate chains.",
    )
    sub = parser.add_subparsers(dest="action", required=True)
    show = sub.add_parser("show", help="joints, frames and candidate chains of a robot")
    show.add_argument(
        "robot",
        help="a URDF file, a robot .toml file, a shipped robot name or "
        "an example-robot-data model name",
    )
    show.add_argument(
        "--free-flyer",
        action="store_true",
        help="root a URDF on a free-flyer joint (floating base)",
    )
    show.add_argument(
        "--no-mimic", action="store_true", help="treat a URDF's mimic joints as independent joints"
    )
    return parser


@dataclass(frozen=True)
class Loaded:
    """A model to show: ``source`` says where it came from, ``robot_line`` is the robot-table
    line naming it, ``urdf`` the URDF it was built from (None: built in code)."""

    model: Any
    source: str
    robot_line: str
    urdf: Path | None


def load_target(target: str, free_flyer: bool = False, mimic: bool = True) -> Loaded:
    """The model of a URDF path, a robot file, a shipped robot or an example-robot-data name
    (CgaError with the valid names otherwise)."""
    from cgactl import robots
    from cgactl.errors import UnknownNameError
    from cgactl.robots import erd
    from cgactl.robots.build import build_robot
    from cgactl.robots.spec import read_robot_file
    from cgactl.urdf import load_urdf

    path = Path(target)
    if path.suffix == ".toml" and path.is_file():
        entry = build_robot(read_robot_file(path), geometry=False)
        return Loaded(entry.model, f"robot file {path}", f'robot = "{path}"', entry.urdf_path)
    if path.is_file() or path.suffix == ".urdf":
        model, _ = load_urdf(path, free_flyer=free_flyer, mimic=mimic)
        line = f'urdf = "{path}"' + ("\nfree_flyer = true" if free_flyer else "")
        return Loaded(model, f"URDF {path}", line, path)
    if target in robots.names():
        entry = build_robot(robots.registry.spec(target), geometry=False)
        source = f"shipped robot robots/{target}.toml"
        return Loaded(entry.model, source, f'robot = "{target}"', entry.urdf_path)
    if target in erd.names():
        found = erd.source(target)
        line = f'example_robot_data = "{target}"'
        if found.custom or found.urdf is None:
            model, _, _, file, _ = erd.load_custom(target)
            return Loaded(model, f"example-robot-data {target} (its loader)", line, Path(file))
        model, _ = load_urdf(found.urdf, free_flyer=found.free_flyer, mimic=mimic)
        where = f"example-robot-data {target} ({found.urdf.name})"
        return Loaded(model, where, line, found.urdf)
    raise UnknownNameError(
        "robot (URDF, .toml, shipped or example-robot-data name)",
        target,
        [*robots.names(), *erd.names()],
    )


def load_model(target: str, free_flyer: bool = False, mimic: bool = True) -> tuple[Any, str, str]:
    """``(model, where it came from, the robot-table line naming it)``: :func:`load_target`."""
    loaded = load_target(target, free_flyer, mimic)
    return loaded.model, loaded.source, loaded.robot_line


def _frame_lines(model: Any) -> Iterator[str]:
    from cgactl.chain.from_pinocchio import frame_type_name

    names = [str(f.name) for f in model.frames]
    yield f"{'frame':<34} {'type':<6} parent joint   (* = name shared by several frames)"
    for frame in model.frames:
        mark = "*" if names.count(str(frame.name)) > 1 else " "
        joint = str(model.names[int(frame.parentJoint)])
        yield f"{mark}{frame.name!s:<33} {frame_type_name(frame):<6} {joint}"


def _ref(model: Any, index: int) -> str:
    """A frame as a robot-table value: its name, or ``{ name, type }`` if the name is shared."""
    from cgactl.chain.from_pinocchio import frame_type_name

    frame = model.frames[index]
    shared = sum(1 for f in model.frames if f.name == frame.name) > 1
    if shared:
        return f'{{ name = "{frame.name}", type = "{frame_type_name(frame)}" }}'
    return f'"{frame.name}"'


def _chain_line(model: Any, base: int, tip: int) -> str:
    from cgactl.chain.from_pinocchio import chain_path, frame_type_name

    frames = model.frames
    try:
        path = chain_path(
            model,
            str(frames[tip].name),
            str(frames[base].name),
            tip_type=frame_type_name(frames[tip]),
            base_type=frame_type_name(frames[base]),
        )
        names = [c.name for c in path.coordinates]
        return f"ok, {len(names)} coordinates: {', '.join(names)}"
    except CgaError as exc:
        return f"refused: {exc}"


def show(
    model: Any, source: str, robot_line: str = "", out: Any = None, urdf: Path | None = None
) -> None:
    """Print joints, frames, candidate chains and a ``[robot]`` table for ``model``
    (``robot_line``: the table's line naming the model; ``urdf``: the URDF it was built from,
    for the joints' URDF types)."""
    out = out or sys.stdout
    print(
        f"{model.name}: {model.njoints - 1} joints, nq = {model.nq}, nv = {model.nv}, "
        f"{len(model.frames)} frames ({source})\n",
        file=out,
    )
    for line in joint_lines(model, urdf):
        print(line, file=out)
    print(file=out)
    for line in _frame_lines(model):
        print(line, file=out)
    print("\ncandidate chains (base -> tip):", file=out)
    found = candidates(model)
    ok = []
    for base, tip, label in found:
        status = _chain_line(model, base, tip)
        print(
            f"  {model.frames[base].name} -> {model.frames[tip].name} [{label}]: {status}", file=out
        )
        if status.startswith("ok") and label == "root -> leaf":
            ok.append((base, tip))
    if not found:
        print("  (none: no frame is separated from the root by a joint)", file=out)
    print("\na [robot] table for a study (chains: root -> each leaf):\n", file=out)
    print(f"[robot]\n{robot_line or '# urdf = ... or example_robot_data = ...'}", file=out)
    for base, tip in ok:
        chain = str(model.frames[tip].name).replace(" ", "_")
        print(
            f"\n[robot.chains.{chain}]\nbase = {_ref(model, base)}\ntip = {_ref(model, tip)}",
            file=out,
        )


def main(argv: list[str]) -> int:
    """Run ``cgactl robot``; returns the exit status (0 ok, 2 bad input)."""
    args = _parser().parse_args(argv)
    try:
        loaded = load_target(args.robot, args.free_flyer, not args.no_mimic)
        line = "" if loaded.robot_line.startswith("robot =") else loaded.robot_line
        show(loaded.model, loaded.source, line, urdf=loaded.urdf)
    except CgaError as exc:
        print(f"cgactl robot: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main(sys.argv[1:]))
