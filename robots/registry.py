"""The robot registry: ``robots.load(name) -> RobotEntry`` and ``robots.names()``.

The shipped robots are data: ``robots/<name>.toml`` in the robot-table format of
:mod:`robots.spec`, read and built (:mod:`robots.build`) by the same code as a study's
``[robot]`` table. ``paper_arm`` and ``paper_biped`` point at their URDFs in ``robots/urdf/``;
``ur5``, ``panda`` and ``talos_legs`` at example-robot-data 5.0.0 (dimensions and sources in
robots/README.md). What is computed rather than data is in :mod:`robots.special`.

:data:`ROBOTS` is a :class:`cgactl.registry.Registry` of :class:`RobotFile` entries: another
installed package adds a robot through the entry-point group ``cgactl.robots``, naming a
``RobotFile`` of its own robot table::

    [project.entry-points."cgactl.robots"]
    my_arm = "my_package.robots:MY_ARM"    # MY_ARM = RobotFile(Path(...) / "my_arm.toml")

Entries are built once and cached; their arrays are read-only and their Pinocchio model is
shared, so do not modify it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

from cgactl.errors import InvalidInputError
from cgactl.registry import Registry
from cgactl.robots.build import build_robot
from cgactl.robots.entry import RobotEntry
from cgactl.robots.spec import RobotSpec, read_robot_file

ROBOTS_DIR = Path(__file__).resolve().parent
URDF_DIR = ROBOTS_DIR / "urdf"


@dataclass(frozen=True)
class RobotFile:
    """A registered robot: its robot-table file (the format of :mod:`robots.spec`; the
    table's ``description`` is its docs line)."""

    path: Path


def _check(entry: RobotFile) -> None:
    if not isinstance(entry, RobotFile):
        raise InvalidInputError(f"a robot entry must be a RobotFile, got {type(entry).__name__}")
    if not Path(entry.path).is_file():
        raise InvalidInputError(f"robot file {str(entry.path)!r} does not exist")


ROBOTS: Registry[RobotFile] = Registry("robot", "cgactl.robots", _check)
for _path in sorted(ROBOTS_DIR.glob("*.toml")):
    ROBOTS.register(_path.stem, RobotFile(_path))


def names() -> list[str]:
    """Names accepted by :func:`load` (the ``robots/*.toml`` files and plugins), sorted."""
    return ROBOTS.names()


def robot_file(name: str) -> Path:
    """The robot file of a registered robot (UnknownNameError listing the valid names)."""
    return Path(ROBOTS.get(name).path)


def spec(name: str) -> RobotSpec:
    """The validated robot table of a registered robot."""
    return _spec_cached(name)


@cache
def _spec_cached(name: str) -> RobotSpec:
    return read_robot_file(robot_file(name), name)


def load(name: str) -> RobotEntry:
    """The robot called ``name`` (built on first use, then cached).

    Raises UnknownNameError("robot", name, valid) for a name not in :func:`names`.
    """
    return load_spec(spec(name))


@cache
def load_spec(robot: RobotSpec) -> RobotEntry:
    """The robot of a robot table (built once per table, then cached)."""
    return build_robot(robot)
