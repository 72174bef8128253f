"""Time cgactl's core products against clifford (g3c) and kingdon on the same motors.

Prints, for each operation, the median time per call [µs] of each library and the ratios
cgactl/clifford and cgactl/kingdon (goal: cgactl ≤ 0.5× clifford). Run:

    python benchmarks/bench_algebra.py [--repeat 7] [--number 20000]

All three libraries compute the same numbers (checked before timing).
"""

from __future__ import annotations

import argparse
import sys
import timeit
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from anywhere

from cgactl import Multivector, up
from cgactl.basis import BLADE_NAMES, blade_index
from cgactl.entities import line
from cgactl.motors import screw_motor


def cgactl_motors(rng: np.random.Generator, count: int) -> list[Multivector]:
    out = []
    for _ in range(count):
        n = rng.normal(size=3)
        out.append(screw_motor(line(rng.normal(size=3), n), rng.uniform(-3, 3), rng.normal()))
    return out


def to_clifford(layout: Any, A: Multivector) -> Any:
    value = np.zeros(32)
    for k, name in enumerate(layout.names):
        idx, sign = blade_index(name if name else "1")
        value[k] = sign * A.coefficients[idx]
    return layout.MultiVector(value=value)


def to_kingdon(alg: Any, A: Multivector) -> Any:
    """Sparse kingdon multivector with only the non-zero blades (its fast path)."""
    values = {}
    for i, name in enumerate(BLADE_NAMES):
        if A.coefficients[i] != 0.0:
            values["e" if name == "1" else name] = float(A.coefficients[i])
    return alg.multivector(values)


def kingdon_coefficients(X: Any) -> np.ndarray:
    out = np.zeros(32)
    for key, value in zip(X.keys(), X.values(), strict=True):
        name = X.algebra.bin2canon[key] if isinstance(key, int) else key
        idx, sign = blade_index("1" if name == "e" else name)
        out[idx] = sign * float(value)
    return out


def median_us(fn: Callable[[], Any], repeat: int, number: int) -> float:
    times = timeit.repeat(fn, repeat=repeat, number=number)
    return float(np.median(times)) / number * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--number", type=int, default=20000)
    args = parser.parse_args()

    from clifford.g3c import layout
    from kingdon import Algebra

    alg = Algebra(4, 1)
    rng = np.random.default_rng(0)
    motors = cgactl_motors(rng, 6)
    x = up(rng.normal(size=3))
    cl = [to_clifford(layout, m) for m in motors]
    kd = [to_kingdon(alg, m) for m in motors]
    cl_x, kd_x = to_clifford(layout, x), to_kingdon(alg, x)
    a, b = motors[0], motors[1]
    ca, cb, ka, kb = cl[0], cl[1], kd[0], kd[1]

    def six_cgactl() -> Multivector:
        m0, m1, m2, m3, m4, m5 = motors
        return m0 * m1 * m2 * m3 * m4 * m5

    def six_clifford() -> Any:
        m0, m1, m2, m3, m4, m5 = cl
        return m0 * m1 * m2 * m3 * m4 * m5

    def six_kingdon() -> Any:
        m0, m1, m2, m3, m4, m5 = kd
        return m0 * m1 * m2 * m3 * m4 * m5

    cases: list[tuple[str, Callable[[], Any], Callable[[], Any], Callable[[], Any]]] = [
        ("geometric product of two motors", lambda: a * b, lambda: ca * cb, lambda: ka * kb),
        (
            "motor sandwich of a point",
            lambda: a.sandwich(x),
            lambda: ca * cl_x * ~ca,
            lambda: ka >> kd_x,
        ),
        ("6-factor motor product", six_cgactl, six_clifford, six_kingdon),
    ]
    # same numbers from the three libraries before timing anything
    for name, ours, theirs_cl, theirs_kd in cases:
        ref = ours().coefficients
        got_cl = to_clifford(layout, Multivector(ref)).value
        assert np.allclose(theirs_cl().value, got_cl, atol=1e-10), name
        assert np.allclose(kingdon_coefficients(theirs_kd()), ref, atol=1e-10), name

    print(
        f"{'operation':34s} {'cgactl':>9s} {'clifford':>9s} {'kingdon':>9s} "
        f"{'/clifford':>10s} {'/kingdon':>9s}   (µs per call, median of {args.repeat})"
    )
    for name, ours, theirs_cl, theirs_kd in cases:
        t_us = median_us(ours, args.repeat, args.number)
        t_cl = median_us(theirs_cl, args.repeat, args.number)
        t_kd = median_us(theirs_kd, args.repeat, args.number)
        print(
            f"{name:34s} {t_us:9.3f} {t_cl:9.3f} {t_kd:9.3f} {t_us / t_cl:10.3f} {t_us / t_kd:9.3f}"
        )


if __name__ == "__main__":
    main()
