"""Time per IK solve: ``cga`` (cgactl.ik.CgaIK) against pink's ``solve_ik`` loop and against the
same iteration on Pinocchio (the ``pinocchio`` CLIK loop), all measured in this one run.

    python benchmarks/bench_ik.py [--samples 200] [--chains ur5,panda,kinova]

Per chain, every method solves the same targets (the benchmark protocol's, seed 0) from the
same mid-range seed with the same restart rows, each solve timed alone (the method built and
warmed up beforehand). Printed: median and mean µs per solve, the solve rate (Pinocchio's
forward kinematics, 1e-5 m / 1e-5 rad, inside the limits) and the ratios cga / peer (< 1: cga
is faster). The machine is shared: times are noisy, the ratios (same run) are the figure.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from anywhere

from cgactl.studies.ik_benchmark.chains import load_chain
from cgactl.studies.ik_benchmark.chunks import warm_solver
from cgactl.studies.ik_benchmark.methods import METHODS
from cgactl.studies.ik_benchmark.protocol import judge, sample_starts, target_configurations

METHODS_TIMED = ("cga", "pink", "pinocchio")


def bench_chain(name: str, samples: int) -> dict[str, tuple[float, float, float]]:
    """method → (median µs, mean µs, solve rate) on ``samples`` targets of chain ``name``."""
    chain = load_chain(name)
    targets = [chain.reference_pose(q) for q in target_configurations(chain, 0, 0, samples)]
    out = {}
    for method in METHODS_TIMED:
        options = tuple(sorted(METHODS.get(method).resolved().items()))
        solver = warm_solver(name, method, options)
        restarts = int(dict(options)["restarts"])
        times, solved = [], 0
        for i, target in enumerate(targets):
            _, rows = sample_starts(chain, 0, i, restarts)
            start = time.perf_counter()
            result = solver.solve(target, chain.mid, rows)
            times.append(time.perf_counter() - start)
            solved += judge(chain, target, result.q).success
        t = np.array(times) * 1e6
        out[method] = (float(np.median(t)), float(t.mean()), solved / samples)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--chains", default="ur5,panda,kinova")
    args = parser.parse_args()
    print(
        f"{'chain':<10} {'method':<10} {'median us':>10} {'mean us':>10} {'solved':>7}"
        f" {'cga/peer median':>16} {'cga/peer mean':>14}"
    )
    for name in args.chains.split(","):
        rows = bench_chain(name, args.samples)
        cga = rows["cga"]
        for method, (median, mean, rate) in rows.items():
            ratio = "" if method == "cga" else f"{cga[0] / median:16.4f} {cga[1] / mean:14.4f}"
            print(f"{name:<10} {method:<10} {median:10.1f} {mean:10.1f} {100 * rate:6.1f}% {ratio}")


if __name__ == "__main__":
    main()
