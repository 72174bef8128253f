"""numba compiles once: a second fresh process loads every kernel of a compiled closed loop
from the cache (``cache=True``) and compiles nothing.

Both processes use the session's cache (``NUMBA_CACHE_DIR`` or cgactl's default): the first
compiles and files whatever of the workload is not there yet (on a fresh machine all of it,
which the rest of the suite then loads instead of compiling it again). The second runs with
``NUMBA_DEBUG_CACHE=1``, which makes numba print a line for every cache index and data file it
loads or saves: any ``saved`` line means a kernel was compiled again.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

WORKLOAD = """
import numpy as np
from cgactl import robots
from cgactl.control import CircleReference, TaskLaw, TrackingController, simulate
from cgactl.control.compiled import CompiledTaskStep
from cgactl.ik import CgaIK, pose_error
chain = robots.load("paper_arm").cga_chain("arm")
controller = TrackingController(chain, TaskLaw(error_path="cga"))
run = simulate(controller, CircleReference(), np.zeros(6), dt=1e-3, duration=0.01)
step = CompiledTaskStep(controller)
code = step(0.0, np.zeros(6), step.load_reference(CircleReference().sample(0.0)))
ik = CgaIK(chain, iterations=5)  # the IK kernels: the solve, and the pose error it calls
result = ik.solve(chain.pose(np.full(6, 0.1)), np.zeros(6))
error = pose_error(np.eye(4), np.eye(4))
print("path", run.path, "code", code)
"""


def _run(debug: bool) -> str:
    env = {**os.environ, "NUMBA_DEBUG_CACHE": "1" if debug else "0"}
    done = subprocess.run(
        [sys.executable, "-c", WORKLOAD], cwd=ROOT, env=env, capture_output=True, text=True,
        check=False, timeout=900,
    )  # fmt: skip
    if done.returncode:
        pytest.fail(f"the workload failed:\n{done.stderr}")
    return done.stdout


@pytest.mark.slow
def test_a_second_fresh_process_loads_every_kernel_and_compiles_none() -> None:
    first = _run(debug=False)
    assert "path compiled code 0" in first
    second = _run(debug=True)
    lines = [line for line in second.splitlines() if line.startswith("[cache]")]
    saved = [line for line in lines if " saved " in line]
    loaded = [line for line in lines if "data loaded" in line]
    assert "path compiled code 0" in second
    assert saved == []
    assert len(loaded) >= 10  # the chain kernels, the law step and its linear algebra
