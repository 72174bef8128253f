"""Step-time ratios of the control baselines, all measured in this one run.

    python benchmarks/bench_control.py [--steps 400]

Sections:
1. QP solve per call, 6 variables (ur5 frame task along a closed loop): the persistent OSQP
   path of ``baselines.qp`` vs ``qpsolvers.solve_qp(solver="osqp")`` (rebuilt every call) vs
   daqp, and the effect of the OSQP tolerance on q̇ against daqp's exact active-set answer.
2. ``baselines.qp`` vs pink's ``solve_ik`` on the same ur5 frame task, same kinematics
   (pink's ``Configuration``), same cost and bounds, same backend (osqp, daqp).
3. Controllers on the ur5 arm chain with one law (stacked position + tool direction): the CGA
   ``TrackingController`` vs the ``pinocchio`` one, and ``QPController`` (osqp, daqp; over
   either provider) vs pink's ``solve_ik`` step (its ``Configuration.update`` + pose task).
   Skipped, with the reason, while ``cgactl.SerialChain`` or ``PinocchioKinematics`` is missing.
4-6. The compiled control path (``benchmarks/compiled_control.py``): one ur5 step with
   diagnostics compiled vs Python vs Pinocchio vs pink (daqp), interleaved step by step and in
   blocks of 50 steps (warm caches, as in a control loop), with its flop count and rate, the
   compiled ``simulate`` of the paper arm (10,001 steps), and the first call of a fresh
   process with a cold and a warm numba cache. ``--only 4,5,6`` runs just those sections.
Ratios are ours / peer (< 1 means we are faster). Times are medians over the steps.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from anywhere
sys.path.insert(0, str(Path(__file__).resolve().parent))

from compiled_control import section_cache, section_compiled_simulate, section_compiled_step

SOLVE_TOLERANCE = 1e-9
DAMPING = 1e-6
DT = 0.01
CONFIG_LIMIT_GAIN = 0.5  # pink's default ConfigurationLimit gain
VELOCITY_LIMIT = 0.4  # [rad/s] all joints: low enough that the circle saturates some joints


def median_us(fn: Callable[[int], Any], count: int, repeats: int = 3) -> float:
    """Median over ``repeats`` passes of the per-call time [µs] of ``fn(i)``, i < count."""
    per_call = []
    for _ in range(repeats):
        times = np.empty(count)
        for i in range(count):
            start = time.perf_counter()
            fn(i)
            times[i] = time.perf_counter() - start
        per_call.append(np.median(times))
    return float(np.median(per_call) * 1e6)


def ur5_setup() -> tuple[Any, Any, Any, Any]:
    """ur5 model, pink Configuration at a non-singular start, frame task on tool0, limits."""
    import example_robot_data as erd
    import pinocchio as pin
    from pink import Configuration
    from pink.limits import ConfigurationLimit, VelocityLimit
    from pink.tasks import FrameTask

    robot = erd.load("ur5")
    model = robot.model
    q0 = np.array([0.3, -1.2, 1.5, -1.9, -1.5, 0.4])
    configuration = Configuration(model, model.createData(), q0)
    task = FrameTask("tool0", position_cost=1.0, orientation_cost=1.0, gain=1.0)
    task.set_target(configuration.get_transform_frame_to_world("tool0"))
    limits = [
        ConfigurationLimit(model, CONFIG_LIMIT_GAIN),
        VelocityLimit(model, np.full(model.nv, VELOCITY_LIMIT)),
    ]
    return model, configuration, task, (limits, pin)


def target_at(start: Any, t: float, pin: Any) -> Any:
    """Target pose: a 10 cm circle in the base x-y plane with a slow roll, period 2 s."""
    offset = np.array([0.1 * (np.cos(np.pi * t) - 1.0), 0.1 * np.sin(np.pi * t), 0.0])
    rotation = pin.utils.rpyToMatrix(0.2 * np.sin(np.pi * t), 0.0, 0.0)
    return pin.SE3(start.rotation @ rotation, start.translation + offset)


def pink_equivalent_bounds(model: Any, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """pink's ConfigurationLimit + VelocityLimit box, in joint velocity [rad/s]."""
    gain_over_dt = CONFIG_LIMIT_GAIN / DT
    vmax = np.full(model.nv, VELOCITY_LIMIT)
    lb = np.maximum(-vmax, gain_over_dt * (model.lowerPositionLimit - q))
    ub = np.minimum(vmax, gain_over_dt * (model.upperPositionLimit - q))
    return lb, ub


