"""The IK benchmark's short run inside ``cgactl study run paper`` (the ``ik-benchmark`` paper
add-on): every chain for ``cga``, a subset of chains for the slower methods, N per method chosen
so the whole paper command stays within its time budget on 2 cores (see :data:`PAPER_PLAN`).

The chunks run on the study cases' local pool after the cases (:func:`paper_short_work`) or,
with ``--executor dask``, on the command's Dask cluster (:func:`paper_short_run`).
Results go to ``<out>/ik_short/`` (its own page and ``ik_summary.csv``) and are reused on a
rerun (the partitions resume); the full benchmark, ``<out>/ik/index.html``, is linked when it
exists under the same output root.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cgactl.studies.ik_benchmark.chains import arm_names
from cgactl.studies.ik_benchmark.execute import Columns, timed_chunk
from cgactl.studies.ik_benchmark.run import (
    POOL,
    BenchmarkConfig,
    BenchmarkOutcome,
    config_facts,
    plan_benchmark,
    run_benchmark,
    short_config,
)
from cgactl.studies.paper_addon import AddonContext, AddonResult, AddonWork

SHORT_DIR = "ik_short"
FULL_DIR = "ik"
#: The paper report's time budget for the whole ``cgactl study run paper`` [s] (fresh out dir,
#: 2 cores); the short run gets what the study cases and the report leave.
BUDGET_S = 60.0
#: Chains of the slower methods: one per family of kinematics (6-DOF spherical wrist, UR
#: offset wrist, 7-DOF redundant), so every method is seen on each kind of arm.
PEER_CHAINS = ("paper_arm", "ur5", "panda")


#: Time per solve [ms] of each method, mean over solves (the full benchmark's figures on this
#: 2-core machine, unloaded); every sample is solved from two seeds.
SOLVE_MS = {"cga": 0.2, "pink": 5.0, "pinocchio": 3.5, "qp": 4.7, "nlp": 13.0}


@dataclass(frozen=True)
class MethodPlan:
    """``samples`` per chain on ``chains`` (None: every chain), with the method's ``options``
    overridden (``(key, value)`` pairs)."""

    samples: int
    chains: tuple[str, ...] | None = None
    options: tuple[tuple[str, Any], ...] = ()

    def chain_names(self) -> tuple[str, ...]:
        return tuple(arm_names()) if self.chains is None else self.chains

    def why(self, method: str) -> str:
        """The estimated cost of this plan, and of N = 200, in seconds of one core."""
        ms = SOLVE_MS.get(method)
        if ms is None:
            return ""
        chains = len(self.chain_names())
        cost = self.samples * 2 * chains * ms * 1e-3
        text = f"{self.samples} × 2 seeds × {chains} chains × ~{ms:g} ms ≈ {cost:.1f} s of one core"
        if self.samples < 200:
            text += f"; N = 200 would take ≈ {200 * 2 * chains * ms * 1e-3:.0f} s"
        return text


#: N and chains per method: cga keeps N = 200 on every chain; the slower methods run on
#: PEER_CHAINS with N cut so that each takes ~3 s of one core, the short run ≈ 12 s of solves
#: on 2 workers (~6 s wall) plus loading the chains. nlp runs in casadi's interpreter here:
#: compiling its functions (~6 s per chain and worker) would cost more than it saves on 40
#: samples.
PAPER_PLAN: dict[str, MethodPlan] = {
    "cga": MethodPlan(200),
    "pink": MethodPlan(100, PEER_CHAINS),
    "pinocchio": MethodPlan(100, PEER_CHAINS),
    "qp": MethodPlan(100, PEER_CHAINS),
    "nlp": MethodPlan(40, PEER_CHAINS, (("jit", 0),)),
}


def _config(context: AddonContext, executor: str) -> BenchmarkConfig:
    robots = tuple(dict.fromkeys(c for p in PAPER_PLAN.values() for c in p.chain_names()))
    return short_config(
        Path(context.out) / SHORT_DIR,
        samples=max(p.samples for p in PAPER_PLAN.values()),
        samples_by_method={m: p.samples for m, p in PAPER_PLAN.items()},
        robots_by_method={m: p.chain_names() for m, p in PAPER_PLAN.items()},
        robots=robots,
        methods=tuple(PAPER_PLAN),
        options_by_method={m: dict(p.options) for m, p in PAPER_PLAN.items() if p.options},
        workers=context.workers,
        scheduler=context.scheduler,
        executor=executor,
    )


def paper_short_run(context: AddonContext) -> AddonResult:
    """Run (or resume) the short benchmark into ``<out>/ik_short`` on Dask (the context's
    scheduler, or a local cluster of its size); the section's facts."""
    start = time.perf_counter()
    outcome = run_benchmark(_config(context, "dask"), progress=context.progress,
                            report=context.report)  # fmt: skip
    return _result(context, outcome, time.perf_counter() - start)


def paper_short_work(context: AddonContext) -> AddonWork:
    """The short run's chunks as tasks for the study cases' pool (same rows as
    :func:`paper_short_run`: a chunk's rows do not depend on where it runs); ``finish()``
    writes the summary and the page and gives the section's facts."""
    run = plan_benchmark(_config(context, POOL), progress=False)
    worker_s = [0.0]

    def on_result(index: int, result: tuple[Columns, float]) -> None:
        run.done(run.todo[index], *result)
        worker_s[0] += result[1]

    def finish() -> AddonResult:
        return _result(context, run.finish(context.report), worker_s[0])

    return AddonWork([(timed_chunk, (c,)) for c in run.todo], on_result, finish)


def _result(context: AddonContext, outcome: BenchmarkOutcome, seconds: float) -> AddonResult:
    """The section's facts; ``seconds``: wall time of its own run, or on the cases' pool the
    workers' time in its chunks."""
    links = {"full benchmark": Path(context.out) / FULL_DIR / "index.html"}
    return AddonResult(
        name="ik-benchmark",
        title="IK benchmark, short run (TRAC-IK protocol)",
        index=outcome.index if context.report else None,
        rows=outcome.aggregates.rows,
        facts={
            "samples": {m: outcome.config.samples_for(m) for m in outcome.config.methods},
            "chains": {m: list(outcome.config.robots_for(m)) for m in outcome.config.methods},
            "why": {m: PAPER_PLAN[m].why(m) for m in outcome.config.methods if m in PAPER_PLAN},
            "timeout_s": outcome.config.timeout_s,
            "budget_s": BUDGET_S,
            "executor": config_facts(outcome.config)["executor"],
            "shared_pool": outcome.config.executor == POOL,
        },
        links={k: p for k, p in links.items() if p.exists()},
        seconds=seconds,
        computed=len(outcome.computed),
        reused=len(outcome.chunks) - len(outcome.computed),
    )
