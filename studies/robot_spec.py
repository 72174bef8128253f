"""The robot of a study file: ``robot = "<name>"`` (a shipped robot, ``robots/<name>.toml``),
``robot = "path/to/robot.toml"`` (a robot file, relative to the study file) or a ``[robot]``
table in the format of :mod:`robots.spec` (``urdf`` or ``example_robot_data``, chains, ...).

The table is validated when the study is loaded, by building the robot's kinematic model (no
meshes): a missing or unparsable URDF, a frame that is not in it or is ambiguous, locked
joints that do not exist, a chain without joints each give a StudySpecError naming the file,
the key and the valid choices. :func:`load_robot` builds the full entry (with meshes) when a
case runs. :func:`chain_provenance` says where each number of a chain came from.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from cgactl.robots.errors import RobotSpecError
from cgactl.robots.spec import RobotSpec
from cgactl.studies.errors import StudySpecError


def _study_error(exc: RobotSpecError) -> StudySpecError:
    return StudySpecError(exc.file, exc.key, exc.reason, exc.choices)


@cache
def kinematic_robot(spec: RobotSpec) -> Any:
    """The robot of a table without meshes, built once per process (RobotSpecError on any
    problem): its chains' joint names and limits, for checks."""
    from cgactl.robots.build import build_robot

    return build_robot(spec, geometry=False)


def _check(spec: RobotSpec) -> None:
    """Build the kinematic model of a robot table once (RobotSpecError on any problem)."""
    kinematic_robot(spec)


def parse_study_robot(file: str, value: Any) -> tuple[str, RobotSpec]:
    """``(name, spec)`` of a study's ``robot`` value (StudySpecError naming file and key)."""
    from cgactl import robots
    from cgactl.robots.registry import spec as shipped
    from cgactl.robots.spec import parse_robot, read_robot_file

    try:
        if isinstance(value, str) and value.endswith(".toml"):
            path = (Path(file).resolve().parent / value).resolve()
            if not path.is_file():
                raise StudySpecError(file, "robot", f"no robot file {str(path)!r}")
            spec = read_robot_file(path)
            _check(spec)
        elif isinstance(value, str):
            if value not in robots.names():
                raise StudySpecError(
                    file,
                    "robot",
                    f"unknown value {value!r}: not a shipped robot (or give a [robot] "
                    "table, or a robot file path ending in .toml)",
                    robots.names(),
                )
            spec = shipped(value)
        elif isinstance(value, Mapping):
            spec = parse_robot(value, file, prefix="robot")
            _check(spec)
        else:
            raise StudySpecError(
                file,
                "robot",
                "is required: a robot name, a robot file (.toml) or a [robot] "
                "table with urdf = ... or example_robot_data = ...",
                robots.names(),
            )
    except RobotSpecError as exc:
        raise _study_error(exc) from exc
    return spec.name, spec


def load_robot(study: Any) -> Any:
    """The :class:`robots.RobotEntry` of a study (built once per process, then cached)."""
    from cgactl import robots
    from cgactl.robots.registry import load_spec

    spec = getattr(study, "robot_spec", None)
    if spec is None:  # a StudySpec built by hand with a robot name only
        return robots.load(study.robot)
    try:
        return load_spec(spec)
    except RobotSpecError as exc:
        raise _study_error(exc) from exc


def chain_provenance(
    study: Any, entry: Any, chain: str, lower: Any, upper: Any, q0: Any
) -> list[dict[str, Any]]:
    """One row per chain coordinate: the limits [rad or m], speed limit [rad/s or m/s],
    nominal and start values the case used, and where each came from (the model file, the
    robot table, the SRDF posture, the study's ``[limits]`` or ``[initial]``)."""
    spec = entry.chain(chain)
    file = Path(study.file).name
    overridden = {side: set(study.limits.get(side, {})) for side in ("lower", "upper")}
    start = {
        "nominal": "the nominal configuration",
        "explicit": f"{file} [initial] q",
        "ik": "regulated onto the reference's start (initial.configuration = 'ik')",
    }
    rows = []
    for k, name in enumerate(spec.joint_names):
        row: dict[str, Any] = {"joint": name}
        for side, values in (("lower", lower), ("upper", upper)):
            row[side] = float(values[k])
            row[f"{side}_source"] = (
                f"{file} [limits.{side}]" if name in overridden[side] else spec.sources[side][k]
            )
        row["velocity_limit"] = float(spec.velocity_limit[k])
        row["velocity_limit_source"] = spec.sources["velocity_limit"][k]
        row["q_nominal"] = float(spec.q_nominal[k])
        row["q_nominal_source"] = spec.sources["q_nominal"][k]
        row["q0"] = float(np.asarray(q0)[k])
        row["q0_source"] = start[study.initial["configuration"]]
        rows.append(row)
    return rows
