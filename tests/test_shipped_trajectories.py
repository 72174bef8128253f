"""The shipped studies' joint trajectories, every step, against the ones recorded before the
control code was restructured (``tests/data/shipped_trajectories.json``, written by
``tests/data/record_shipped_trajectories.py`` from the commit named in each record).

Bits are only comparable on the CPU they were recorded on: numba compiles for the host CPU and
the BLAS picks kernels per CPU, so round-off differs between CPU families. On a platform with a
record of its own (same numba target CPU and numpy), every case's q and q̇ must be bit for bit
identical. On every platform, the 11 recorded samples of each array must agree to 1e-9
(rad, rad/s; the QP cases differ by up to 2.3e-11 between an Intel and an AMD host), except
that a chaotic case is compared only up to the step where round-off is known to take over.
The Python loop is forced (the compiled loop has its own equality test)."""

from __future__ import annotations

import hashlib
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from cgactl.control import use_path
from cgactl.studies import STUDIES_DIR
from cgactl.studies.cases import run_case
from cgactl.studies.spec import expand_cases, load_study

sys.path.insert(0, str(Path(__file__).parent / "data"))
from record_shipped_trajectories import platform_key

RECORDED = Path(__file__).parent / "data" / "shipped_trajectories.json"
SAMPLE_TOLERANCE = 1e-9


def _run(job: tuple[str, int]) -> tuple[str, str, dict[str, np.ndarray]]:
    file, index = job
    study = replace(load_study(file), store_every=1)
    case = expand_cases(study)[index]
    with use_path("python"):
        result = run_case(case, lambda fraction: None)
    keys = [k for k in result.arrays if k.endswith((".q", ".qdot"))]
    return study.name, case.name, {k: np.ascontiguousarray(result.arrays[k]) for k in keys}


def _digest(array: np.ndarray) -> str:
    return hashlib.sha256(array.astype(np.float64).tobytes()).hexdigest()


def _platform_hashes(data: dict[str, Any]) -> dict[str, str] | None:
    here = platform_key()
    for record in data.get("platforms", []):
        if record["platform"] == here:
            return dict(record["sha256"])
    return None


@pytest.mark.slow
def test_every_shipped_case_reproduces_its_recorded_trajectory() -> None:
    data: dict[str, Any] = json.loads(RECORDED.read_text())
    recorded: dict[str, Any] = data["cases"]
    jobs = []
    for file in sorted(STUDIES_DIR.glob("*.toml")):
        study = load_study(file)
        if study.name in recorded:
            jobs += [(str(file), i) for i in range(len(expand_cases(study)))]
    assert len(jobs) == sum(len(cases) for cases in recorded.values()) == 43
    with ProcessPoolExecutor(2) as pool:
        runs = list(pool.map(_run, jobs))
    hashes = _platform_hashes(data)
    chaotic: dict[str, int] = data.get("chaotic_after_step", {})
    mismatches = []
    for study, case, arrays in runs:
        expected = recorded[study][case]
        assert sorted(arrays) == sorted(expected), (study, case)
        for key, array in arrays.items():
            want = expected[key]
            assert list(array.shape) == want["shape"], (study, case, key)
            if hashes is not None and _digest(array) != hashes[f"{study}/{case}/{key}"]:
                mismatches.append(f"{study}/{case} {key}: not bit for bit identical")
            index = np.array(want["samples_index"])
            keep = index < chaotic.get(f"{study}/{case}", array.shape[0])
            diff = np.abs(array[index[keep]] - np.array(want["samples"])[keep]).max()
            if diff > SAMPLE_TOLERANCE:
                mismatches.append(f"{study}/{case} {key}: sampled difference {diff:.3g}")
    assert not mismatches, "\n".join(mismatches)