def record_closed_loop(steps: int) -> dict[str, Any]:
    """Run pink (daqp) in closed loop and record every step's (q, J, v, lb, ub)."""
    from pink import solve_ik

    model, configuration, task, (limits, pin) = ur5_setup()
    start = configuration.get_transform_frame_to_world("tool0").copy()
    record: dict[str, list[np.ndarray]] = {"q": [], "J": [], "v": [], "lb": [], "ub": []}
    for k in range(steps):
        task.set_target(target_at(start, k * DT, pin))
        q = configuration.q.copy()
        J = task.compute_jacobian(configuration)
        v = -task.gain * task.compute_error(configuration) / DT
        lb, ub = pink_equivalent_bounds(model, q)
        for key, value in zip(record, (q, J, v, lb, ub), strict=True):
            record[key].append(value)
        qdot = solve_ik(configuration, [task], DT, "daqp", damping=DAMPING, limits=limits)
        configuration.update(pin.integrate(model, q, qdot * DT))
    return {key: np.array(value) for key, value in record.items()}


def section_solver_timing(record: dict[str, Any]) -> None:
    import qpsolvers

    from cgactl.baselines.qp import QPDifferentialIK

    J, v, lb, ub = record["J"], record["v"], record["lb"], record["ub"]
    count, n = J.shape[0], J.shape[2]
    P = np.einsum("kmi,kmj->kij", J, J) + DAMPING * np.eye(n)
    p = -np.einsum("kmi,km->ki", J, v)

    exact = np.array(
        [
            QPDifferentialIK(n, solver="daqp").solve_bounded(J[i], v[i], lb[i], ub[i])
            for i in range(count)
        ]
    )
    n_active = np.sum(np.isclose(exact, lb, atol=1e-12) | np.isclose(exact, ub, atol=1e-12), 1)
    print(
        f"\n[1] QP solve per call, n = {n}, {count} consecutive ur5 steps "
        f"({np.mean(n_active > 0):.0%} of them with an active bound)"
    )

    ours = QPDifferentialIK(n, solver="osqp", regularization=DAMPING)
    t_ours = median_us(lambda i: ours.solve_bounded(J[i], v[i], lb[i], ub[i]), count)
    ours_daqp = QPDifferentialIK(n, solver="daqp", regularization=DAMPING)
    t_ours_daqp = median_us(lambda i: ours_daqp.solve_bounded(J[i], v[i], lb[i], ub[i]), count)
    osqp_options = {"eps_abs": SOLVE_TOLERANCE, "eps_rel": SOLVE_TOLERANCE, "polishing": False}

    def rebuilt_osqp(i: int) -> Any:
        return qpsolvers.solve_qp(P[i], p[i], lb=lb[i], ub=ub[i], solver="osqp", **osqp_options)

    def raw_daqp(i: int) -> Any:
        return qpsolvers.solve_qp(P[i], p[i], lb=lb[i], ub=ub[i], solver="daqp")

    t_rebuilt = median_us(rebuilt_osqp, count)
    t_daqp = median_us(raw_daqp, count)
    rebuilt_error = max(np.max(np.abs(rebuilt_osqp(i) - exact[i])) for i in range(count))
    print(f"  baselines.qp osqp (setup once, update, warm start) : {t_ours:8.1f} µs/call")
    print(
        f"  qpsolvers.solve_qp osqp (rebuilt each call)        : {t_rebuilt:8.1f} µs/call"
        f"   ratio ours/rebuilt = {t_ours / t_rebuilt:.2f}x   (max |Δq̇| {rebuilt_error:.1e})"
    )
    print(
        f"  qpsolvers.solve_qp daqp (P, q built outside)       : {t_daqp:8.1f} µs/call"
        f"   ratio ours-osqp/daqp = {t_ours / t_daqp:.2f}x"
    )
    print(f"  baselines.qp daqp (incl. building P, checks)       : {t_ours_daqp:8.1f} µs/call")

    print("  OSQP tolerance (eps_abs = eps_rel) vs daqp exact, max |q̇ − q̇*| [rad/s] over steps:")
    print("      eps    refine   max error   mean iter   µs/call")
    for eps in (1e-3, 1e-5, 1e-7, 1e-9, 1e-11):
        for refine in (False, True):
            solver = QPDifferentialIK(
                n, eps_abs=eps, eps_rel=eps, refine=refine, regularization=DAMPING
            )
            errors, iterations = [], []
            for i in range(count):
                errors.append(
                    np.max(np.abs(solver.solve_bounded(J[i], v[i], lb[i], ub[i]) - exact[i]))
                )
                iterations.append(solver.last_iterations)
            timing = QPDifferentialIK(
                n, eps_abs=eps, eps_rel=eps, refine=refine, regularization=DAMPING
            )
            t = median_us(lambda i, s=timing: s.solve_bounded(J[i], v[i], lb[i], ub[i]), count, 1)
            print(
                f"    {eps:7.0e}  {refine!s:6}   {max(errors):9.2e}   {np.mean(iterations):9.1f}"
                f"   {t:7.1f}"
            )


