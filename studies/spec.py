"""Study specifications: load a ``studies/*.toml`` file, validate it, expand it into cases.

A study names a robot, one reference, a list of methods and the simulation settings; a
``[sweep]`` table multiplies methods by parameter values. Every problem is reported as
:class:`studies.errors.StudySpecError` with the file, the dotted key and the valid choices.

Format (every key is checked; the shipped ``studies/*.toml`` are examples):

- top level: ``name`` (a slug: letters, digits, ``_``, ``-``; it names the output
  directory; default the file's stem), ``title``, ``description``, ``conventions``
  (required: which reference sample a step sees and where the feed-forward enters; the
  report prints it), ``robot`` (a name of :func:`robots.names`, a robot file ``*.toml``, or a
  ``[robot]`` table with ``urdf`` or ``example_robot_data`` and ``[robot.chains.<name>]``:
  :mod:`studies.robot_spec`), ``chains`` (default: all of the robot's), ``dt`` [s],
  ``duration`` [s], ``transient`` [s] (steady-state metrics after it), ``integrator`` zoh |
  rk4, ``store_every`` (saved-sample stride, an integer >= 1), ``max_steps`` /
  ``max_stored_samples`` (per-case bounds, :mod:`studies.run_budget`), ``metrics`` (table
  columns, names of the metric registry :data:`studies.metrics.METRICS`), ``replay`` (the MeshCat
  replays, one of :data:`REPLAY_MODES`: ``"comparison"``, the default, one file with every
  method; ``"per-method"``, that file and one per method; ``"none"``; ``true``/``false``
  mean ``"comparison"``/``"none"``);
- ``[initial]``: ``configuration`` nominal | explicit (``q`` = list, or table chain → list)
  | ik (regulate to the reference's start from ``seed`` or the nominal q);
- ``[reference]``: ``type`` (the reference registry, :mod:`studies.references`) with its
  parameters, ``frame`` world | base, ``check_reach`` (default true), ``reach_margin``;
  ``centre``/``offset``/``position`` and ``direction`` may be ``"tip"`` (the tool point /
  direction at the start);
- ``[limits.lower]`` / ``[limits.upper]``: joint name → limit [rad] overriding the robot's
  (:mod:`studies.joint_limits`: joints of the study's chains, lower < upper);
- ``[[methods]]``: ``name``, ``kind`` (the method registry, :mod:`studies.methods`: cga |
  pinocchio | qp | plugins), ``k1``/``k2`` (scalar or per axis) or ``gains`` (stacked
  vector), ``combination``, ``orientation_mode``, ``h_measure``, ``pinv`` (``"plain"`` or a
  table ``type``/``alpha0``/``h_s``/``schedule``), and the kind's own keys (qp: ``solver``,
  ``regularization``, ``kinematics`` cga | pinocchio);
- ``[sweep]``: ``methods`` (names), ``mode`` grid | one_at_a_time, and value lists for any of
  ``k1``, ``k2``, ``alpha0``, ``h_s``;
- ``[[tasks]]`` (the task registry, :mod:`studies.tasks`) and each method's ``tasks`` list:
  :mod:`studies.task_spec`. A study has ``[reference]``, ``[[tasks]]`` or both.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from cgactl.errors import CgaError
from cgactl.studies.errors import StudySpecError
from cgactl.studies.joint_limits import parse_limits
from cgactl.studies.methods import METHODS, MethodSpec, parse_method
from cgactl.studies.metrics import DEFAULT_METRICS, METRICS
from cgactl.studies.references import REFERENCES, parse_reference
from cgactl.studies.robot_spec import kinematic_robot, parse_study_robot
from cgactl.studies.run_budget import DEFAULT_MAX_STEPS, DEFAULT_MAX_STORED_SAMPLES, check_run_size
from cgactl.studies.task_spec import (
    START_POSE_REFERENCE,
    TaskSpec,
    check_method_tasks,
    parse_tasks,
    task_metric_known,
)
from cgactl.studies.toml_reader import TableReader, read_toml

INTEGRATORS = ("zoh", "rk4")
SWEEP_PARAMETERS = ("k1", "k2", "alpha0", "h_s")
SWEEP_MODES = ("grid", "one_at_a_time")
#: The values of a study's ``replay`` key and what the report writes for each.
REPLAY_MODES = {
    "comparison": "one comparison replay with every method of the study (the default)",
    "per-method": "the comparison replay and one replay file per method",
    "none": "no replay",
}
TOP_KEYS = (
    "name", "title", "description", "conventions", "robot", "chains", "dt", "duration",
    "transient", "integrator", "store_every", "metrics", "replay", "initial", "reference",
    "limits", "methods", "sweep", "tasks", "max_steps", "max_stored_samples",
)  # fmt: skip
#: A study name: it names a directory under ``--out`` and a link in the report.
NAME_PATTERN = re.compile(r"[A-Za-z0-9_-]+")
#: Fields that do not change a case's result (left out of its fingerprint).
NOT_FINGERPRINTED = ("file", "title", "description", "conventions", "max_steps",
                     "max_stored_samples", "replay")  # fmt: skip


@dataclass(frozen=True)
class StudySpec:
    """A validated study file (times in s; lengths in the robot's unit)."""

    file: str
    name: str
    title: str
    description: str
    conventions: str
    robot: str
    chains: tuple[str, ...] | None
    dt: float
    duration: float
    transient: float
    integrator: str
    store_every: int
    metrics: tuple[str, ...]
    replay: str  # a key of REPLAY_MODES
    initial: Mapping[str, Any]
    reference: Mapping[str, Any]
    limits: Mapping[str, Mapping[str, float]]
    methods: tuple[MethodSpec, ...]
    sweep: Mapping[str, Any]
    robot_spec: Any = None  # robots.spec.RobotSpec: the model files (and their SHA-256), chains
    tasks: tuple[TaskSpec, ...] = ()
    reference_given: bool = True
    max_steps: int = DEFAULT_MAX_STEPS
    max_stored_samples: int = DEFAULT_MAX_STORED_SAMPLES

    @property
    def uses_tasks(self) -> bool:
        """Whether the study's methods run task lists (it has [[tasks]] or a method picks
        tasks); otherwise every method is the paper's law."""
        return bool(self.tasks) or any(m.tasks is not None for m in self.methods)


@dataclass(frozen=True)
class CaseSpec:
    """One run: a study's settings with one (possibly swept) method."""

    study: StudySpec
    method: MethodSpec
    variant: tuple[tuple[str, float], ...] = ()

    @property
    def name(self) -> str:
        """File-safe case name: the method name plus ``-k1_0.5`` style variant tags."""
        tags = "".join(f"-{key}_{value:g}" for key, value in self.variant)
        return f"{self.method.name}{tags}"

    def fingerprint(self) -> str:
        """SHA-256 of everything that determines the result (a changed study reruns a case)."""
        payload = asdict(self.study)
        for key in NOT_FINGERPRINTED:
            payload.pop(key)
        payload["methods"] = None
        payload["case_method"] = asdict(self.method)
        if self.study.robot_spec is not None:  # the model files' SHA-256, not their paths
            payload["robot_spec"] = self.study.robot_spec.identity()
        text = json.dumps(payload, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _initial(file: str, table: Any, chains: tuple[str, ...] | None) -> dict[str, Any]:
    r = TableReader(file, table, "initial", ("configuration", "q", "seed"))
    config = r.string("configuration", "nominal", ("nominal", "explicit", "ik"))
    if config != "explicit" and r.has("q"):
        raise r.error("q", "only with configuration = 'explicit'")
    if config != "ik" and r.has("seed"):
        raise r.error("seed", "only with configuration = 'ik'")
    if config == "nominal":
        return {"configuration": "nominal"}
    if config == "ik":  # regulate to the reference's start from the seed (or nominal) q
        seed = r.vector("seed", range(1, 64)) if r.has("seed") else None
        return {"configuration": "ik", "seed": seed}
    q = table.get("q")
    if isinstance(q, list):
        return {"configuration": "explicit", "q": {"*": r.vector("q", range(1, 64))}}
    if isinstance(q, Mapping):
        sub = TableReader(file, q, "initial.q", list(q))
        return {"configuration": "explicit", "q": {k: sub.vector(k, range(1, 64)) for k in q}}
    raise r.error("q", "must be a list of joint angles [rad] or a table chain → list")


def study_name_key(name: str) -> str:
    """The form under which two study names are the same (case-insensitive file systems)."""
    return name.casefold()


def _name(r: TableReader, file: str) -> str:
    name = r.string("name", Path(file).stem)
    if not NAME_PATTERN.fullmatch(name):
        raise r.error(
            "name",
            f"{name!r} is not a valid study name: use letters, digits, '_' and '-' only (it "
            "names the study's directory under --out and its link in the report)",
        )
    return name


def _integer(r: TableReader, key: str, default: int, minimum: int = 1) -> int:
    value = r.table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise r.error(key, f"must be an integer >= {minimum}, got {value!r}")
    return value


def _limits(file: str, table: Any, robot_spec: Any, chains: tuple[str, ...] | None) -> Any:
    if not any(table.get(side) for side in ("lower", "upper")):
        return parse_limits(file, table)
    try:
        entry = kinematic_robot(robot_spec)
    except CgaError:  # a shipped robot that cannot be built: the case reports it
        return parse_limits(file, table)
    used = chains if chains is not None else tuple(entry.chains)
    return parse_limits(file, table, [(c, entry.chain(c)) for c in used])


def _sweep(file: str, table: Any, methods: tuple[MethodSpec, ...]) -> dict[str, Any]:
    r = TableReader(file, table, "sweep", ("methods", "mode", *SWEEP_PARAMETERS))
    names = [m.name for m in methods]
    chosen = table.get("methods", names)
    if not isinstance(chosen, list) or any(n not in names for n in chosen):
        raise r.error("methods", f"must list method names of this study, got {chosen!r}", names)
    out: dict[str, Any] = {"methods": tuple(chosen), "mode": r.string("mode", "grid", SWEEP_MODES)}
    for param in SWEEP_PARAMETERS:
        if r.has(param):
            values = r.vector(param, range(1, 100))
            if min(values) < 0 or (param != "alpha0" and min(values) <= 0):
                raise r.error(param, f"values must be > 0, got {values}")
            out[param] = values
    return out


def parse_study(data: Mapping[str, Any], file: str) -> StudySpec:
    """Validate a parsed TOML document (``file`` is only used in error messages)."""
    r = TableReader(file, data, "", TOP_KEYS)
    robot, robot_spec = parse_study_robot(file, data.get("robot"))
    chains = None
    if r.has("chains"):
        value = data["chains"]
        names = [c.name for c in robot_spec.chains]
        if not (isinstance(value, list) and value and all(isinstance(c, str) for c in value)):
            raise r.error(
                "chains", f"must be a non-empty list of chain names, got {value!r}", names
            )
        if any(c not in names for c in value):
            raise r.error("chains", f"{value!r} names chains robot {robot!r} does not have", names)
        chains = tuple(value)
    dt = r.number("dt", 1e-3, positive=True)
    duration = r.number("duration", positive=True)
    if duration < 2 * dt:
        raise r.error("duration", f"must be at least two steps of dt = {dt}, got {duration}")
    store_every = _integer(r, "store_every", 10)
    max_steps = _integer(r, "max_steps", DEFAULT_MAX_STEPS)
    max_stored = _integer(r, "max_stored_samples", DEFAULT_MAX_STORED_SAMPLES)
    n_chains = len(chains) if chains is not None else len(robot_spec.chains)
    check_run_size(file, dt, duration, store_every, n_chains, max_steps, max_stored)
    transient = r.number("transient", 0.0)
    if not 0 <= transient < duration:
        raise r.error("transient", f"must be in [0, duration = {duration}), got {transient}")
    tasks = parse_tasks(file, data)  # [[tasks]] (studies.task_spec)
    reference_given = "reference" in data
    metrics = data.get("metrics", list(DEFAULT_METRICS))
    if not isinstance(metrics, list) or not metrics:
        raise r.error("metrics", "must be a non-empty list of metric names", METRICS.names())
    for k, name in enumerate(metrics):
        known = isinstance(name, str) and (
            name in METRICS or task_metric_known(name, tasks, reference_given)
        )
        if not known:
            raise StudySpecError(file, f"metrics[{k}]", f"unknown metric {name!r}", METRICS.names())
    raw_methods = data.get("methods")
    if not isinstance(raw_methods, list) or not raw_methods:
        raise r.error("methods", "needs at least one [[methods]] table", METHODS.names())
    methods = tuple(parse_method(file, k, m) for k, m in enumerate(raw_methods))
    seen: set[str] = set()
    for k, m in enumerate(methods):
        if m.name in seen:
            raise StudySpecError(file, f"methods[{k}].name", f"duplicate method name {m.name!r}")
        seen.add(m.name)
    check_method_tasks(file, methods, tasks, reference_given)
    if not reference_given and not tasks:
        raise StudySpecError(file, "reference.type", "is required (or give [[tasks]])",
                             REFERENCES.names())  # fmt: skip
    name = _name(r, file)
    return StudySpec(
        file=file,
        name=name,
        title=r.string("title", name),
        description=r.string("description", ""),
        conventions=r.string("conventions"),
        robot=robot,
        chains=chains,
        dt=dt,
        duration=duration,
        transient=transient,
        integrator=r.string("integrator", "zoh", INTEGRATORS),
        store_every=store_every,
        metrics=tuple(metrics),
        replay=_replay_mode(r),
        initial=_initial(file, data.get("initial", {}), chains),
        reference=parse_reference(file, data.get("reference", START_POSE_REFERENCE)),
        limits=_limits(file, data.get("limits", {}), robot_spec, chains),
        methods=methods,
        sweep=_sweep(file, data["sweep"], methods) if "sweep" in data else {},
        robot_spec=robot_spec,
        tasks=tasks,
        reference_given=reference_given,
        max_steps=max_steps,
        max_stored_samples=max_stored,
    )


def _replay_mode(r: TableReader) -> str:
    """The study's ``replay`` value: a name of :data:`REPLAY_MODES` (true/false accepted)."""
    value = r.table.get("replay", "comparison")
    if isinstance(value, bool):
        return "comparison" if value else "none"
    return r.string("replay", "comparison", tuple(REPLAY_MODES))


def load_study(path: str | Path) -> StudySpec:
    """Read and validate a study TOML file (StudySpecError on any problem)."""
    return parse_study(read_toml(path, StudySpecError), str(path))


def _with_value(method: MethodSpec, param: str, value: float) -> MethodSpec:
    change: dict[str, Any] = {param: value}
    if param in ("k1", "k2"):
        return replace(method, **change)
    return replace(method, pinv=replace(method.pinv, **change))


def expand_cases(study: StudySpec) -> list[CaseSpec]:
    """The study's cases: each method once, or once per sweep point for swept methods."""
    sweep = study.sweep
    params = [p for p in SWEEP_PARAMETERS if p in sweep]
    cases: list[CaseSpec] = []
    for method in study.methods:
        if not params or method.name not in sweep["methods"]:
            cases.append(CaseSpec(study, method))
            continue
        if sweep["mode"] == "grid":
            points = [
                tuple(zip(params, combo, strict=True))
                for combo in itertools.product(*(sweep[p] for p in params))
            ]
        else:
            points = [((p, v),) for p in params for v in sweep[p]]
        for point in points:
            swept = method
            for param, value in point:
                swept = _with_value(swept, param, value)
            cases.append(CaseSpec(study, swept, tuple(point)))
    names = [c.name for c in cases]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise StudySpecError(study.file, "sweep", f"sweep produces duplicate cases {dup}")
    return cases
