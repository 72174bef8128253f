"""The function that runs one chunk of work (chain × method × sample range, planned by
:mod:`studies.ik_benchmark.chunk_plan`).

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
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import SolverError
from cgactl.ik import IKResult
from cgactl.studies.ik_benchmark.chains import IKChain, load_chain
from cgactl.studies.ik_benchmark.chunk_plan import Chunk
from cgactl.studies.ik_benchmark.chunk_rows import columns, empty_rows, record
from cgactl.studies.ik_benchmark.methods import METHODS, Solver
from cgactl.studies.ik_benchmark.primitive_chunks import run_primitive_chunk
from cgactl.studies.ik_benchmark.protocol import (
    SEED_KINDS,
    judge,
    sample_starts,
    target_configurations,
)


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
