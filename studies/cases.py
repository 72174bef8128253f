"""Build and run one study case: robot + reference + method → time series + metrics.

``run_case(case, progress)`` is the runner's case function. It loads the robot, builds the
reference in the world frame (the chain's base frame for ``frame = "base"``), checks that it
stays within a conservative reach bound, builds the controller of the method's kind
(``cga``: CGA chain kinematics; ``pinocchio``: the same law on Pinocchio kinematics; ``qp``:
the QP differential-IK baseline) and simulates it with :func:`cgactl.control.simulate`
(two-leg robots with :func:`cgactl.control.simulate_biped`). Simulation conventions are those
of ``simulate``: step k sees the reference sampled at t_k = k·dt, the feed-forward ẋ_ref(t_k)
enters inside the law, and the command is held for the period (zero-order hold).

Saved arrays are subsampled every ``study.store_every`` steps; metrics use every step.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines.errors import JointLimitError
from cgactl.studies.methods import METHODS, MethodContext, make_controller
from cgactl.studies.metrics import combine, plugin_metrics
from cgactl.studies.results import CaseResult
from cgactl.studies.robot_spec import chain_provenance, load_robot
from cgactl.studies.spec import CaseSpec, StudySpec
from cgactl.studies.task_world import task_stack
from cgactl.studies.tasks import TASKS
from cgactl.studies.world import (
    build_reference,
    chain_limits,
    initial_configuration,
    reach_check,
    solve_start,
)

FloatArray = NDArray[np.float64]
ProgressFn = Callable[[float], None]

#: [rad] a joint angle beyond this means the closed loop diverged (the case fails).
DIVERGED_Q = 1e3


class _ProgressReference:
    """Wrap a reference so that sampling it reports the simulated fraction of the run.

    ``parts`` runs use it one after the other (the biped's legs); a time that jumps back to
    the start marks the next run.
    """

    def __init__(self, reference: Any, progress: ProgressFn, duration: float, parts: int):
        self.reference, self.progress, self.duration = reference, progress, duration
        self.parts, self.index, self.calls, self.last_t = parts, 0, 0, 0.0

    @property
    def compiled_reference(self) -> Any:
        """The wrapped reference, for the compiled loop (which reports no progress)."""
        return self.reference

    def sample(self, t: float) -> Any:
        if t < self.last_t - 0.5 * self.duration:
            self.index = min(self.index + 1, self.parts - 1)
        self.last_t = t
        self.calls += 1
        if self.calls % 250 == 0:
            self.progress((self.index + min(t / self.duration, 1.0)) / self.parts)
        return self.reference.sample(t)


def near_singularity_h(study: StudySpec) -> float:
    """The h below which a step counts as near a singularity, the same for every method of a
    study (fair to the undamped ones): the largest DLS threshold h_s among its methods, or
    0.1 (the default h_s) when none damps."""
    thresholds = [m.pinv.h_s for m in study.methods if m.pinv.type == "dls"]
    return max(thresholds, default=0.1)


def check_divergence(chain: str, run: Any) -> None:
    """Raise SimulationError at the first step where a joint angle exceeds DIVERGED_Q."""
    from cgactl.errors import SimulationError

    bad = np.flatnonzero(np.abs(run.q).max(axis=1) > DIVERGED_Q)
    if bad.size:
        k = int(bad[0])
        raise SimulationError(
            k, float(run.t[k]),
            f"the run diverged: a joint angle of chain {chain!r} passed {DIVERGED_Q:g} rad "
            "(lower the gains or the step dt; k·dt must stay below 1 for the zero-order hold)",
        )  # fmt: skip


def _pose_discrepancy(entry: Any, chain: str, q: FloatArray, pose: FloatArray) -> float:
    """Max entry-wise difference between the run's 4×4 poses and Pinocchio's at the same q, on
    the stored samples: rotation entries [-] and translation [length] alike (the chain's pose
    cross-check against Pinocchio, along the run)."""
    pin_kin = entry.pinocchio_kinematics(chain)
    worst = 0.0
    for qk, pk in zip(q, pose, strict=True):
        worst = max(worst, float(np.abs(pin_kin.kinematics(qk).pose - pk).max()))
    return worst


def peak_hold(x: FloatArray, idx: NDArray[np.int64]) -> FloatArray:
    """Per stored sample k, the entry of largest magnitude (sign kept) of ``x`` over the steps
    ``idx[k] ≤ i < idx[k+1]``, per column: a subsampled series that keeps its spikes."""
    out = np.empty((idx.size, *x.shape[1:]))
    for k, (a, b) in enumerate(zip(idx, np.append(idx[1:], x.shape[0]), strict=True)):
        window = x[a : max(b, a + 1)]
        pick = np.abs(window).argmax(axis=0)
        out[k] = np.take_along_axis(window, pick[None], axis=0)[0]
    return out


def _store(study: StudySpec, chain: str, run: Any, base: FloatArray) -> dict[str, FloatArray]:
    """Subsampled arrays of one chain's run, positions mapped to the world frame."""
    idx = np.arange(0, run.t.size, study.store_every)
    if idx[-1] != run.t.size - 1:
        idx = np.append(idx, run.t.size - 1)
    R, p = base[:3, :3], base[:3, 3]
    arrays = {
        "q": run.q[idx],
        "qdot": run.qdot[idx],
        "qdot_peak": peak_hold(run.qdot, idx),
        "position": run.position[idx] @ R.T + p,
        "ref_position": run.ref_position[idx] @ R.T + p,
        "ref_velocity": run.ref_velocity[idx] @ R.T,
        "direction": run.direction[idx] @ R.T,
        "ref_direction": run.ref_direction[idx] @ R.T,
        "position_error": run.position_error[idx],
        "orientation_angle": run.orientation_angle[idx],
        "alpha": run.alpha[idx],
        "h": run.h[idx],
        "sigma_min": run.sigma_min[idx],
        "pose": run.pose[idx],
    }
    arrays.update({f"residual:{name}": value[idx] for name, value in run.residuals.items()})
    if run.nullspace_dim is not None:
        arrays["nullspace_dim"] = run.nullspace_dim[idx]
    out = {f"{chain}.{key}": np.ascontiguousarray(value) for key, value in arrays.items()}
    out["t"] = run.t[idx]
    if run.limit_margin is not None:
        out[f"{chain}.min_limit_margin"] = run.limit_margin[idx].min(axis=1)
    return out


def run_case(case: CaseSpec, progress: ProgressFn) -> CaseResult:
    """Simulate one case and compute its metrics (raises a CgaError on a bad case)."""
    from cgactl.control import (
        Leg,
        biped_metrics,
        in_base_frame,
        metrics,
        simulate,
        simulate_biped,
        task_metrics,
    )

    study, method = case.study, case.method
    entry = load_robot(study)
    chains = list(study.chains or entry.chains)
    for chain in chains:
        entry.chain(chain)  # UnknownNameError lists the robot's chains
    q0 = initial_configuration(study, entry, chains)
    world_reference = build_reference(study, entry, chains[0], q0)
    if study.initial["configuration"] == "ik":
        for chain in chains:
            base_ref = in_base_frame(world_reference, entry.chain(chain).base_in_world)
            q0[chain] = solve_start(entry, chain, base_ref, q0[chain])
    limits = {chain: chain_limits(study, entry, chain) for chain in chains}
    for chain in chains:
        lower, upper = limits[chain]
        joints = entry.chain(chain).joint_names
        inside = (lower <= q0[chain]) & (q0[chain] <= upper)
        outside = [name for name, ok in zip(joints, inside, strict=True) if not ok]
        if outside and method.kind == "qp":
            raise JointLimitError(outside, q0[chain], "the QP baseline must start inside them")
        if study.reference["check_reach"]:
            reach_check(study, entry, chain, world_reference)
    kwargs: dict[str, Any] = {
        "dt": study.dt,
        "duration": study.duration,
        "integrator": study.integrator,
    }
    metric_args = {"transient": study.transient, "near_singularity_h": near_singularity_h(study)}
    arrays: dict[str, FloatArray] = {}
    stacks: dict[str, Any] = {}
    drawn: list[dict[str, Any]] = []

    def controller_of(chain: str) -> Any:
        context = MethodContext(entry, chain, *limits[chain], study.dt)
        if not study.uses_tasks:
            return make_controller(method, context)
        stacks[chain], entities = task_stack(study, method, entry, chain, q0[chain])
        drawn[:] = entities
        return METHODS.get(method.kind).build_tasks(method, context, stacks[chain])  # type: ignore[misc]

    def chain_metrics(chain: str, run: Any, base: dict[str, float]) -> dict[str, float]:
        extra = plugin_metrics(run)
        if chain in stacks:
            extra.update(task_metrics(run, stacks[chain], transient=study.transient))
        return {**base, **extra}

    if len(chains) == 1:
        chain = chains[0]
        spec = entry.chain(chain)
        controller = controller_of(chain)
        ref = _ProgressReference(
            in_base_frame(world_reference, spec.base_in_world), progress, study.duration, 1
        )
        lower, upper = limits[chain]
        run = simulate(controller, ref, q0[chain], lower=lower, upper=upper, **kwargs)
        check_divergence(chain, run)
        values = chain_metrics(chain, run, metrics(run, **metric_args))
        arrays.update(_store(study, chain, run, spec.base_in_world))
        runs = {chain: run}
    else:
        legs = [
            Leg(
                chain,
                controller_of(chain),
                q0[chain],
                entry.chain(chain).base_in_world,
                *limits[chain],
            )
            for chain in chains
        ]
        ref = _ProgressReference(world_reference, progress, study.duration, len(legs))
        result = simulate_biped(legs, ref, **kwargs)
        runs = result.legs
        for chain in chains:
            check_divergence(chain, runs[chain])
        raw = biped_metrics(result, **metric_args)
        per_leg = [
            chain_metrics(
                c, runs[c], {k.split(".", 1)[1]: v for k, v in raw.items() if k.startswith(f"{c}.")}
            )
            for c in chains
        ]
        values = combine(per_leg)
        values.update({k: v for k, v in raw.items() if k.startswith("closure_")})
        for chain in chains:
            arrays.update(_store(study, chain, runs[chain], entry.chain(chain).base_in_world))
        stride = study.store_every
        idx = np.unique(np.append(np.arange(0, result.t.size, stride), result.t.size - 1))
        arrays["closure_position"] = result.closure_position[idx]
        arrays["closure_angle"] = result.closure_angle[idx]
    if method.kind == "cga":
        values["pose_discrepancy_max"] = max(
            _pose_discrepancy(entry, c, arrays[f"{c}.q"], arrays[f"{c}.pose"]) for c in chains
        )
    progress(1.0)
    info = {
        "robot": study.robot,
        "chains": chains,
        "length_unit": entry.length_unit,
        "method": method.name,
        "kind": method.kind,
        "variant": dict(case.variant),
        "steps": int(next(iter(runs.values())).t.size),
        "path": sorted({getattr(run, "path", "python") for run in runs.values()}),
        "path_reason": sorted(
            {r for run in runs.values() if (r := getattr(run, "path_reason", ""))}
        ),
        "robot_source": dict(entry.source),
        "provenance": {c: chain_provenance(study, entry, c, *limits[c], q0[c]) for c in chains},
    }
    if study.uses_tasks:
        info["tasks"] = drawn
        first = stacks[chains[0]]
        info["task_kinds"] = {t.name: t.kind for t in (*first.tasks, *first.monitors)}
        info["task_units"] = {t.name: TASKS.get(t.type).unit if t.type in TASKS else ""
                              for t in (*first.tasks, *first.monitors)}  # fmt: skip
        info["controlled_tasks"] = [t.name for t in first.tasks]
    return CaseResult(arrays, dict(values), info)
