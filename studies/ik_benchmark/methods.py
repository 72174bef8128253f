"""The IK methods of the benchmark: one registry entry each (builder, options with their
defaults and docs, one doc line), extensible through the entry-point group
``cgactl.ik_methods`` (an entry point loads an :class:`IKMethod`).

Budgets: every method's budget (iterations per attempt × restarts) takes longer to exhaust
than the 5 ms timeout on this machine, so the rate within the timeout is limited by the
timeout, not by the budget; a faster method gets more restarts for the same wall time.
``cga``, ``pinocchio`` and ``qp`` run the same iteration with the same 40 iterations per
attempt: an attempt that has not converged by then rarely does (on N = 10000 samples of the
paper arm, 40 iterations × 200 restarts solve as many targets as 100 × 200, in ⅔ of the time;
the Pinocchio loop on ur5 and panda solves as many with 40 × 20 as with 100 × 20 in 0.4 of the
time). ``nlp``: 30 ipopt iterations × 6 attempts solve as many as 50 × 4 in ½-⅔ of the time.

The peers (:mod:`studies.ik_benchmark.peers`, the ``ik-peers`` extra): ``rtb`` has the
deterministic budget of the Robotics Toolbox's defaults (30 iterations per search, 100
searches: the seed and 99 restart rows); ``tracik``'s budget is its wall-time timeout (its
success depends on the machine's load); ``eaik`` is analytic (no budget).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from cgactl.errors import InvalidInputError
from cgactl.ik import IKResult
from cgactl.registry import Registry
from cgactl.studies.ik_benchmark.chains import BASE_FRAME, TIP_FRAME, IKChain
from cgactl.studies.methods import Option


class Solver(Protocol):
    """What a method builds for one chain."""

    def solve(self, target: Any, seed: Any, restarts: Any) -> IKResult: ...


class TaskSolver(Protocol):
    """What a method builds for one chain for the primitive targets: IK to a list of tasks of
    :mod:`cgactl.control.tasks` (the result's ``residual``: the stacked residual reached)."""

    def solve_tasks(self, tasks: Any, seed: Any, restarts: Any) -> IKResult: ...


@dataclass(frozen=True)
class IKMethod:
    """A registry entry.

    Attributes:
        doc: one line for the report and ``--help``.
        build: ``build(chain, options) -> Solver``; ``options`` holds every key of
            ``options`` (the defaults, possibly overridden).
        options: the method's :class:`studies.methods.Option` entries (type ``"number"``,
            a positive default, ``minimum`` 1 for counts); must include ``restarts``.
        chunk_samples: samples per chunk (a few seconds of work).
        preflight: ``preflight()`` raises before a run if the method cannot run at all (a
            missing optional package: :class:`baselines.errors.MissingDependencyError`).
        not_applicable: ``not_applicable(chain name) -> reason or None``: the chains the
            method cannot handle; their cells are "n/a" with the reason, no chunk runs.
        build_tasks: ``build_tasks(chain, options) -> TaskSolver`` for the primitive targets
            (``--targets primitives``), or None when the method solves full poses only.
        full_pose_tasks: its task solver takes, instead of the tasks, the 4×4 base → tool
            pose of :func:`studies.ik_benchmark.primitives.primitive_pose` (the free parameters
            drawn at random: a full-pose method's workaround).
        tasks_doc: the doc line of its task solver when it differs from ``doc``.
        revision: raised whenever a change of the method's code changes its results; it is
            part of every chunk's fingerprint, so a rerun into the same output recomputes
            that method's rows instead of reusing those of the old code.
    """

    doc: str
    build: Callable[[IKChain, Mapping[str, Any]], Solver]
    options: tuple[Option, ...]
    chunk_samples: int
    preflight: Callable[[], None] | None = None
    not_applicable: Callable[[str], str | None] | None = None
    build_tasks: Callable[[IKChain, Mapping[str, Any]], TaskSolver] | None = None
    full_pose_tasks: bool = False
    tasks_doc: str = ""
    revision: int = 0

    def doc_for(self, targets: str) -> str:
        """The doc line for a run on ``targets`` (``pose`` or ``primitives``)."""
        return self.tasks_doc if targets != "pose" and self.tasks_doc else self.doc

    def resolved(self, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """The defaults with ``overrides`` applied: InvalidInputError for an unknown key, a
        value below the option's minimum, or a non-integer where the default is an integer."""
        values = {o.key: o.default for o in self.options}
        by_key = {o.key: o for o in self.options}
        for key, value in (overrides or {}).items():
            if key not in by_key:
                raise InvalidInputError(f"unknown option {key!r}; valid: {sorted(values)}")
            option = by_key[key]
            whole = isinstance(option.default, int)
            kinds = (int,) if whole else (int, float)
            if isinstance(value, bool) or not isinstance(value, kinds):
                what = "a whole number" if whole else "a number"
                raise InvalidInputError(f"option {key!r} must be {what}, got {value!r}")
            if option.minimum is not None and value < option.minimum:
                raise InvalidInputError(f"option {key!r} must be ≥ {option.minimum:g}, got {value}")
            values[key] = value
        return values


def _check(entry: IKMethod) -> None:
    if not isinstance(entry, IKMethod):
        raise InvalidInputError(f"an IK method must be an IKMethod, got {type(entry).__name__}")
    if "restarts" not in {o.key for o in entry.options}:
        raise InvalidInputError("an IK method needs a 'restarts' option (its restart budget)")


METHODS: Registry[IKMethod] = Registry("IK method", "cgactl.ik_methods", _check)


def _loop(options: Mapping[str, Any]) -> Any:
    from cgactl.baselines.ik_loop import LoopSettings

    return LoopSettings(iterations=int(options["iterations"]))


def _cga(chain: IKChain, options: Mapping[str, Any]) -> Solver:
    from cgactl.ik import CgaIK

    return CgaIK(
        chain.chain, lower=chain.lower, upper=chain.upper, iterations=int(options["iterations"])
    )


def _pinocchio(chain: IKChain, options: Mapping[str, Any]) -> Solver:
    from cgactl.baselines.ik_pinocchio import PinocchioIK

    return PinocchioIK(chain.model, TIP_FRAME, BASE_FRAME, chain.lower, chain.upper, _loop(options))


def _qp(chain: IKChain, options: Mapping[str, Any]) -> Solver:
    from cgactl.baselines.ik_qp import QPIK

    return QPIK(chain.model, TIP_FRAME, BASE_FRAME, chain.lower, chain.upper, _loop(options))


def _pink(chain: IKChain, options: Mapping[str, Any]) -> Solver:
    from cgactl.baselines.ik_pink import PinkIK

    return PinkIK(
        chain.model,
        TIP_FRAME,
        BASE_FRAME,
        chain.lower,
        chain.upper,
        iterations=int(options["iterations"]),
        patience=int(options["patience"]),
    )


def _nlp(chain: IKChain, options: Mapping[str, Any]) -> Solver:
    from cgactl.baselines.ik_nlp import NlpIK

    jit = options["jit"]
    if jit not in (0, 1):
        raise InvalidInputError(f"option 'jit' must be 0 or 1, got {jit!r}")
    return NlpIK(
        chain.chain, chain.lower, chain.upper, iterations=int(options["iterations"]), jit=jit == 1
    )


def _cga_tasks(chain: IKChain, options: Mapping[str, Any]) -> TaskSolver:
    solver: TaskSolver = _cga(chain, options)  # type: ignore[assignment]
    return solver


def _pinocchio_tasks(chain: IKChain, options: Mapping[str, Any]) -> TaskSolver:
    from cgactl.baselines.ik_loop import LoopSettings
    from cgactl.baselines.ik_tasks import PinocchioTaskIK
    from cgactl.ik import TASK_TOLERANCE

    settings = LoopSettings(iterations=int(options["iterations"]), tolerance=TASK_TOLERANCE)
    return PinocchioTaskIK(
        chain.model, TIP_FRAME, BASE_FRAME, chain.lower, chain.upper, settings,
        ee_point=chain.chain.ee_point, ee_line=chain.chain.ee_line,
    )  # fmt: skip


def _nlp_tasks(chain: IKChain, options: Mapping[str, Any]) -> TaskSolver:
    from cgactl.baselines.ik_nlp_tasks import NlpTaskIK

    jit = options["jit"]
    if jit not in (0, 1):
        raise InvalidInputError(f"option 'jit' must be 0 or 1, got {jit!r}")
    return NlpTaskIK(
        chain.chain, chain.lower, chain.upper, iterations=int(options["iterations"]), jit=jit == 1
    )


def _tracik_tasks(chain: IKChain, options: Mapping[str, Any]) -> TaskSolver:
    from cgactl.studies.ik_benchmark.peers import build_tracik_tasks

    return build_tracik_tasks(chain, options)


def _count(key: str, default: int, doc: str) -> Option:
    return Option(key, "number", default, doc, minimum=1)


def _iterations(n: int) -> Option:
    return _count("iterations", n, "iterations (linearised steps) per attempt")


def _restarts(n: int) -> Option:
    return _count("restarts", n, "random restarts after the first attempt")


METHODS.register(
    "cga",
    IKMethod(
        "damped least squares with limit pinning and restarts on the compiled CGA kinematics "
        "(cgactl.ik.CgaIK)",
        _cga,
        (_iterations(40), _restarts(200)),
        2000,
        build_tasks=_cga_tasks,
        revision=1,  # error-scaled damping, gain-ratio μ, stall rule
    ),
)
METHODS.register(
    "pinocchio",
    IKMethod(
        "the same iteration on Pinocchio's kinematics, in Python (the classical CLIK loop)",
        _pinocchio,
        (_iterations(40), _restarts(20)),
        250,
        build_tasks=_pinocchio_tasks,
        revision=1,  # the iteration of cgactl.ik.kernels, whose rule changed
    ),
)
METHODS.register(
    "qp",
    IKMethod(
        "iterated QP IK (daqp via QPDifferentialIK) with the joint limits as bounds, Pinocchio "
        "kinematics",
        _qp,
        (_iterations(40), _restarts(20)),
        250,
        revision=1,  # the iteration of cgactl.ik.kernels, whose rule changed
    ),
)
METHODS.register(
    "pink",
    IKMethod(
        "pink's solve_ik iterated (FrameTask, ConfigurationLimit, daqp): the external peer",
        _pink,
        (
            _iterations(100),
            _restarts(20),
            _count("patience", 10, "steps without a 1 % error drop that end an attempt"),
        ),
        250,
    ),
)
METHODS.register(
    "nlp",
    IKMethod(
        "casadi + ipopt on the CGA motor residual with the joint limits as bounds (accuracy "
        "reference)",
        _nlp,
        (
            _count("iterations", 30, "ipopt iterations per attempt"),
            _restarts(5),
            Option(
                "jit",
                "number",
                1,
                "1: compile the NLP's functions to C (casadi jit, needs a C compiler, else the "
                "interpreter runs); 0: casadi's interpreter",
                minimum=0,
            ),
        ),
        50,
        build_tasks=_nlp_tasks,
    ),
)


def _peer(method: str) -> Callable[[IKChain, Mapping[str, Any]], Solver]:
    def build(chain: IKChain, options: Mapping[str, Any]) -> Solver:
        from cgactl.studies.ik_benchmark import peers

        built: Solver = getattr(peers, f"build_{method}")(chain, options)
        return built

    return build


def _require(method: str) -> Callable[[], None]:
    def preflight() -> None:
        from cgactl.studies.ik_benchmark.peers import require

        require(method)

    return preflight


def _not_applicable(method: str) -> Callable[[str], str | None]:
    def test(chain: str) -> str | None:
        from cgactl.studies.ik_benchmark.peers import not_applicable

        entry = METHODS.get(method)
        return not_applicable(method, chain, entry.build, entry.resolved())

    return test


def _unused_restarts(why: str) -> Option:
    return Option("restarts", "number", 0, f"unused: {why}", minimum=0)


METHODS.register(
    "tracik",
    IKMethod(
        "TRAC-IK (pytracik, Speed mode: KDL's Newton and an SQP in parallel, its own random "
        "restarts until the timeout; wall-time dependent) with the sampling limits (peer)",
        _peer("tracik"),
        (
            _unused_restarts("TRAC-IK restarts from its own random draws until its timeout"),
            Option(
                "timeout_ms",
                "number",
                5.0,
                "TRAC-IK's wall-time budget per solve [ms]",
                minimum=1e-3,
            ),
            Option(
                "epsilon",
                "number",
                5e-6,
                "TRAC-IK's ε [m, rad]; its test passes errors up to ~1.4 ε on an axis, so ½ of "
                "the protocol's tolerance keeps its successes inside it (on the primitive "
                "targets: scaled by their tolerance over the pose protocol's)",
                minimum=1e-12,
            ),
        ),
        500,
        preflight=_require("tracik"),
        not_applicable=_not_applicable("tracik"),
        build_tasks=_tracik_tasks,
        full_pose_tasks=True,
        tasks_doc="TRAC-IK on a random full pose completing the primitive: the rotation about "
        "the tool axis (and so the free parameters) drawn uniform from the sample's generator, "
        "then the pose solved as above (ε scaled to the primitives' tolerance) and judged on "
        "the primitive (peer)",
    ),
)
METHODS.register(
    "rtb",
    IKMethod(
        "the Robotics Toolbox's C++ Levenberg–Marquardt (ETS.ik_LM, Chan's damping), one "
        "search per start: the seed, then the protocol's restart rows (peer)",
        _peer("rtb"),
        (
            _count("iterations", 30, "ik_LM's ilimit: iterations per search"),
            _restarts(99),
            Option(
                "tolerance",
                "number",
                5e-11,
                "ik_LM's tol on E = ½ eᵀe (5e-11: every axis ≤ 1e-5)",
                minimum=1e-300,
            ),
            Option("damping", "number", 0.1, "ik_LM's k (Chan: W_n = k E 1)", minimum=1e-12),
        ),
        1000,
        preflight=_require("rtb"),
        not_applicable=_not_applicable("rtb"),
    ),
)
METHODS.register(
    "eaik",
    IKMethod(
        "EAIK's analytic IK (all solutions by subproblem decomposition), the one inside the "
        "limits nearest the seed; n/a on chains it cannot decompose (the floor, not a peer)",
        _peer("eaik"),
        (_unused_restarts("analytic"),),
        2000,
        preflight=_require("eaik"),
        not_applicable=_not_applicable("eaik"),
    ),
)
