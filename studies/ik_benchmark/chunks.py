"""Deterministic chunks of work (chain × method × sample range) and the function that runs one.

A chunk's rows depend only on the chunk (seed, chain, method and its options, sample range,
target family): every sample is solved from scratch (no state is carried from one solve to the
next), so the results do not depend on the executor, the number of workers or the order of the
chunks. A method with a batch solver (``solve_many``: cga) gives a pose chunk's results from one
batched call per seed kind, and times its solves one by one for ``time_s``; a primitive chunk
(``targets`` a family of :mod:`studies.ik_benchmark.primitives`) runs in
:mod:`studies.ik_benchmark.primitive_chunks`.
"""

from __future__ import annotations

import functools
import hashlib
import json
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import InvalidInputError, SolverError
from cgactl.ik import IKResult
from cgactl.studies.ik_benchmark.chains import IKChain, load_chain
from cgactl.studies.ik_benchmark.methods import METHODS, Solver
from cgactl.studies.ik_benchmark.primitives import FAMILIES, TARGET_KINDS
from cgactl.studies.ik_benchmark.protocol import (
    COLUMNS,
    PROTOCOL_VERSION,
    SEED_KINDS,
    TOLERANCE,
    judge,
    sample_starts,
    target_configurations,
)


@dataclass(frozen=True)
class Chunk:
    """Samples ``start..stop-1`` of ``chain`` solved by ``method`` with ``options``.

    ``seed``: the protocol seed; ``timeout_s``: the wall-time limit of ``within_timeout``;
    ``targets``: ``"pose"`` (the protocol's full poses) or a primitive family; ``revision``:
    the method's :attr:`IKMethod.revision` (a changed algorithm gives new partitions, so a rerun
    never reuses rows the old code wrote)."""

    chain: str
    method: str
    start: int
    stop: int
    seed: int
    timeout_s: float
    options: tuple[tuple[str, Any], ...]
    targets: str = "pose"
    revision: int = 0

    @property
    def solves(self) -> int:
        return (self.stop - self.start) * len(SEED_KINDS)

    def fingerprint(self) -> str:
        """Hash of everything the chunk's rows depend on (12 hex digits)."""
        payload = {**asdict(self), "protocol": PROTOCOL_VERSION, "tolerance": TOLERANCE}
        if self.targets == "pose":  # the fingerprints of pose chunks from before families
            del payload["targets"]
        if self.revision == 0:  # the fingerprints of chunks from before method revisions
            del payload["revision"]
        text = json.dumps(payload, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    @property
    def name(self) -> str:
        """File-safe unique name: chain, method, sample range and fingerprint."""
        family = "" if self.targets == "pose" else f"__{self.targets}"
        return (
            f"{self.chain}__{self.method}{family}__{self.start:08d}-{self.stop:08d}__"
            f"{self.fingerprint()}"
        )


def plan_chunks(
    chains: list[str],
    methods: list[str],
    samples: dict[str, int],
    seed: int,
    timeout_s: float,
    options: dict[str, dict[str, Any]] | None = None,
    targets: str = "pose",
) -> list[Chunk]:
    """Every chunk of a run: method-major, the methods with the largest chunks (the fastest
    per sample) first, so that an interrupted long run has whole tables for them; then chain,
    target family and sample order.

    ``samples``: samples per method; ``options``: per-method option overrides; ``targets``:
    ``"pose"`` or ``"primitives"`` (every family; InvalidInputError for a method that solves
    full poses only)."""
    if targets not in TARGET_KINDS:
        raise InvalidInputError(f"targets must be one of {TARGET_KINDS}, got {targets!r}")
    families = ("pose",) if targets == "pose" else FAMILIES
    chunks = []
    order = sorted(methods, key=lambda m: (-METHODS.get(m).chunk_samples, methods.index(m)))
    for method in order:
        entry = METHODS.get(method)
        if targets != "pose" and entry.build_tasks is None:
            raise InvalidInputError(
                f"method {method!r} solves full poses only; the primitive targets need "
                "a method with build_tasks (cga, pinocchio, nlp)"
            )
        resolved = tuple(sorted(entry.resolved((options or {}).get(method)).items()))
        n, size = samples[method], entry.chunk_samples
        for chain in chains:
            for family in families:
                for start in range(0, n, size):
                    stop = min(n, start + size)
                    chunks.append(
                        Chunk(
                            chain,
                            method,
                            start,
                            stop,
                            seed,
                            timeout_s,
                            resolved,
                            family,
                            entry.revision,
                        )
                    )
    return chunks


@functools.cache
def warm_solver(chain_name: str, method: str, options: tuple[tuple[str, Any], ...]) -> Solver:
    """The method's solver for the chain, built once per process and warmed up (compiled
    kernels loaded, first-call costs paid) by one untimed solve."""
    chain = load_chain(chain_name)
    solver = METHODS.get(method).build(chain, dict(options))
    target = chain.reference_pose(chain.mid)
    solver.solve(target, chain.mid, np.empty((0, chain.dof)))
    return solver


def _batched(
    solver: Solver, chain: IKChain, chunk: Chunk, poses: NDArray[Any], restarts: int
) -> dict[str, Any] | None:
    """Seed kind → the batch result of every sample (None: the method has no ``solve_many``)."""
    solve_many = getattr(solver, "solve_many", None)
    if solve_many is None:
        return None
    starts = [sample_starts(chain, chunk.seed, s, restarts) for s in range(chunk.start, chunk.stop)]
    rows = np.array([r for _, r in starts]).reshape(len(starts), restarts, chain.dof)
    seeds = {
        "mid": np.tile(chain.mid, (len(starts), 1)),
        "random": np.array([s for s, _ in starts]),
    }
    return {kind: solve_many(poses, seeds[kind], rows) for kind in SEED_KINDS}


def run_chunk(chunk: Chunk) -> dict[str, NDArray[Any]]:
    """Solve every sample of the chunk from each seed kind; the rows as columns (see
    :data:`studies.ik_benchmark.protocol.COLUMNS`)."""
    if chunk.targets != "pose":
        from cgactl.studies.ik_benchmark.primitive_chunks import run_primitive_chunk

        return run_primitive_chunk(chunk)
    chain: IKChain = load_chain(chunk.chain)
    solver = warm_solver(chunk.chain, chunk.method, chunk.options)
    restarts = int(dict(chunk.options)["restarts"])
    targets = target_configurations(chain, chunk.seed, chunk.start, chunk.stop)
    poses = np.array([chain.reference_pose(q) for q in targets]).reshape(-1, 4, 4)
    batch = _batched(solver, chain, chunk, poses, restarts)
    rows = empty_rows()
    clock = time.perf_counter
    for offset in range(targets.shape[0]):
        sample = chunk.start + offset
        target = poses[offset]
        random_seed, restart_rows = sample_starts(chain, chunk.seed, sample, restarts)
        for kind, seed in zip(SEED_KINDS, (chain.mid, random_seed), strict=True):
            begin = clock()
            result = solver.solve(target, seed, restart_rows)
            elapsed = clock() - begin
            if batch is not None:  # the results of the batched call; this solve times one
                result = _same(batch[kind].result(offset), result, chunk.name)
            verdict = judge(chain, target, result.q)
            record(rows, kind, sample, result, elapsed, verdict.success, verdict.pos_err_max,
                   verdict.rot_err_max, verdict.within_limits)  # fmt: skip
    return columns(chain, chunk, rows)


def _same(batched: IKResult, single: IKResult, where: str) -> IKResult:
    """The batched result, checked equal to the timed single solve (the determinism of
    ``solve_many``: a difference would be a bug, never noise)."""
    if batched.q.tobytes() != single.q.tobytes() or batched.converged != single.converged:
        raise SolverError("solve_many", "differs from solve on a row", detail=where)
    return batched


def empty_rows() -> dict[str, list[Any]]:
    """One empty list per column a solve fills (the others are the chunk's own)."""
    own = ("robot", "chain", "dof", "method", "within_timeout")
    return {c: [] for c in COLUMNS if c not in own}


def record(
    rows: dict[str, list[Any]], kind: str, sample: int, result: IKResult, elapsed: float,
    success: bool, pos_err_max: float, rot_err_max: float, within_limits: bool,
) -> None:  # fmt: skip
    """Append one solve's row: the judge's verdict, the solver's counts, its time [s]."""
    for key, value in (
        ("seed_kind", kind),
        ("sample", sample),
        ("success", success),
        ("iterations", result.iterations),
        ("restarts", result.restarts),
        ("time_s", elapsed),
        ("pos_err_max", pos_err_max),
        ("rot_err_max", rot_err_max),
        ("within_limits", within_limits),
    ):
        rows[key].append(value)


def columns(chain: IKChain, chunk: Chunk, rows: dict[str, list[Any]]) -> dict[str, NDArray[Any]]:
    """The chunk's rows as the result columns (:data:`~studies.ik_benchmark.protocol.COLUMNS`)."""
    n = len(rows["sample"])
    success = np.array(rows["success"], dtype=bool)
    time_s = np.array(rows["time_s"], dtype=np.float64)
    return {
        "robot": np.full(n, chain.robot, dtype=object),
        "chain": np.full(n, chunk.chain, dtype=object),
        "dof": np.full(n, chain.dof, dtype=np.int64),
        "method": np.full(n, chunk.method, dtype=object),
        "seed_kind": np.array(rows["seed_kind"], dtype=object),
        "sample": np.array(rows["sample"], dtype=np.int64),
        "success": success,
        "iterations": np.array(rows["iterations"], dtype=np.int64),
        "restarts": np.array(rows["restarts"], dtype=np.int64),
        "time_s": time_s,
        "within_timeout": success & (time_s <= chunk.timeout_s),
        "pos_err_max": np.array(rows["pos_err_max"], dtype=np.float64),
        "rot_err_max": np.array(rows["rot_err_max"], dtype=np.float64),
        "within_limits": np.array(rows["within_limits"], dtype=bool),
    }
