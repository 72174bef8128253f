"""``cgactl study list [FOLDER|FILE...]`` and ``cgactl study show FILE|NAME``.

``list``: one row per study file — name, robot, number of cases, methods (``name (kind)``) and
title, and the case names of a study whose cases are not just its methods (a sweep) — for the
shipped studies (:func:`studies.shipped_study_files`) or the ``*.toml`` files of a folder.
A file that does not validate is listed with its error. Exit status 0, 1 when a file is
invalid, 2 for a folder that does not exist.

``show``: the resolved study, as TOML with every default filled in (each method's
kind-specific options included), its cases, and per chain every coordinate's limits [rad or
m], speed limit [rad/s or m/s], nominal and start values, each with where it came from (the
model file, the robot table, the SRDF posture, the study's ``[limits]`` or ``[initial]``:
:func:`studies.robot_spec.chain_provenance`). NAME is a shipped study's name. Exit status 0,
2 for a file or name that is not a valid study.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Iterator, Mapping
from dataclasses import asdict
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from cgactl.errors import CgaError
from cgactl.studies import shipped_study_files
from cgactl.studies.errors import StudySpecError
from cgactl.studies.spec import StudySpec, expand_cases, load_study
from cgactl.studies.toml_reader import read_toml

EXIT_OK, EXIT_INVALID, EXIT_USAGE = 0, 1, 2


def study_files_of(targets: list[str]) -> list[Path]:
    """The study files of ``list``'s arguments: the shipped ones for none, a folder's
    ``*.toml`` (sorted), a file itself (OSError for a path that does not exist)."""
    if not targets:
        return shipped_study_files()
    files: list[Path] = []
    for target in targets:
        path = Path(target)
        if path.is_dir():
            files += sorted(path.glob("*.toml"))
        elif path.is_file():
            files.append(path)
        else:
            raise FileNotFoundError(f"no folder or study file {target!r}")
    return files


def _methods(study: StudySpec) -> str:
    return ", ".join(f"{m.name} ({m.kind})" for m in study.methods)


def list_lines(files: list[Path]) -> tuple[list[str], int]:
    """``(lines, invalid files)``: ``list``'s output for ``files`` (a header, a row per valid
    study, then the invalid files with their errors) and how many files are invalid."""
    rows: list[tuple[str, str, str, str, str, list[str]]] = []
    invalid: list[tuple[Path, str]] = []
    for file in files:
        try:
            study = load_study(file)
            cases = [c.name for c in expand_cases(study)]
        except StudySpecError as exc:
            invalid.append((file, str(exc)))
            continue
        plain = cases == [m.name for m in study.methods]
        rows.append((study.name, study.robot, str(len(cases)), _methods(study), study.title,
                     [] if plain else cases))  # fmt: skip
    widths = [max([len(h)] + [len(r[k]) for r in rows]) for k, h in enumerate(("study", "robot"))]
    lines = [f"{'study':<{widths[0]}}  {'robot':<{widths[1]}}  cases  methods; title"]
    for name, robot, count, methods, title, cases in rows:
        lines.append(f"{name:<{widths[0]}}  {robot:<{widths[1]}}  {count:>5}  {methods}; {title}")
        if cases:
            lines.append(f"{'':<{widths[0]}}  cases: {', '.join(cases)}")
    lines += [f"invalid {file}: {reason}" for file, reason in invalid]
    return lines, len(invalid)


def _value(value: Any) -> str:
    """A TOML value: strings quoted, tuples as arrays, mappings as inline tables."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, float):
        return ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{k} = {_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, list | tuple | np.ndarray):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    return json.dumps(str(value))


def _table(values: Mapping[str, Any], given: Any) -> Iterator[str]:
    """``key = value`` lines, ``# default`` after those the file does not set (``given``: the
    file's table); None values as a comment (``# key: not set``)."""
    keys = set(given) if isinstance(given, Mapping) else set()
    for key, value in values.items():
        if value is None:
            yield f"# {key}: not set"
        else:
            yield f"{key} = {_value(value)}" + ("" if key in keys else "  # default")


def _method_table(method: Any) -> dict[str, Any]:
    from cgactl.studies.methods import METHODS

    values = asdict(method)
    options = dict(method.options)
    values.pop("options")
    values["pinv"] = asdict(method.pinv)
    for option in METHODS.get(method.kind).options:  # the kind's keys, defaults filled in
        values[option.key] = options.pop(option.key, option.default)
    values.update(options)
    return values


def _reference(study: StudySpec) -> dict[str, Any]:
    """The [reference] table with the defaults of its type's parameters filled in."""
    from cgactl.studies.references import REFERENCES

    kind = REFERENCES.get(study.reference["type"])
    given = study.reference
    keys = [p.key for p in kind.params]
    filled = {k: v for k, v in given.items() if k not in keys}  # type, frame, ...
    filled.update({p.key: given.get(p.key, p.default) for p in kind.params})
    if "direction" not in given and given["type"].startswith("biped_"):
        filled["direction"] = None  # the biped reference's own direction, not the default
    return filled


def _robot(study: StudySpec, given: Any) -> Any:
    """The study's ``robot`` value, its paths absolute: a shipped name, a robot file or the
    ``[robot]`` table as the file gives it."""
    spec = study.robot_spec
    if isinstance(given, Mapping):
        paths = {"urdf": spec.urdf, "srdf": spec.srdf, "package_dirs": list(spec.package_dirs)}
        return {k: paths.get(k, v) for k, v in given.items()}
    if isinstance(given, str) and given.endswith(".toml"):
        return str((Path(study.file).resolve().parent / given).resolve())
    return study.robot


