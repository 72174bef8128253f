"""Record the shipped studies' trajectories for this platform into ``shipped_trajectories.json``.

Run it from a checkout of the commit whose trajectories are the reference (the code before a
refactor), with that checkout first on ``sys.path``::

    cd <old checkout> && python <this file> <json file>

Each case's q and q̇ arrays are hashed (SHA-256 of the float64 bytes) under a platform key:
compiled code and BLAS kernels are chosen per CPU, so round-off, and with it the bits,
differ between CPU families. The 11 samples stored with the first record serve as the
reference on a platform that has no record of its own.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np


def platform_key() -> dict[str, str]:
    """What decides the bits: the CPU numba compiles for and the numpy version."""
    import llvmlite.binding as llvm

    return {"llvm_cpu": llvm.get_host_cpu_name(), "numpy": np.__version__}


def _run(job: tuple[str, int]) -> tuple[str, str, dict[str, str]]:
    from cgactl.studies.cases import run_case
    from cgactl.studies.spec import expand_cases, load_study

    file, index = job
    study = replace(load_study(file), store_every=1)
    case = expand_cases(study)[index]
    result = run_case(case, lambda fraction: None)
    hashes = {
        key: hashlib.sha256(np.ascontiguousarray(array).astype(np.float64).tobytes()).hexdigest()
        for key, array in result.arrays.items()
        if key.endswith((".q", ".qdot"))
    }
    return study.name, case.name, hashes


def main(target: Path) -> None:
    from cgactl.studies import STUDIES_DIR
    from cgactl.studies.spec import expand_cases, load_study

    data = json.loads(target.read_text())
    jobs = []
    for file in sorted(STUDIES_DIR.glob("*.toml")):
        study = load_study(file)
        if study.name in data["cases"]:
            jobs += [(str(file), i) for i in range(len(expand_cases(study)))]
    with ProcessPoolExecutor(2) as pool:
        runs = list(pool.map(_run, jobs))
    cases: dict[str, dict[str, str]] = {}
    for study, case, hashes in runs:
        cases.update({f"{study}/{case}/{key}": digest for key, digest in hashes.items()})
    git = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout
    record = {"platform": platform_key(), "git": git.strip(), "sha256": cases}
    data.setdefault("platforms", []).append(record)
    target.write_text(json.dumps(data, indent=0) + "\n")
    print(f"{len(cases)} arrays recorded for {record['platform']}")


if __name__ == "__main__":
    sys.path.insert(0, str(Path.cwd()))
    main(Path(sys.argv[1]))
