"""The method registry: every ``kind`` a study's ``[[methods]]`` table may name, with the TOML
keys it takes, its docs and the builder of its controller.

Every method shares the law keys (``k1``/``k2`` or ``gains``, ``combination``,
``orientation_mode``, ``pinv``, ``h_measure``): the same task, gains and feed-forward for every
method of a study. A kind adds its own keys as :class:`Option` entries (the ``qp`` kind:
``solver``, ``regularization``, ``kinematics``). Built-in kinds:

- ``cga``: the law on CGA chain kinematics, errors evaluated in the algebra (eqs. 29, 38);
- ``pinocchio``: the same law on Pinocchio's frame Jacobians, errors as plain differences;
- ``qp``: the same task solved as a least-squares QP with joint position and speed limits.

Another package adds a kind through the entry-point group ``cgactl.methods`` with a
:class:`MethodKind` whose ``build(method, context)`` returns a controller (see
``cgactl.control.Controller``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import InvalidInputError
from cgactl.registry import Registry
from cgactl.studies.toml_reader import TableReader

FloatArray = NDArray[np.float64]
Number = float | tuple[float, ...]
COMBINATIONS = ("stacked", "priority", "position", "orientation")
ORIENTATION_MODES = ("direction", "line")
H_MEASURES = ("position", "task")
PINV_TYPES = ("plain", "dls")
SCHEDULES = ("linear", "squared")
PINV_KEYS = ("type", "alpha0", "h_s", "schedule")
#: Keys of every [[methods]] table, whatever its kind.
LAW_KEYS = ("name", "kind", "description", "k1", "k2", "gains", "combination",
            "orientation_mode", "pinv", "h_measure", "tasks")  # fmt: skip
QP_SOLVERS = ("osqp", "daqp", "proxqp", "quadprog", "clarabel", "cvxopt", "ecos", "scs")


@dataclass(frozen=True)
class PinvSpec:
    """Pseudo-inverse: ``type`` plain | dls, damping ``alpha0`` at h = 0 [units of J Jᵀ],
    threshold ``h_s`` on h, ``schedule`` linear | squared (eq. 43)."""

    type: str = "dls"
    alpha0: float = 1e-2
    h_s: float = 0.1
    schedule: str = "linear"


@dataclass(frozen=True)
class MethodSpec:
    """One controller of a study: the law (gains [1/s], scalar or per task axis) and the
    kind-specific ``options`` (``(key, value)`` pairs, see the kind's :class:`Option` list)."""

    name: str
    kind: str
    k1: Number = 1.0
    k2: Number = 2.0
    combination: str = "stacked"
    orientation_mode: str = "direction"
    pinv: PinvSpec = field(default_factory=PinvSpec)
    h_measure: str = "position"
    description: str = ""
    options: tuple[tuple[str, Any], ...] = ()
    tasks: tuple[str, ...] | None = None

    def option(self, key: str) -> Any:
        """The value of a kind-specific option (its default when the study did not set it)."""
        values = dict(self.options)
        if key in values:
            return values[key]
        for opt in METHODS.get(self.kind).options:
            if opt.key == key:
                return opt.default
        raise InvalidInputError(f"method kind {self.kind!r} has no option {key!r}")


@dataclass(frozen=True)
class Option:
    """A kind-specific key of a [[methods]] table: ``type`` string | number | boolean, a
    ``default``, the valid ``choices`` (strings), ``minimum`` (numbers) and a ``doc`` line."""

    key: str
    type: str
    default: Any
    doc: str
    choices: tuple[str, ...] = ()
    minimum: float | None = None

    def read(self, reader: TableReader) -> Any:
        """The option's value from a method table (StudySpecError naming file and key)."""
        if self.type == "string":
            return reader.string(self.key, self.default, self.choices)
        if self.type == "boolean":
            return reader.boolean(self.key, self.default)
        value = reader.number(self.key, self.default)
        if self.minimum is not None and value < self.minimum:
            raise reader.error(self.key, f"must be ≥ {self.minimum:g}, got {value}")
        return value


@dataclass(frozen=True)
class MethodContext:
    """What a builder gets besides the method: the loaded robot entry, the chain name, the
    study's joint limits of that chain [rad or m] and the control period ``dt`` [s]."""

    entry: Any
    chain: str
    lower: FloatArray
    upper: FloatArray
    dt: float


@dataclass(frozen=True)
class MethodKind:
    """A registered method kind: ``doc`` line, extra ``options`` and ``build(method, context)``.

    ``uses_pinv``: whether the kind's solution depends on the law's pseudo-inverse (the qp
    does not); reports compare a case with the ``cga`` case of the same law by it.
    ``build_tasks(method, context, stack)``: the controller of a task list (a
    ``cgactl.control.tasks.TaskStack``; None: the kind runs no task lists);
    ``inequalities``: whether it keeps inequality tasks.
    """

    name: str
    doc: str
    build: Callable[[MethodSpec, MethodContext], Any]
    options: tuple[Option, ...] = ()
    uses_pinv: bool = True
    build_tasks: Callable[[MethodSpec, MethodContext, Any], Any] | None = None
    inequalities: bool = False


def _check(kind: MethodKind) -> None:
    if not isinstance(kind, MethodKind):
        raise InvalidInputError(f"a method entry must be a MethodKind, got {type(kind).__name__}")
    clash = [o.key for o in kind.options if o.key in LAW_KEYS]
    if clash:
        raise InvalidInputError(f"method kind {kind.name!r} redefines law keys {clash}")


METHODS: Registry[MethodKind] = Registry("method kind", "cgactl.methods", _check)


def make_law(method: MethodSpec, error_path: str = "numpy") -> Any:
    """The :class:`cgactl.control.TaskLaw` of a method (``error_path``: how the errors are
    evaluated, ``"cga"`` in the algebra or ``"numpy"`` as plain differences)."""
    from cgactl.control import DampedPinv, PlainPinv, TaskLaw

    p = method.pinv
    pinv = PlainPinv() if p.type == "plain" else DampedPinv(p.alpha0, p.h_s, p.schedule)  # type: ignore[arg-type]
    return TaskLaw(
        k1=np.asarray(method.k1, dtype=float),
        k2=np.asarray(method.k2, dtype=float),
        orientation_mode=method.orientation_mode,
        combination=method.combination,
        pinv=pinv,
        h_measure=method.h_measure,
        error_path=error_path,
    )


def _build_cga(method: MethodSpec, ctx: MethodContext) -> Any:
    from cgactl.control import TrackingController

    law = make_law(method, error_path="cga")  # eqs. 29 and 38 evaluated in the algebra
    return TrackingController(ctx.entry.cga_chain(ctx.chain), law, name=method.name)


def _build_pinocchio(method: MethodSpec, ctx: MethodContext) -> Any:
    from cgactl.control import TrackingController

    law = make_law(method)
    return TrackingController(ctx.entry.pinocchio_kinematics(ctx.chain), law, name=method.name)


def qp_kinematics(method: MethodSpec, ctx: MethodContext) -> Any:
    """The kinematics provider a qp method's ``kinematics`` option names."""
    if method.option("kinematics") == "cga":
        return ctx.entry.cga_chain(ctx.chain)
    return ctx.entry.pinocchio_kinematics(ctx.chain)


def _build_qp(method: MethodSpec, ctx: MethodContext) -> Any:
    from cgactl.baselines.qp import QPController

    kin = qp_kinematics(method, ctx)
    spec = ctx.entry.chain(ctx.chain)
    return QPController(
        kin, make_law(method), ctx.lower, ctx.upper, spec.velocity_limit, ctx.dt,
        solver=method.option("solver"), regularization=method.option("regularization"),
        name=method.name,
    )  # fmt: skip


# The controllers of task lists (each kind's ``build_tasks``): cga, the TaskController on the
# CGA chain (residuals in the algebra); pinocchio, the same controller on PinocchioKinematics
# (its evaluate_task hook runs the Euclidean twins); qp, the TaskQPController (equalities as
# costs, a cascade of QPs for priority levels, inequalities as velocity-damper constraints
# exact for the zero-order hold) on the kinematics its ``kinematics`` option names.


def _build_cga_tasks(method: MethodSpec, ctx: MethodContext, stack: Any) -> Any:
    from cgactl.control.tasks import TaskController

    return TaskController(ctx.entry.cga_chain(ctx.chain), stack, name=method.name)


def _build_pinocchio_tasks(method: MethodSpec, ctx: MethodContext, stack: Any) -> Any:
    from cgactl.control.tasks import TaskController

    return TaskController(ctx.entry.pinocchio_kinematics(ctx.chain), stack, name=method.name)


def _build_qp_tasks(method: MethodSpec, ctx: MethodContext, stack: Any) -> Any:
    from cgactl.baselines.qp_tasks import TaskQPController

    kin = qp_kinematics(method, ctx)
    spec = ctx.entry.chain(ctx.chain)
    return TaskQPController(
        kin, stack, ctx.lower, ctx.upper, spec.velocity_limit, ctx.dt,
        solver=method.option("solver"), regularization=method.option("regularization"),
        name=method.name,
    )  # fmt: skip


METHODS.register(
    "cga",
    MethodKind("cga", "the law on CGA chain kinematics, errors in the algebra (eqs. 29, 38)",
               _build_cga, build_tasks=_build_cga_tasks),
)  # fmt: skip
METHODS.register(
    "pinocchio",
    MethodKind("pinocchio", "the same law on Pinocchio's frame Jacobians", _build_pinocchio,
               build_tasks=_build_pinocchio_tasks),
)  # fmt: skip
METHODS.register(
    "qp",
    MethodKind(
        "qp",
        "the same task (J, v) as a least-squares QP with joint position and speed limits",
        _build_qp,
        options=(
            Option("solver", "string", "osqp", "QP backend (osqp: set up once, warm-started)",
                   QP_SOLVERS),
            Option("regularization", "number", 1e-6, "Tikhonov weight ε on ‖q̇‖²", minimum=0.0),
            Option("kinematics", "string", "cga", "kinematics provider of the task",
                   ("cga", "pinocchio")),
        ),
        uses_pinv=False,
        build_tasks=_build_qp_tasks,
        inequalities=True,
    ),
)  # fmt: skip


def parse_method(file: str, index: int, table: Mapping[str, Any]) -> MethodSpec:
    """A validated [[methods]] table (StudySpecError naming the file, key and choices)."""
    prefix = f"methods[{index}]"
    kind_name = TableReader(file, table, prefix, list(table)).string(
        "kind", choices=METHODS.names()
    )
    kind = METHODS.get(kind_name)
    r = TableReader(file, table, prefix, LAW_KEYS + tuple(o.key for o in kind.options))
    name = r.string("name")
    if not name.replace("_", "").replace("-", "").isalnum():
        raise r.error("name", f"{name!r} must use letters, digits, '-' and '_' only")
    mode = r.string("orientation_mode", "direction", ORIENTATION_MODES)
    n_o = 3 if mode == "direction" else 6
    if r.has("gains"):
        if r.has("k1") or r.has("k2"):
            raise r.error("gains", "give either gains (stacked vector) or k1/k2, not both")
        gains = r.vector("gains", (3 + n_o,))
        k1: Number = gains[:3]
        k2: Number = gains[3:]
    else:
        k1 = r.gain("k1", 1.0, (3,))
        k2 = r.gain("k2", 2.0, (n_o,))
    pinv_table = table.get("pinv", {})
    if isinstance(pinv_table, str):
        pinv_table = {"type": pinv_table}
    p = TableReader(file, pinv_table, r.key("pinv"), PINV_KEYS)
    pinv = PinvSpec(
        type=p.string("type", "dls", PINV_TYPES),
        alpha0=p.number("alpha0", 1e-2),
        h_s=p.number("h_s", 0.1, positive=True),
        schedule=p.string("schedule", "linear", SCHEDULES),
    )
    if pinv.alpha0 < 0:
        raise p.error("alpha0", f"must be ≥ 0, got {pinv.alpha0}")
    options = tuple((o.key, o.read(r)) for o in kind.options)  # defaults filled in
    tasks = table.get("tasks")
    if tasks is not None and not (
        isinstance(tasks, list) and tasks and all(isinstance(t, str) for t in tasks)
    ):
        raise r.error("tasks", f"must be a non-empty list of task names, got {tasks!r}")
    return MethodSpec(
        name=name,
        kind=kind_name,
        k1=k1,
        k2=k2,
        combination=r.string("combination", "stacked", COMBINATIONS),
        orientation_mode=mode,
        pinv=pinv,
        h_measure=r.string("h_measure", "position", H_MEASURES),
        description=r.string("description", ""),
        options=options,
        tasks=None if tasks is None else tuple(tasks),
    )


def make_controller(method: MethodSpec, context: MethodContext) -> Any:
    """The controller of ``method`` for one chain (the kind's registered builder)."""
    return METHODS.get(method.kind).build(method, context)
