"""A chunk of primitive targets (``--targets primitives``, one family per chunk): every sample's
target of the chunk's family solved by the method's task solver from each seed kind, judged by
:func:`studies.ik_benchmark.primitives.judge`, recorded in the benchmark's columns.

The sample's own generator draws q, the families' free parameters, then the random seed and the
restart rows (the same for every method); a full-pose method's task solver
(``IKMethod.full_pose_tasks``) then gets the pose of :func:`primitive_pose`, its free parameters
drawn by the same generator after those rows. ``pos_err_max`` holds the largest length residual
[m], ``rot_err_max`` the largest unitless (direction) residual.
"""

from __future__ import annotations

import functools
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import InvalidInputError
from cgactl.studies.ik_benchmark.chains import IKChain, load_chain
from cgactl.studies.ik_benchmark.chunk_plan import Chunk
from cgactl.studies.ik_benchmark.chunk_rows import columns, empty_rows, record
from cgactl.studies.ik_benchmark.methods import METHODS, TaskSolver
from cgactl.studies.ik_benchmark.primitives import judge, primitive_pose, sample_targets
from cgactl.studies.ik_benchmark.protocol import SEED_KINDS


@functools.cache
def warm_task_solver(
    chain_name: str, method: str, options: tuple[tuple[str, Any], ...], family: str
) -> TaskSolver:
    """The method's task solver for the chain, built once per process and warmed up by one
    untimed solve of the family's first target."""
    chain = load_chain(chain_name)
    entry = METHODS.get(method)
    if entry.build_tasks is None:
        raise InvalidInputError(f"method {method!r} has no task solver")
    solver = entry.build_tasks(chain, dict(options))
    _, targets, rng = sample_targets(chain, 0, 0)
    target = targets[family]
    tasks = primitive_pose(target, rng) if entry.full_pose_tasks else target.tasks()
    solver.solve_tasks(tasks, chain.mid, np.empty((0, chain.dof)))
    return solver


def run_primitive_chunk(chunk: Chunk) -> dict[str, NDArray[Any]]:
    """Solve every sample's target of the chunk's family from each seed kind (see the module
    docstring); the rows as columns."""
    chain: IKChain = load_chain(chunk.chain)
    solver = warm_task_solver(chunk.chain, chunk.method, chunk.options, chunk.targets)
    restarts = int(dict(chunk.options)["restarts"])
    full_pose = METHODS.get(chunk.method).full_pose_tasks
    rows = empty_rows()
    clock = time.perf_counter
    span = chain.sample_upper - chain.sample_lower
    for sample in range(chunk.start, chunk.stop):
        _, targets, rng = sample_targets(chain, chunk.seed, sample)
        target = targets[chunk.targets]
        starts = chain.sample_lower + span * rng.random((1 + restarts, chain.dof))
        tasks = primitive_pose(target, rng) if full_pose else target.tasks()
        for kind, seed in zip(SEED_KINDS, (chain.mid, starts[0]), strict=True):
            begin = clock()
            result = solver.solve_tasks(tasks, seed, starts[1:])
            elapsed = clock() - begin
            verdict = judge(chain, target, result.q)
            record(rows, kind, sample, result, elapsed, verdict.success, verdict.metres_max,
                   verdict.unitless_max, verdict.within_limits)  # fmt: skip
    return columns(chain, chunk, rows)