def interleaved_median_us(steppers: dict[str, Callable[[int], float]], steps: int) -> dict:
    """Median [µs] of each closed loop's timed step, the loops advanced in turn every step.

    Alternating the methods step by step exposes them to the same machine load (the box is
    shared), so their ratio is steadier than back-to-back runs.
    """
    times = {name: np.empty(steps) for name in steppers}
    for k in range(steps):
        for name, step in steppers.items():
            times[name][k] = step(k)
    return {name: float(np.median(t) * 1e6) for name, t in times.items()}


def pink_stepper(
    solver: str, check: Callable[[Any, Any, np.ndarray], None] | None = None, ours: Any = None
) -> Callable[[int], float]:
    """One closed loop on ur5: times Configuration.update + pink solve_ik (or ``ours``)."""
    from pink import solve_ik

    model, configuration, task, (limits, pin) = ur5_setup()
    start = configuration.get_transform_frame_to_world("tool0").copy()
    kwargs = {"eps_abs": SOLVE_TOLERANCE, "eps_rel": SOLVE_TOLERANCE} if solver == "osqp" else {}

    def step(k: int) -> float:
        task.set_target(target_at(start, k * DT, pin))
        q = configuration.q.copy()
        tic = time.perf_counter()
        configuration.update(q)
        if ours is None:
            qdot = solve_ik(
                configuration, [task], DT, solver, damping=DAMPING, limits=limits, **kwargs
            )
        else:
            J = task.compute_jacobian(configuration)
            v = -task.gain * task.compute_error(configuration) / DT
            lb, ub = pink_equivalent_bounds(model, q)
            qdot = ours.solve_bounded(J, v, lb, ub)
        elapsed = time.perf_counter() - tic
        if check is not None:
            check(configuration, task, qdot)
        configuration.update(pin.integrate(model, q, qdot * DT))
        return elapsed

    return step


def section_vs_pink(steps: int) -> None:
    from pink import solve_ik

    from cgactl.baselines.qp import QPDifferentialIK

    print(
        f"\n[2] baselines.qp vs pink solve_ik: ur5 tool0 frame task, {steps} closed-loop steps,"
        f" dt = {DT} s, same Configuration kinematics, cost and bounds"
    )
    model, _, _, (limits, _) = ur5_setup()
    for solver in ("osqp", "daqp"):
        worst: list[float] = []

        def check(configuration: Any, task: Any, qdot: np.ndarray, worst: list = worst) -> None:
            exact = solve_ik(configuration, [task], DT, "daqp", damping=DAMPING, limits=limits)
            worst.append(float(np.max(np.abs(qdot - exact))))

        ik = QPDifferentialIK(model.nv, solver=solver, regularization=DAMPING)
        t = interleaved_median_us(
            {"pink": pink_stepper(solver), "ours": pink_stepper(solver, check, ik)}, steps
        )
        print(
            f"  {solver:5}: ours {t['ours']:7.1f} µs/step   pink {t['pink']:7.1f} µs/step"
            f"   ratio ours/pink = {t['ours'] / t['pink']:.2f}x   (goal ≤ 1.0x)"
            f"   max |q̇ − pink-daqp q̇| = {max(worst):.1e} rad/s"
        )


