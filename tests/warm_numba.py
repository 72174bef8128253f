"""Fill numba's cache before the suite (``make test`` runs this beside the lint and the docs).

On a fresh machine every compiled kernel is compiled by the first process that calls it. Under
pytest-xdist the two workers, and the Dask clusters and pools their tests start, begin on the
same few kernels at once and compile them side by side (four compiling processes on two cores
at the start of a cold run). Here two processes share the shipped studies' cases out by
compile family (``cgactl.studies.case_order.compile_family``: method, kinematics provider,
task lists or not), so that each family is compiled once, on one core, while the other core
compiles another; every case runs for a few steps only. Nothing is written but the caches
(``NUMBA_CACHE_DIR``, ``CGACTL_CACHE_DIR``); a case that fails here is named and left to the
suite, which runs it whole.
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

WORKERS = 2
SHORT = 0.02  # [s] simulated time per case: enough to call every kernel of its run


def _families() -> list[list[tuple[str, int]]]:
    """The shipped cases (study file, case index) grouped by compile family, largest first."""
    from cgactl.studies import STUDIES_DIR
    from cgactl.studies.case_order import compile_family
    from cgactl.studies.spec import expand_cases, load_study

    groups: dict[tuple[str, str, bool], list[tuple[str, int]]] = {}
    for file in sorted(STUDIES_DIR.glob("*.toml")):
        for index, case in enumerate(expand_cases(load_study(file))):
            groups.setdefault(compile_family(case), []).append((str(file), index))
    return sorted(groups.values(), key=len, reverse=True)


def _warm(share: list[tuple[str, int]]) -> tuple[int, list[str]]:
    """Run each case of ``share`` for :data:`SHORT` seconds; the failures' names."""
    from cgactl.studies.cases import run_case
    from cgactl.studies.spec import expand_cases, load_study

    failed = []
    for file, index in share:
        study = load_study(file)
        short = replace(study, duration=min(study.duration, SHORT),
                        transient=min(study.transient, 0.5 * SHORT))  # fmt: skip
        case = expand_cases(short)[index]
        try:
            run_case(case, lambda fraction: None)
        except Exception as error:  # the suite runs the case and reports it
            failed.append(f"{study.name}/{case.name}: {type(error).__name__}: {error}")
    return len(share), failed


def main() -> int:
    start = time.perf_counter()
    families = _families()
    shares: list[list[tuple[str, int]]] = [[] for _ in range(WORKERS)]
    for k, family in enumerate(families):
        shares[k % WORKERS] += family
    with ProcessPoolExecutor(WORKERS) as pool:
        done = list(pool.map(_warm, shares))
    failed = [line for _, lines in done for line in lines]
    for line in failed:
        print(f"warm_numba: {line}", file=sys.stderr)
    cases = sum(n for n, _ in done)
    print(f"warm_numba: {cases} shipped cases of {len(families)} compile families on "
          f"{WORKERS} processes in {time.perf_counter() - start:.0f} s"
          f"{f', {len(failed)} failed (the suite runs them whole)' if failed else ''}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
