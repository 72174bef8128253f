"""CgaIK.solve_many: GIL-free threads over the compiled solve, equal, row by row and bit for
bit, to a loop of CgaIK.solve (the reference), whatever the number of threads; a process that
used it can fork; and its input checks."""

from __future__ import annotations

import numpy as np
import pytest
from ik_fixtures import assert_reaches, pinocchio_pose, uniform

from cgactl.errors import InvalidInputError, NonFiniteError, ShapeError
from cgactl.ik import CgaIK
from cgactl.studies.ik_benchmark.chains import load_chain

# pr2_left_arm has continuous joints (their angles are wrapped after the solve)
CHAINS = ["ur5", "panda", "pr2_left_arm"]


def _case(name: str, n: int, seed: int) -> tuple:
    chain = load_chain(name)
    solver = CgaIK(chain.chain, lower=chain.lower, upper=chain.upper, iterations=20)
    rng = np.random.default_rng(seed)
    targets = np.array([pinocchio_pose(chain, q) for q in uniform(chain, rng, n)])
    seeds = uniform(chain, rng, n)
    restarts = np.stack([uniform(chain, rng, 30) for _ in range(n)])
    return chain, solver, targets, seeds, restarts


@pytest.mark.parametrize("name", CHAINS)
def test_solve_many_equals_the_loop_of_solve_bit_for_bit(name):
    chain, solver, targets, seeds, restarts = _case(name, 24, 11)
    batch = solver.solve_many(targets, seeds, restarts)
    single = solver.solve_many(targets, seeds, restarts, threads=1)
    assert len(batch) == 24
    for i in range(24):
        one = solver.solve(targets[i], seeds[i], restarts[i])
        for result in (batch, single):
            assert result.q[i].tobytes() == one.q.tobytes()
            assert bool(result.converged[i]) == one.converged
            assert int(result.iterations[i]) == one.iterations
            assert int(result.restarts[i]) == one.restarts
        if one.converged:
            assert_reaches(chain, targets[i], batch.q[i])
    assert batch.restarts.max() > 0  # some rows needed their restarts
    assert batch.converged.all()  # 20 iterations × 31 starts solve these: the check is live


def test_shared_restart_rows_and_no_restarts():
    _chain, solver, targets, seeds, restarts = _case("ur5", 8, 5)
    shared = solver.solve_many(targets, seeds, restarts[0])
    none = solver.solve_many(targets, seeds)
    for i in range(8):
        assert shared.q[i].tobytes() == solver.solve(targets[i], seeds[i], restarts[0]).q.tobytes()
        assert none.q[i].tobytes() == solver.solve(targets[i], seeds[i]).q.tobytes()
    assert (none.restarts == 0).all()


def test_bad_input_is_refused_with_the_reason():
    _chain, solver, targets, seeds, restarts = _case("ur5", 3, 2)
    with pytest.raises(ShapeError, match="targets"):
        solver.solve_many(targets[:, :3], seeds)
    with pytest.raises(ShapeError, match="seeds"):
        solver.solve_many(targets, seeds[:2])
    with pytest.raises(ShapeError, match="restarts"):
        solver.solve_many(targets, seeds, restarts[:2])
    with pytest.raises(ShapeError, match="restarts"):
        solver.solve_many(targets, seeds, np.zeros((4, 2)))
    bad = targets.copy()
    bad[1, 0, 3] = np.nan
    with pytest.raises(NonFiniteError, match="targets"):
        solver.solve_many(bad, seeds)
    with pytest.raises(InvalidInputError, match="threads"):
        solver.solve_many(targets, seeds, threads=0)
    with pytest.raises(InvalidInputError, match="threads"):
        solver.solve_many(targets, seeds, threads=100_000)


def _solve_many_in_a_forked_child(args: tuple) -> bytes:
    name, n, seed = args
    _, solver, targets, seeds, restarts = _case(name, n, seed)
    return solver.solve_many(targets, seeds, restarts, threads=2).q.tobytes()


@pytest.mark.timeout(300)  # a child that aborts leaves the pool waiting
def test_a_process_that_used_solve_many_can_fork_workers_that_use_it():
    # The study runner forks its workers; numba's prange on GNU OpenMP aborts a forked child
    # of a process that ran a parallel kernel ("fork() called from a process already using
    # GNU OpenMP"), which is why solve_many runs its own GIL-free threads.
    import multiprocessing

    _, solver, targets, seeds, restarts = _case("ur5", 16, 5)
    here = solver.solve_many(targets, seeds, restarts, threads=2).q.tobytes()
    with multiprocessing.get_context("fork").Pool(1) as pool:
        there = pool.apply(_solve_many_in_a_forked_child, (("ur5", 16, 5),))
    assert there == here
