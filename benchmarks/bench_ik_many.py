"""Throughput of ``CgaIK.solve_many`` on 2 threads against 1 (the same targets, the same rows:
the results are equal bit for bit, checked here), and against a loop of ``solve``.

    python benchmarks/bench_ik_many.py [--samples 2000] [--chains ur5,panda] [--repeat 5]

Per chain: the benchmark protocol's targets (seed 0) from the mid-range seed with the protocol's
200 restart rows per sample, cga's budget (40 iterations per attempt). Printed: solves per
second of the loop, of ``threads=1`` and of every core (the best of ``--repeat`` runs each), the
speed-up, the process CPU time over the wall time of the parallel run (≈ the cores it got:
the machine is shared, so a speed-up below the cores available may be the load, not the code)
and the work efficiency, CPU seconds of one thread over those of every thread for the same
solves (1: the parallel run does no extra work; its speed-up on idle cores is then about the
number of cores).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from anywhere

from cgactl.ik import CgaIK
from cgactl.studies.ik_benchmark.chains import load_chain
from cgactl.studies.ik_benchmark.protocol import sample_starts, target_configurations


def _best(fn, repeat: int) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """(best wall s, CPU s of that run)."""
    best, cpu = float("inf"), 0.0
    for _ in range(repeat):
        wall0, cpu0 = time.perf_counter(), time.process_time()
        fn()
        wall, used = time.perf_counter() - wall0, time.process_time() - cpu0
        if wall < best:
            best, cpu = wall, used
    return best, cpu


def bench_chain(name: str, samples: int, repeat: int) -> tuple[float, float, float, float, float]:
    """(loop, 1 thread, every thread) solves per second, the parallel run's CPU/wall and the
    work efficiency."""
    chain = load_chain(name)
    solver = CgaIK(chain.chain, lower=chain.lower, upper=chain.upper, iterations=40)
    targets = np.array(
        [chain.reference_pose(q) for q in target_configurations(chain, 0, 0, samples)]
    )
    rows = np.array([sample_starts(chain, 0, i, 200)[1] for i in range(samples)])
    seeds = np.tile(chain.mid, (samples, 1))
    one = solver.solve_many(targets, seeds, rows, threads=1)  # compiles / loads the kernel
    every = solver.solve_many(targets, seeds, rows)
    assert one.q.tobytes() == every.q.tobytes()  # the determinism the speed-up relies on
    loop, _ = _best(
        lambda: [solver.solve(targets[i], seeds[i], rows[i]) for i in range(samples)], 1
    )
    single, cpu_single = _best(lambda: solver.solve_many(targets, seeds, rows, threads=1), repeat)
    parallel, cpu = _best(lambda: solver.solve_many(targets, seeds, rows), repeat)
    return samples / loop, samples / single, samples / parallel, cpu / parallel, cpu_single / cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000)
    parser.add_argument("--chains", default="ur5,panda")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    threads = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
    print(f"threads: {threads}")
    print(f"{'chain':<10} {'loop /s':>10} {'1 thread /s':>12} {f'{threads} threads /s':>13}"
          f" {'speed-up':>9} {'CPU/wall':>9} {'efficiency':>10}")  # fmt: skip
    for name in args.chains.split(","):
        loop, single, parallel, load, work = bench_chain(name, args.samples, args.repeat)
        print(f"{name:<10} {loop:10.0f} {single:12.0f} {parallel:13.0f} {parallel / single:9.2f}"
              f" {load:9.2f} {work:10.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
