"""QPController step vs pink's ``solve_ik`` step on the ur5, both backends, in one run.

    python benchmarks/bench_qp.py [--steps 200] [--rounds 15]

Our side: ``QPController.step`` (kinematics of the CGA chain, the law's task rows, the velocity
box, the QP solve, the diagnostics of ``ControlOutput``) on the ur5 arm chain following a
circle; ``velocity`` is the same without the diagnostics. Peer: pink's ``Configuration.update``
+ ``solve_ik`` of a frame task on the same robot with the same velocity box and damping (the
section [3] set-up of ``bench_control.py``). Each closed loop runs ``steps`` consecutive steps
per round, the loops take turns, and a step's time is the minimum over ``rounds`` of the
round's CPU time (``time.thread_time``: the machine is shared, so the time the process was
not running is left out) divided by ``steps``. Goals: ratio ≤ 0.5 with daqp, ≤ 0.2 with OSQP.

Our step runs the task QP's fast path over the law's task list (``baselines.qp_task_fast``: the
tasks, their rows, the box, P, p and the diagnostics in one numba call, then daqp / the
warm-started OSQP); ``use_path("python")`` runs the Python objects.
The profiles replay recorded states through each part of either path alone (same timing rule).
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench_control import (
    DAMPING,
    DT,
    SOLVE_TOLERANCE,
    VELOCITY_LIMIT,
    target_at,
    ur5_setup,
)

GOALS = {"daqp": 0.5, "osqp": 0.2}


def cpu_per_step(loops: dict[str, Callable[[int], Any]], steps: int, rounds: int) -> dict:
    """Minimum over rounds of the CPU seconds per step of each loop (the loops alternate)."""
    best = {name: np.inf for name in loops}
    counter = dict.fromkeys(loops, 0)
    for _ in range(rounds):
        for name, step in loops.items():
            k0 = counter[name]
            start = time.thread_time()
            for k in range(k0, k0 + steps):
                step(k)
            best[name] = min(best[name], (time.thread_time() - start) / steps)
            counter[name] = k0 + steps
    return best


def pink_loop(solver: str) -> Callable[[int], Any]:
    """pink closed loop on the ur5: one call = Configuration.update + solve_ik + integrate."""
    from pink import solve_ik

    model, configuration, task, (limits, pin) = ur5_setup()
    start = configuration.get_transform_frame_to_world("tool0").copy()
    kwargs = {"eps_abs": SOLVE_TOLERANCE, "eps_rel": SOLVE_TOLERANCE} if solver == "osqp" else {}
    targets = [target_at(start, k * DT, pin) for k in range(400)]  # periodic: 2 s = 200 steps

    def step(k: int) -> Any:
        task.set_target(targets[k % 400])
        q = configuration.q
        configuration.update(q)
        qdot = solve_ik(configuration, [task], DT, solver, damping=DAMPING, limits=limits, **kwargs)
        configuration.update(pin.integrate(model, q, qdot * DT))
        return qdot

    return step


def ur5_controller(solver: str) -> tuple[Any, Any, np.ndarray]:
    """QPController over the CGA ur5 arm chain, its circle reference and start q."""
    from cgactl import robots
    from cgactl.baselines.qp import QPController
    from cgactl.control import CircleReference, TaskLaw

    entry = robots.load("ur5")
    spec = entry.chain("arm")
    chain = entry.cga_chain("arm")
    q0 = np.array(spec.q_nominal, dtype=np.float64)
    kin = chain.kinematics(q0)
    reference = CircleReference(
        centre=kin.position - np.array([0.05, 0.0, 0.0]), radius=0.05, omega=np.pi,
        plane="xy", direction=kin.direction,
    )  # fmt: skip
    vlim = np.minimum(spec.velocity_limit, VELOCITY_LIMIT)
    controller = QPController(chain, TaskLaw(k1=5.0, k2=5.0), spec.lower, spec.upper, vlim, DT,
                              solver=solver, regularization=DAMPING)  # fmt: skip
    return controller, reference, q0


def our_loop(solver: str, diagnostics: bool) -> Callable[[int], Any]:
    """Our closed loop (zero-order hold): one call = sample + step (or velocity) + integrate."""
    controller, reference, q0 = ur5_controller(solver)
    samples = [reference.sample(k * DT) for k in range(400)]
    state = {"q": q0}

    def step(k: int) -> Any:
        sample = samples[k % 400]
        if diagnostics:
            qdot = controller.step(k * DT, state["q"], sample).qdot
        else:
            qdot = controller.velocity(state["q"], sample)[0]
        state["q"] = state["q"] + DT * qdot
        return qdot

    return step


def _replay(solver: str, steps: int) -> tuple[Any, list[Any], list[np.ndarray]]:
    """A controller, ``steps`` reference samples and the closed-loop states they lead to."""
    c, reference, q = ur5_controller(solver)
    samples = [reference.sample(k * DT) for k in range(steps)]
    qs = []
    for k in range(steps):
        qs.append(q)
        q = q + DT * c.step(k * DT, q, samples[k]).qdot
    return c, samples, qs


def cyclic(parts: dict[str, Callable[[int], Any]], steps: int) -> dict[str, Callable[[int], Any]]:
    """Each part called on state ``k % steps``."""
    return {name: (lambda k, f=f: f(k % steps)) for name, f in parts.items()}


def profile_python(solver: str, steps: int, rounds: int) -> dict[str, float]:
    """CPU µs of each part of QPController.step on the Python path, on recorded states."""
    from cgactl.baselines.qp_solver import velocity_bounds
    from cgactl.control import use_path
    from cgactl.control.tasks.controller import evaluate_tasks

    c, samples, qs = _replay(solver, steps)
    kins = [c.kinematics.kinematics(x) for x in qs]

    def evaluated(i: int) -> Any:
        return evaluate_tasks(c.all_tasks, c._hook, c._source, qs[i], kins[i], samples[i])

    values = [evaluated(i) for i in range(steps)]
    levels = [[c.law.level_rows(v, level) for level in c.law.levels] for v in values]
    boxes = [velocity_bounds(x, c.lower, c.upper, c.velocity_limit, c.dt) for x in qs]
    none = np.zeros((0, c.dof)), np.zeros(0)
    parts: dict[str, Callable[[int], Any]] = {
        "step (all)": lambda i: c.python_step(i * DT, qs[i], samples[i]),
        "check_q": lambda i: c.check_q(qs[i]),
        "kinematics": lambda i: c.kinematics.kinematics(qs[i]).J_x,
        "tasks evaluated": evaluated,
        "level rows": lambda i: [c.law.level_rows(values[i], lv) for lv in c.law.levels],
        "velocity box": lambda i: velocity_bounds(qs[i], c.lower, c.upper, c.velocity_limit, c.dt),
        "QP assembly + solve": lambda i: c._cascade(levels[i], *boxes[i], *none),
    }
    with use_path("python"):
        best = cpu_per_step(cyclic(parts, steps), steps, rounds)
    return {name: t * 1e6 for name, t in best.items()}


def profile_fast(solver: str, steps: int, rounds: int) -> dict[str, float]:
    """CPU µs of each part of QPController.step on the fast path (``TaskQPFastPath``), on
    recorded states."""
    from cgactl.control.compiled.reference import load_sample

    c, samples, qs = _replay(solver, steps)
    f = c._fast
    parts: dict[str, Callable[[int], Any]] = {
        "step (all)": lambda i: c.step(i * DT, qs[i], samples[i]),
        "reference into buffer": lambda i: load_sample(samples[i], f.ref),
        "tasks, rows, box, P, p (one numba call)": lambda i: f.tasks.begin(qs[i], i * DT),
        "QP solve and clip": lambda i: f._cascade(assembled=True),
        "output (one copy, lazy objects)": lambda i: f.outputs.output(f.outputs.copy(), 0.0,
                                                                       samples[i]),
    }  # fmt: skip
    best = cpu_per_step(cyclic(parts, steps), steps, rounds)
    return {name: t * 1e6 for name, t in best.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200, help="steps per round")
    parser.add_argument("--rounds", type=int, default=15, help="rounds (minimum taken)")
    args = parser.parse_args()
    warnings.filterwarnings("ignore", module="qpsolvers")  # pink's OSQP call converts P to CSC
    print(f"ur5, {args.steps} closed-loop steps per round, {args.rounds} rounds, dt = {DT} s;"
          " CPU µs per step (min over rounds)")  # fmt: skip
    agree = []
    for solver in ("daqp", "osqp"):
        loops = {
            "pink": pink_loop(solver),
            "step": our_loop(solver, True),
            "velocity": our_loop(solver, False),
        }
        t = cpu_per_step(loops, args.steps, args.rounds)
        ratio = t["step"] / t["pink"]
        verdict = "meets" if ratio <= GOALS[solver] else "misses"
        print(
            f"  {solver:4}: QPController step {t['step'] * 1e6:7.1f}  velocity "
            f"{t['velocity'] * 1e6:7.1f}  pink solve_ik {t['pink'] * 1e6:7.1f}   ratio step/pink "
            f"= {ratio:.2f}x, velocity/pink = {t['velocity'] / t['pink']:.2f}x   "
            f"(goal ≤ {GOALS[solver]}x: {verdict})"
        )
        agree.append(our_loop(solver, False))
    worst = max(float(np.abs(agree[0](k) - agree[1](k)).max()) for k in range(args.steps))
    print(f"  max |q̇ daqp − q̇ osqp| along {args.steps} steps of the loop: {worst:.1e} rad/s")
    for solver in ("daqp", "osqp"):
        for path, profile in (("fast", profile_fast), ("python", profile_python)):
            parts = profile(solver, args.steps, args.rounds)
            total = parts.pop("step (all)")
            print(f"\n  where a {solver} step goes on the {path} path (CPU µs, replayed states; "
                  f"step {total:.1f}):")  # fmt: skip
            for name, value in parts.items():
                print(f"    {name:40} {value:7.1f}  {value / total:5.0%}")
            print(f"    {'(sum of the parts)':40} {sum(parts.values()):7.1f}")


if __name__ == "__main__":
    main()
