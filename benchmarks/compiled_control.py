"""The compiled control path's sections of ``bench_control.py`` (imported from there).

[4] one ur5 step with diagnostics: ``TrackingController.step`` on the Python path (Python
    objects, ``use_path("python")``) vs the public ``step`` (the compiled step and its
    ``ControlOutput``) vs the bare compiled step (``cgactl.control.compiled.CompiledTaskStep``,
    buffers only) vs the Pinocchio baseline's step
    vs pink's ``solve_ik`` with daqp, interleaved in one closed loop each; then the Pinocchio
    baseline on the ``"compiled-step"`` path of ``simulate`` (Pinocchio's calls and one
    compiled call per step, ``cgactl.control.compiled.task_feed``) against those; the flop count
    of the compiled step (an operation count of its kernels, with the Jacobi sweeps it used)
    and the rate it achieves.
[5] ``simulate`` of the paper arm, eq. 46 circle, 10 s at 1 ms (10,001 steps), compiled loop
    vs Python loop.
[6] the first call in a fresh process (import + first compiled ``simulate``) with a cold and
    with a warm numba cache (a fresh ``NUMBA_CACHE_DIR``, then the same one again).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def step_flops(dof: int, rows: int, sweeps: int) -> int:
    """Operation count (+, −, ×, ÷, √ each 1) of one compiled stacked step on a revolute chain:
    kinematics ~226/joint + 200 (motor products, line maps, Jacobian columns), errors and
    task rows, h on J_x (3×3 Gram + LU), the warm start (Gram–Schmidt of the last rotations,
    W = Mᵀ V), one Jacobi SVD of the ``rows`` independent rows (``sweeps`` sweeps; per pair a
    dot 2p, rotations 6p + 6r, ~10 scalar) and the inverse."""
    p, r = max(dof, rows), min(dof, rows)
    kinematics = 226 * dof + 200
    task = 40 + 25 + 10 * dof
    h = 18 * dof + 20
    warm = 4 * r * r * r + 2 * p * r * r
    jacobi = sweeps * (2 * p * r + r * (r - 1) // 2 * (2 * p + 6 * p + 6 * r + 10))
    inverse = 3 * dof * rows * r + 2 * dof * rows
    return kinematics + task + h + warm + jacobi + inverse


#: steps a loop runs before the next loop's turn in :func:`blocked_median_us`
BLOCK = 50


def blocked_median_us(steppers: dict[str, Callable[[int], float]], steps: int) -> dict:
    """Median [µs] of each closed loop's timed step, the loops advanced in turn BLOCK steps
    at a time (the first step of each block, after another loop's, is not counted)."""
    times: dict[str, list[float]] = {name: [] for name in steppers}
    for start in range(0, steps, BLOCK):
        for name, step in steppers.items():
            for k in range(start, min(start + BLOCK, steps)):
                elapsed = step(k)
                if k > start:
                    times[name].append(elapsed)
    return {name: float(np.median(t) * 1e6) for name, t in times.items()}


def section_compiled_step(
    steps: int,
    interleaved: Callable[[dict[str, Callable[[int], float]], int], dict[str, float]],
    pink_stepper: Callable[[str], Callable[[int], float]],
    dt: float,
) -> None:
    """[4]: the compiled step against the Python step, Pinocchio's and pink's."""
    from cgactl import robots
    from cgactl.control import CircleReference, TaskLaw, TrackingController, use_path
    from cgactl.control.compiled import CompiledTaskStep, linalg
    from cgactl.control.compiled import task_layout as tl

    print(f"\n[4] one ur5 step with diagnostics, {steps} closed-loop steps each, dt = {dt} s")
    entry = robots.load("ur5")
    spec = entry.chain("arm")
    law = TaskLaw(k1=5.0, k2=5.0, error_path="cga")
    cga = TrackingController(entry.cga_chain("arm"), law, name="cga")
    pin = TrackingController(entry.pinocchio_kinematics("arm"), law, name="pinocchio")
    q0 = np.array(spec.q_nominal, dtype=np.float64)
    kin = pin.kinematics.kinematics(q0)
    reference = CircleReference(
        centre=kin.position - np.array([0.05, 0.0, 0.0]), radius=0.05, omega=np.pi,
        plane="xy", direction=kin.direction,
    )  # fmt: skip
    compiled = CompiledTaskStep(cga)  # the task-list engine over the law's task list

    def python_loop(controller: Any, path: str = "python") -> Callable[[int], float]:
        """The public ``controller.step`` in a closed loop on ``path`` (``"auto"``: the
        compiled step when the controller has one)."""
        state = {"q": q0.copy()}

        def step(k: int) -> float:
            sample = reference.sample(k * dt)
            with use_path(path):
                tic = time.perf_counter()
                qdot = controller.step(k * dt, state["q"], sample).qdot
                elapsed = time.perf_counter() - tic
            state["q"] = state["q"] + dt * qdot
            return elapsed

        return step

    def compiled_loop() -> Callable[[int], float]:
        state = {"q": q0.copy()}

        def step(k: int) -> float:
            ref = compiled.load_reference(reference.sample(k * dt))
            q = state["q"]
            tic = time.perf_counter()
            compiled(k * dt, q, ref)  # q̇ and the diagnostics into compiled.qdot / .diag
            elapsed = time.perf_counter() - tic
            state["q"] = q + dt * compiled.qdot
            return elapsed

        return step

    compiled(0.0, q0, compiled.load_reference(reference.sample(0.0)))  # compile / load the cache
    try:
        import qpsolvers

        solver = "daqp" if "daqp" in qpsolvers.available_solvers else qpsolvers.available_solvers[0]
        peers = {"pink": pink_stepper(solver)}
    except ImportError as exc:
        solver, peers = f"(pink missing: {exc})", {}
    t = interleaved(
        {"python": python_loop(cga), "public": python_loop(cga, "auto"),
         "compiled": compiled_loop(), "pinocchio": python_loop(pin), **peers},
        steps,
    )  # fmt: skip
    # the same loops in blocks of BLOCK steps: each step follows its own loop's step, as in
    # a control loop, so its code and data are in the caches (interleaved, every step runs
    # after pink's and Pinocchio's, which evict them)
    warm = blocked_median_us(
        {"compiled": compiled_loop(), "public": python_loop(cga, "auto"),
         **({"pink": pink_stepper(solver)} if peers else {})},
        steps,
    )  # fmt: skip
    # the sweeps of one closed-loop step: Jacobi from the rotations of the step before
    q = q0.copy()
    compiled(0.0, q, compiled.load_reference(reference.sample(0.0)))
    start = compiled.mats[tl.M_WARM_IND][:5, :5].copy()
    q = q + dt * compiled.qdot
    compiled(dt, q, compiled.load_reference(reference.sample(dt)))
    W = np.ascontiguousarray(compiled.mats[tl.M_JI][:5].T @ start)
    sweeps = linalg.jacobi(W, spec.dof, 5, start.copy(), True, np.zeros(9))
    flops = step_flops(spec.dof, 5, sweeps)
    with use_path("python"):
        step_py = cga.step(dt, q, reference.sample(dt))
    worst = float(np.abs(compiled.qdot - step_py.qdot).max())
    fed, fed_python = compiled_step_over_pinocchio(pin, reference, q0, dt, steps)
    print(
        f"  TrackingController.step  python {t['python']:7.2f} µs   compiled {t['compiled']:6.2f}"
        f" µs   pinocchio {t['pinocchio']:7.2f} µs"
        + (f"   pink solve_ik ({solver}) {t['pink']:7.2f} µs" if peers else f"   pink {solver}")
    )
    ratios = (
        f"  ratios: compiled/python = {t['compiled'] / t['python']:.3f}x   compiled/pinocchio = "
        f"{t['compiled'] / t['pinocchio']:.3f}x"
    )
    if peers:
        ratios += f"   compiled/pink = {t['compiled'] / t['pink']:.3f}x (goal ≤ 0.15x)"
    print(ratios + "   (goal: compiled ≤ 10 µs)")
    public = (
        f"  public TrackingController.step (compiled, ControlOutput) {t['public']:6.2f} µs   "
        f"public/python = {t['public'] / t['python']:.3f}x"
    )
    if peers:
        public += f"   public/pink = {t['public'] / t['pink']:.3f}x (goal ≤ 0.1x)"
    print(public)
    blocked = f"  in blocks of {BLOCK} steps (warm caches): compiled {warm['compiled']:6.2f} µs"
    if peers:
        blocked += (
            f"   pink solve_ik ({solver}) {warm['pink']:7.2f} µs   compiled/pink = "
            f"{warm['compiled'] / warm['pink']:.3f}x"
        )
    print(blocked + "   (goal: compiled ≤ 10 µs)")
    blocked = f"  in blocks of {BLOCK} steps: public step {warm['public']:6.2f} µs"
    if peers:
        blocked += f"   public/pink = {warm['public'] / warm['pink']:.3f}x (goal ≤ 0.1x)"
    print(blocked)
    print(
        f"  simulate, pinocchio: compiled-step {fed:6.2f} µs/step (Pinocchio's calls + one "
        f"compiled call)   python {fed_python:7.2f} µs/step   ratio compiled-step/python = "
        f"{fed / fed_python:.3f}x   (goal ≤ 30 µs; medians of compute_time, alternating runs)"
    )
    print(
        f"  compiled step: ~{flops} flops (operation count, {sweeps} Jacobi sweeps on the 5×6 "
        f"independent rows; the 6×6 solve rows' own SVD not counted) → "
        f"{flops / (t['compiled'] * 1e3):.2f} GFLOP/s achieved; "
        f"max |q̇ compiled − python| = {worst:.1e} rad/s"
    )


def compiled_step_over_pinocchio(
    controller: Any, reference: Any, q0: np.ndarray, dt: float, steps: int
) -> tuple[float, float]:
    """Median step time [µs] of ``simulate`` on the ``"compiled-step"`` path (the provider's
    fill and one compiled call per step) and on the Python path, from ``compute_time`` (each
    step's wall time; on the Python path kinematics + law only, so the ratio is conservative):
    the medians over three alternating pairs of runs of ``steps`` steps from the same start."""
    from cgactl.control import simulate, use_path

    simulate(controller, reference, q0, dt=dt, duration=2 * dt)  # compile / load the cache
    fed, python = [], []
    for _ in range(3):
        run = simulate(controller, reference, q0, dt=dt, duration=steps * dt)
        if run.path != "compiled-step":
            raise RuntimeError(f"the pinocchio controller ran on the {run.path!r} path")
        fed.append(float(np.median(run.compute_time)))
        with use_path("python"):
            slow = simulate(controller, reference, q0, dt=dt, duration=steps * dt)
        python.append(float(np.median(slow.compute_time)))
    return float(np.median(fed) * 1e6), float(np.median(python) * 1e6)


def section_compiled_simulate() -> None:
    """[5]: the compiled loop of the paper arm's eq. 46 run, against the Python loop."""
    from cgactl import robots
    from cgactl.control import CircleReference, TaskLaw, TrackingController, simulate, use_path

    print("\n[5] simulate: paper arm, eq. 46 circle, k1 = 1, k2 = 2, 10 s at 1 ms (10,001 steps)")
    chain = robots.load("paper_arm").cga_chain("arm")
    controller = TrackingController(chain, TaskLaw(k1=1.0, k2=2.0, error_path="cga"))
    args = {"dt": 1e-3, "duration": 10.0}
    simulate(controller, CircleReference(), np.zeros(6), **args)  # compile / load the cache
    times = []
    for _ in range(5):
        tic = time.perf_counter()
        run = simulate(controller, CircleReference(), np.zeros(6), **args)
        times.append(time.perf_counter() - tic)
    assert run.path == "compiled"
    tic = time.perf_counter()
    with use_path("python"):
        slow = simulate(controller, CircleReference(), np.zeros(6), **args)
    python = time.perf_counter() - tic
    best = min(times)
    print(
        f"  compiled {best * 1e3:7.1f} ms ({best / run.t.size * 1e6:.2f} µs/step, best of 5; "
        f"median {np.median(times) * 1e3:.1f} ms)   python {python:.2f} s   ratio "
        f"{best / python:.4f}x   (goal ≤ 50 ms, ≤ 5 µs/step)   max |Δq| = "
        f"{np.abs(run.q - slow.q).max():.1e} rad"
    )


FIRST_CALL = """
import time
tic = time.perf_counter()
import numpy as np
from cgactl import robots
from cgactl.control import CircleReference, TaskLaw, TrackingController, simulate
chain = robots.load("paper_arm").cga_chain("arm")
c = TrackingController(chain, TaskLaw(error_path="cga"))
run = simulate(c, CircleReference(), np.zeros(6), dt=1e-3, duration=0.01)
assert run.path == "compiled"
print(time.perf_counter() - tic)
"""


def section_cache() -> None:
    """[6]: first-call time of a fresh process, cold vs warm numba cache."""
    print("\n[6] fresh process: import + first compiled simulate (chain kernels + control step)")
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        out = []
        for _ in range(2):
            done = subprocess.run(
                [sys.executable, "-c", FIRST_CALL], env=env, cwd=ROOT, capture_output=True,
                text=True, check=True,
            )  # fmt: skip
            out.append(float(done.stdout.strip().splitlines()[-1]))
    print(
        f"  cold cache {out[0]:7.2f} s   warm cache {out[1]:6.2f} s   (the second process "
        "loads every kernel from the cache: no recompilation)"
    )
