"""cgactl ik-benchmark [options]: IK solve rate and time per solve per method, the arm chains.

``cgactl ik-benchmark [--robots R,...] [--methods M,...] [--samples N] [--samples-of M=N,...]
[--seed S] [--timeout-ms T] [--executor serial|dask] [--scheduler ADDRESS] [--workers K]
[--out DIR]``:
the TRAC-IK-style IK benchmark over the arm chains (see :mod:`studies.ik_benchmark.protocol`);
an interrupted run resumes with its missing chunks. Also ``python -m studies.ik_benchmark``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one BLAS thread per process (the serial executor)

import argparse  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

from cgactl.errors import CgaError  # noqa: E402
from cgactl.studies.ik_benchmark.chains import arm_names  # noqa: E402
from cgactl.studies.ik_benchmark.methods import METHODS  # noqa: E402
from cgactl.studies.ik_benchmark.primitives import TARGET_KINDS  # noqa: E402
from cgactl.studies.ik_benchmark.run import (  # noqa: E402
    DEFAULT_OUT,
    EXECUTORS,
    BenchmarkConfig,
    BenchmarkOutcome,
    run_benchmark,
)


def _names(text: str) -> tuple[str, ...]:
    return tuple(n.strip() for n in text.split(",") if n.strip())


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {value}")
    return value


def _method_counts(text: str) -> tuple[tuple[str, int], ...]:
    """``nlp=2000,pink=5000`` as ((method, count), ...)."""
    pairs = []
    for part in _names(text):
        name, sep, count = part.partition("=")
        if not sep or not name.strip():
            raise argparse.ArgumentTypeError(f"expected METHOD=N, got {part!r}")
        pairs.append((name.strip(), _positive_int(count.strip())))
    return tuple(pairs)


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value > 0.0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def _parser() -> argparse.ArgumentParser:
    methods = ", ".join(f"{n} ({e.doc.split(' (')[0]})" for n, e in METHODS.items())
    parser = argparse.ArgumentParser(
        prog="cgactl ik-benchmark",
        description="TRAC-IK-style IK benchmark: solve rate and time per solve per chain and "
        "method.",
        epilog=f"robots: {', '.join(arm_names())}. methods: {methods}.",
    )
    parser.add_argument(
        "--robots",
        type=_names,
        default=tuple(arm_names()),
        help="comma-separated chain names (default: all)",
    )
    parser.add_argument(
        "--methods",
        type=_names,
        default=None,
        help="comma-separated method names (default: all; with --targets primitives, every "
        "method that solves them)",
    )
    parser.add_argument(
        "--samples", type=_positive_int, default=10_000, help="targets per chain (default 10000)"
    )
    parser.add_argument(
        "--samples-of",
        type=_method_counts,
        default=(),
        metavar="METHOD=N[,...]",
        help="targets per chain of single methods, e.g. nlp=2000: the first N of the same "
        "sequence (default: --samples for every method)",
    )
    parser.add_argument("--seed", type=int, default=0, help="protocol seed (default 0)")
    parser.add_argument(
        "--timeout-ms",
        type=_positive_float,
        default=5.0,
        help="wall-time limit of the within-timeout rate [ms] (default 5)",
    )
    parser.add_argument(
        "--executor",
        choices=EXECUTORS,
        default="dask",
        help="dask (default) or serial (in this process)",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        help="address of a running Dask scheduler, e.g. tcp://host:8786 "
        "(default: a local cluster started for the run)",
    )
    parser.add_argument(
        "--workers",
        type=_positive_int,
        default=2,
        help="processes of the local cluster (default 2)",
    )
    parser.add_argument(
        "--out", type=Path, default=DEFAULT_OUT, help=f"output directory (default {DEFAULT_OUT})"
    )
    parser.add_argument(
        "--targets",
        choices=TARGET_KINDS,
        default="pose",
        help="pose (default: the protocol's full poses) or primitives (a plane, a look-at point "
        "and a line per sample; by default every method with a task solver)",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress display")
    return parser


def _print_outcome(outcome: BenchmarkOutcome) -> None:
    rows = outcome.aggregates.rows
    print(
        f"{len(outcome.chunks)} chunks ({len(outcome.computed)} computed now, "
        f"{len(outcome.chunks) - len(outcome.computed)} reused), {outcome.wall_s:.1f} s"
    )
    print(f"{'chain':18s} {'method':10s} {'seed':6s} {'solved':>8s} {'≤T':>8s} {'mean ms':>9s}")
    for r in rows:
        family = "" if r.get("targets", "pose") == "pose" else f" {r['targets']}"
        if str(r.get("note", "")).startswith("n/a"):
            print(f"{r['chain']:18s} {r['method']:10s} {r['seed_kind']:6s} {r['note']}")
            continue
        print(
            f"{r['chain']:18s} {r['method']:10s} {r['seed_kind']:6s} "
            f"{100 * r['solve_rate']:7.2f}% {100 * r['within_timeout_rate']:7.2f}% "
            f"{r['mean_time_ms']:9.3f}{family}"
        )
    for r in rows:  # cga's mean time per solve over each peer's, per chain and seed kind
        ratios = {k: v for k, v in r.items() if k.startswith("cga_over_") and v == v}
        if r["method"] == "cga" and ratios:
            text = ", ".join(f"{k} = {v:.3f}" for k, v in ratios.items())
            family = "" if r.get("targets", "pose") == "pose" else f" ({r['targets']})"
            print(f"{r['chain']:18s} {r['seed_kind']:6s} {text}{family}")
    means: dict[str, list[float]] = {}
    for r in rows:
        means.setdefault(r["method"], []).append(r["mean_time_ms"])
    if "cga" in means and "pink" in means:
        ratio = sum(means["cga"]) / sum(means["pink"])
        print(f"mean time per solve, cga / pink = {ratio:.3f} (same run)")
    print(f"results: {outcome.summary_csv.parent.resolve()}/ik_results.parquet")
    print(f"report: {outcome.index.resolve()}")


def methods_for(targets: str) -> tuple[str, ...]:
    """The default methods of a run: every one for full poses; for the primitive targets,
    those with a task solver (``IKMethod.build_tasks``)."""
    return tuple(name for name, entry in METHODS.items() if targets == "pose" or entry.build_tasks)


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status (0 done, 2 bad input or unreachable scheduler)."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    if args_list[:1] == ["ik-benchmark"]:
        args_list = args_list[1:]
    try:
        args = _parser().parse_args(args_list)
    except SystemExit as exc:  # argparse printed the usage and the error
        return int(exc.code or 0)
    methods = args.methods or methods_for(args.targets)
    for method, _ in args.samples_of:
        if method in METHODS and method not in methods:
            print(f"cgactl ik-benchmark: a sample count is given for {method!r}, which this run "
                  f"does not have (methods: {', '.join(methods)})", file=sys.stderr)  # fmt: skip
            return 2
    config = BenchmarkConfig(
        robots=args.robots,
        methods=methods,
        samples=args.samples,
        samples_by_method=args.samples_of,
        seed=args.seed,
        timeout_s=args.timeout_ms * 1e-3,
        executor=args.executor,
        scheduler=args.scheduler,
        workers=args.workers,
        out=args.out,
        targets=args.targets,
    )
    try:
        outcome = run_benchmark(config, progress=not args.quiet)
    except CgaError as exc:
        print(f"cgactl ik-benchmark: {exc}", file=sys.stderr)
        return 2
    _print_outcome(outcome)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