def resolved_lines(study: StudySpec, chains: list[str], raw: Mapping[str, Any]) -> Iterator[str]:
    """The study as TOML with every default filled in (``chains``: the chains it runs;
    ``raw``: the file's parsed TOML, to mark the defaults)."""
    top = {
        "name": study.name, "title": study.title, "description": study.description,
        "conventions": study.conventions, "robot": _robot(study, raw.get("robot")),
        "chains": chains,
        "dt": study.dt, "duration": study.duration, "transient": study.transient,
        "integrator": study.integrator, "store_every": study.store_every,
        "metrics": study.metrics, "replay": study.replay, "max_steps": study.max_steps,
        "max_stored_samples": study.max_stored_samples,
    }  # fmt: skip
    yield from _table(top, raw)
    yield "\n[initial]"
    initial = dict(study.initial)
    if "*" in initial.get("q", {}):  # one list for the study's one chain
        initial["q"] = initial["q"]["*"]
    yield from _table(initial, raw.get("initial", {}))
    if study.reference_given:
        yield "\n[reference]"
        yield from _table(_reference(study), raw.get("reference", {}))
    limits = raw.get("limits", {})
    for side in ("lower", "upper"):
        if study.limits.get(side):
            yield f"\n[limits.{side}]"
            yield from _table(study.limits[side], limits.get(side, {}))
    for method, table in zip(study.methods, raw.get("methods", []), strict=False):
        yield "\n[[methods]]"
        yield from _table(_method_table(method), table)
    if study.sweep:
        yield "\n[sweep]"
        yield from _table(study.sweep, raw.get("sweep", {}))
    for task, table in zip(study.tasks, raw.get("tasks", []), strict=False):
        yield "\n[[tasks]]"
        values = {"name": task.name, "type": task.type, "frame": task.frame,
                  "check_reach": task.check_reach, **dict(task.values)}  # fmt: skip
        yield from _table(values, table)


def provenance_lines(study: StudySpec, entry: Any, chains: list[str]) -> Iterator[str]:
    """Per chain, every coordinate's numbers and where each came from."""
    from cgactl.studies.robot_spec import chain_provenance
    from cgactl.studies.world import chain_limits, initial_configuration

    source = dict(entry.source)
    yield (
        f"# robot {study.robot}: model {source.get('model_file', '?')}, robot table "
        f"{source.get('robot_file', '?')}"
    )
    q0 = initial_configuration(study, entry, chains)
    solved = study.initial["configuration"] == "ik"
    for chain in chains:
        yield (
            f"# chain {chain}: limits [rad or m], speed limit [rad/s or m/s], nominal and "
            "start values, and where each came from"
        )
        rows = chain_provenance(study, entry, chain, *chain_limits(study, entry, chain), q0[chain])
        for row in rows:
            yield f"#   {row['joint']}"
            for key, label in (("lower", "lower"), ("upper", "upper"),
                               ("velocity_limit", "speed"), ("q_nominal", "nominal"),
                               ("q0", "start")):  # fmt: skip
                value = f"{row[key]:.6g}"
                if key == "q0" and solved:
                    value = f"(seed {value})"
                yield f"#     {label:<8} {value:>12}  {row[key + '_source']}"


def find_study(target: str) -> Path:
    """A study file, or the shipped study named ``target`` (StudySpecError otherwise)."""
    path = Path(target)
    if path.is_file() or path.suffix == ".toml":
        return path
    shipped = shipped_study_files()
    for file in shipped:
        if file.stem == target:
            return file
    names = []
    for file in shipped:
        try:
            study = load_study(file)
        except StudySpecError:
            continue
        if study.name == target:
            return file
        names.append(study.name)
    raise StudySpecError(target, None, "not a study file nor a shipped study's name", names)


def show_study(target: str, out: TextIO) -> None:
    """Print the resolved study of ``target`` (a file or a shipped study's name)."""
    from cgactl.studies.robot_spec import kinematic_robot

    file = find_study(target)
    study = load_study(file)
    entry = kinematic_robot(study.robot_spec)
    chains = list(study.chains or entry.chains)
    print(f"# study {study.name} ({file}), every default filled in\n", file=out)
    raw = read_toml(file, StudySpecError)
    for line in resolved_lines(study, chains, raw):
        print(line, file=out)
    cases = [c.name for c in expand_cases(study)]
    print(f"\n# cases ({len(cases)}): {', '.join(cases)}\n", file=out)
    for line in provenance_lines(study, entry, chains):
        print(line, file=out)


def list_main(targets: list[str], out: TextIO | None = None) -> int:
    """``cgactl study list``; returns the exit status (see the module docstring)."""
    out = out or sys.stdout
    try:
        files = study_files_of(targets)
    except FileNotFoundError as exc:
        print(f"cgactl study list: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if not files:
        print(f"no study files (*.toml) in {', '.join(targets)}", file=out)
        return EXIT_OK
    lines, invalid = list_lines(files)
    for line in lines:
        print(line, file=out)
    return EXIT_INVALID if invalid else EXIT_OK


def show_main(target: str, out: TextIO | None = None) -> int:
    """``cgactl study show``; returns the exit status (see the module docstring)."""
    try:
        show_study(target, out or sys.stdout)
    except CgaError as exc:
        print(f"cgactl study show: {exc}", file=sys.stderr)
        return EXIT_USAGE
    return EXIT_OK
