"""A study's ``[limits.lower]`` / ``[limits.upper]`` joint-limit overrides [rad or m].

:func:`parse_limits` reads the tables and, with the robot's chains, checks them when the study
is loaded: every joint named must be a joint of one of the study's chains, and the limits of
each chain with the overrides applied must keep lower < upper. :func:`apply_limits` is the one
place the overrides are applied to a chain's own limits.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.studies.errors import StudySpecError
from cgactl.studies.toml_reader import TableReader

SIDES = ("lower", "upper")
Limits = Mapping[str, Mapping[str, float]]


def apply_limits(
    file: str, chain: str, spec: Any, limits: Limits
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(lower, upper)`` of chain ``chain`` (a :class:`robots.entry.ChainSpec`) with the
    overrides of its joints applied (joints of other chains are ignored); StudySpecError when
    a joint ends with lower >= upper."""
    lower, upper = np.array(spec.lower, dtype=float), np.array(spec.upper, dtype=float)
    names = list(spec.joint_names)
    for side, values in (("lower", lower), ("upper", upper)):
        for joint, value in limits.get(side, {}).items():
            if joint in names:
                values[names.index(joint)] = value
    for k in np.flatnonzero(lower >= upper):
        joint = names[int(k)]
        given = [side for side in SIDES if joint in limits.get(side, {})]
        key = f"limits.{given[0]}.{joint}" if given else "limits"
        raise StudySpecError(
            file,
            key,
            f"joint {joint!r} of chain {chain!r} would have lower = {lower[k]:g} >= upper = "
            f"{upper[k]:g} (crossed or equal limits; the robot's own are [{spec.lower[k]:g}, "
            f"{spec.upper[k]:g}])",
        )
    return lower, upper


def parse_limits(
    file: str, table: Any, chains: Sequence[tuple[str, Any]] | None = None
) -> dict[str, dict[str, float]]:
    """The overrides of a ``[limits]`` table, checked against ``chains`` (``(name,
    ChainSpec)`` pairs of the chains the study runs) when given."""
    TableReader(file, table, "limits", SIDES)
    out: dict[str, dict[str, float]] = {}
    for side in SIDES:
        sub_table = table.get(side, {})
        sub = TableReader(file, sub_table, f"limits.{side}", list(sub_table))
        out[side] = {joint: sub.number(joint) for joint in sub.table}
    if chains is None or not any(out.values()):
        return out
    known = sorted({name for _, spec in chains for name in spec.joint_names})
    for side in SIDES:
        for joint in out[side]:
            if joint not in known:
                raise StudySpecError(
                    file, f"limits.{side}.{joint}", "not a joint of the study's chains", known
                )
    for name, spec in chains:
        apply_limits(file, name, spec, out)
    return out