def controller_stepper(
    controller: Any, reference: Any, q0: np.ndarray, diagnostics: bool = True
) -> Callable[[int], float]:
    """One zero-order-hold closed loop; times ``controller.step`` (kinematics + law + solve +
    diagnostics) or, with ``diagnostics=False``, ``controller.velocity`` (q̇ only, as RK4 does).
    """
    state = {"q": q0.copy()}

    def step(k: int) -> float:
        sample = reference.sample(k * DT)
        tic = time.perf_counter()
        if diagnostics:
            qdot = controller.step(k * DT, state["q"], sample).qdot
        else:
            qdot = controller.velocity(state["q"], sample)[0]
        elapsed = time.perf_counter() - tic
        state["q"] = state["q"] + DT * qdot
        return elapsed

    return step


def section_controllers(steps: int) -> None:
    print(
        f"\n[3] controllers on the ur5 arm chain, one law, {steps} closed-loop steps, dt = {DT} s"
    )
    try:
        from cgactl import robots
        from cgactl.baselines.qp import QPController
        from cgactl.control import CircleReference, TaskLaw, TrackingController

        entry = robots.load("ur5")
        spec = entry.chain("arm")
        providers = {"cga": entry.cga_chain("arm"), "pinocchio": entry.pinocchio_kinematics("arm")}
    except (ImportError, AttributeError) as exc:
        print(f"  skipped: {type(exc).__name__}: {exc}")
        return
    q0 = np.array(spec.q_nominal, dtype=np.float64)
    kin = providers["pinocchio"].kinematics(q0)
    reference = CircleReference(
        centre=kin.position - np.array([0.05, 0.0, 0.0]),
        radius=0.05,
        omega=np.pi,
        plane="xy",
        direction=kin.direction,
    )
    law = TaskLaw(k1=5.0, k2=5.0)
    t = interleaved_median_us(
        {
            name: controller_stepper(TrackingController(p, law, name=name), reference, q0)
            for name, p in providers.items()
        },
        steps,
    )
    print(
        f"  TrackingController  cga {t['cga']:7.1f} µs/step   pinocchio {t['pinocchio']:7.1f}"
        f" µs/step   ratio cga/pinocchio = {t['cga'] / t['pinocchio']:.2f}x   (goal ≤ 1.0x)"
    )
    vlim = np.minimum(spec.velocity_limit, VELOCITY_LIMIT)
    print("  (step = ControlOutput with σ_min, condition, h; velocity = q̇ only; pink: q̇ only)")
    for solver in ("osqp", "daqp"):
        steppers = {"pink": pink_stepper(solver)}
        for name, provider in providers.items():
            for diagnostics in (True, False):
                controller = QPController(
                    provider,
                    law,
                    spec.lower,
                    spec.upper,
                    vlim,
                    DT,
                    solver=solver,
                    regularization=DAMPING,
                )
                steppers[f"{name}/{diagnostics}"] = controller_stepper(
                    controller, reference, q0, diagnostics
                )
        t = interleaved_median_us(steppers, steps)
        for name in providers:
            full, bare = t[f"{name}/True"], t[f"{name}/False"]
            print(
                f"  QPController {solver:4} over {name:9}: step {full:6.1f}, velocity "
                f"{bare:6.1f} µs   pink {t['pink']:6.1f} µs   ratio qp/pink = "
                f"{full / t['pink']:.2f}x (step), {bare / t['pink']:.2f}x (velocity)"
                "   (goal ≤ 1.0x)"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=400, help="closed-loop steps per method")
    parser.add_argument("--only", default="1,2,3,4,5,6", help="comma-separated sections")
    args = parser.parse_args()
    only = {int(s) for s in args.only.split(",")}
    if 1 in only:
        section_solver_timing(record_closed_loop(args.steps))
    if 2 in only:
        section_vs_pink(args.steps)
    if 3 in only:
        section_controllers(args.steps)
    if 4 in only:
        section_compiled_step(args.steps, interleaved_median_us, pink_stepper, DT)
    if 5 in only:
        section_compiled_simulate()
    if 6 in only:
        section_cache()


if __name__ == "__main__":
    main()
