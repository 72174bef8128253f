"""Step-time ratios of task lists, all measured in this one run.

    python benchmarks/bench_tasks.py [--steps 2000] [--sections 1234567]

1. The paper's pair on the ur5: today's ``TrackingController(chain, TaskLaw(error_path="cga"))``
   step vs a ``TaskController`` over the same two tasks as objects (``TaskLaw.tasks()``, which
   computes the same q̇ bit for bit), on the Python path (goal: the task list ≤ 1.1× the
   TaskLaw step) and as the public (compiled) steps.
2. Primitive task lists, the CGA path (residuals in the algebra, ``entity_jacobian``) vs the
   Euclidean twins on Pinocchio, and the task-list QP (OSQP cascade) vs the paper pair's
   QPController: the pen on a table (3 levels) and the keep-out obstacle (an inequality).
3. ``SerialChain.entity_jacobian`` of the tool point and line vs one ``kinematics`` call.
4. The compiled steps (``cgactl.control.compiled``): the paper's pair as a compiled task list
   (``CompiledTaskStep``) vs the compiled ``TaskLaw`` step (the same engine over
   ``law.tasks()``), and the shipped
   task-list studies' cga lists compiled vs their Python ``TaskController.step``.
5. The task-list QP (``TaskQPController``, OSQP cascade) of the shipped qp cases, over
   cgactl's chain and (``ur5_keep_out/qp_pinocchio``) over Pinocchio: its fast step (compiled
   tasks, or Pinocchio's fill with the compiled twins, and level QPs,
   :mod:`baselines.qp_task_fast`) vs its Python step vs pink's ``solve_ik`` (OSQP) on the ur5
   frame task of ``bench_control.py``.
6. The shipped task-list studies' ``pinocchio`` lists (a ``TaskController`` over
   ``PinocchioKinematics``, the Euclidean twins) and the task QP over Pinocchio
   (``ur5_keep_out/qp_pinocchio``): whole closed-loop runs on the compiled-step path (a Python
   loop around Pinocchio's fill with the compiled twins and the compiled solve calls, OSQP's
   for the QP) vs the Python loop, wall time per step, the runs alternated.
7. The public ``TaskController.step`` on the ur5 with a point on a plane, an axis through a
   point and a posture (the compiled step and its ``ControlOutput``) vs its Python path vs
   pink's ``solve_ik`` step with daqp on the ur5 frame task of ``bench_control.py``.

Ratios are measured with the methods interleaved step by step (the machine is shared, so the
same load hits each); times are medians in µs.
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

DT = 1e-3


def interleaved(calls: dict[str, Callable[[int], Any]], steps: int) -> dict[str, float]:
    """Median [µs] of each call, the calls made in turn at every step."""
    times = {name: np.empty(steps) for name in calls}
    for k in range(steps):
        for name, call in calls.items():
            tic = time.perf_counter()
            call(k)
            times[name][k] = time.perf_counter() - tic
    return {name: float(np.median(t) * 1e6) for name, t in times.items()}


def closed_loop(controller: Any, reference: Any, q0: np.ndarray) -> Callable[[int], Any]:
    """A zero-order-hold loop whose every call is one ``controller.step``."""
    state = {"q": q0.copy()}

    def call(k: int) -> None:
        out = controller.step(k * DT, state["q"], reference.sample(k * DT))
        state["q"] = state["q"] + DT * out.qdot

    return call


def section_pair(steps: int) -> None:
    from cgactl import robots
    from cgactl.control import CircleReference, TaskLaw, TrackingController
    from cgactl.control.tasks import TaskController, TaskStack

    entry = robots.load("ur5")
    chain, q0 = entry.cga_chain("arm"), np.array(entry.chain("arm").q_nominal)
    kin = chain.kinematics(q0)
    reference = CircleReference(centre=kin.position - [0.05, 0.0, 0.0], radius=0.05,
                                omega=np.pi, plane="xy", direction=kin.direction)  # fmt: skip
    law = TaskLaw(k1=5.0, k2=5.0, error_path="cga")
    stack = TaskStack(law.tasks(), pinv=law.pinv_solver, exact_null=False)
    t = interleaved(
        {"law": python_loop(TrackingController(chain, law), reference, q0),
         "list": python_loop(TaskController(chain, stack), reference, q0),
         "public law": closed_loop(TrackingController(chain, law), reference, q0),
         "public list": closed_loop(TaskController(chain, stack), reference, q0)}, steps,
    )  # fmt: skip
    print(f"\n[1] the paper's pair on the ur5 (cga), {steps} interleaved closed-loop steps")
    print(
        f"  Python paths: TaskLaw step {t['law']:7.1f} µs   task list (same 2 tasks) "
        f"{t['list']:7.1f} µs   ratio list/law = {t['list'] / t['law']:.3f}x   (goal ≤ 1.1x)"
    )
    print(f"  public steps (compiled): TaskLaw {t['public law']:6.1f} µs   task list "
          f"{t['public list']:6.1f} µs   ratio list/law = "
          f"{t['public list'] / t['public law']:.3f}x")  # fmt: skip


def _study_parts(file: str, case: str) -> tuple[Any, Any, np.ndarray]:
    """The controller, the reference (in the chain's base frame) and q0 of a study case."""
    from cgactl import robots
    from cgactl.control import in_base_frame
    from cgactl.studies import STUDIES_DIR
    from cgactl.studies.methods import METHODS, MethodContext, make_controller
    from cgactl.studies.spec import expand_cases, load_study
    from cgactl.studies.task_world import task_stack
    from cgactl.studies.world import build_reference, chain_limits, initial_configuration

    study = load_study(STUDIES_DIR / file)
    spec_case = next(c for c in expand_cases(study) if c.name == case)
    entry = robots.load(study.robot)
    chain = next(iter(entry.chains))
    q0 = initial_configuration(study, entry, [chain])
    reference = in_base_frame(build_reference(study, entry, chain, q0),
                              entry.chain(chain).base_in_world)  # fmt: skip
    context = MethodContext(entry, chain, *chain_limits(study, entry, chain), study.dt)
    method = spec_case.method
    if study.uses_tasks:
        stack, _ = task_stack(study, method, entry, chain, q0[chain])
        controller = METHODS.get(method.kind).build_tasks(method, context, stack)  # type: ignore[misc]
    else:
        controller = make_controller(method, context)
    return controller, reference, q0[chain]


def _study_stepper(file: str, case: str) -> tuple[Callable[[int], Any], str]:
    controller, reference, q0 = _study_parts(file, case)
    return closed_loop(controller, reference, q0), type(controller).__name__


def section_primitives(steps: int) -> None:
    print(f"\n[2] primitive task lists, {steps} interleaved closed-loop steps (shipped studies)")
    for file, cases in (
        ("ur5_pen_on_plane.toml", ("cga", "pinocchio", "qp")),
        ("ur5_keep_out.toml", ("cga", "pinocchio", "qp")),
        ("ur5_circle.toml", ("cga", "qp")),
    ):
        steppers = {case: _study_stepper(file, case) for case in cases}
        t = interleaved({case: call for case, (call, _) in steppers.items()}, steps)
        cells = "   ".join(f"{c} ({steppers[c][1]}) {t[c]:6.1f}" for c in cases)
        ratio = f"cga/pinocchio = {t['cga'] / t['pinocchio']:.2f}x" if "pinocchio" in t else ""
        print(f"  {file:24} {cells} µs   {ratio}")


def section_entity_jacobian(steps: int) -> None:
    from cgactl import robots
    from cgactl.conformal import up_coefficients
    from cgactl.entities.line import plucker_to_blades

    chain = robots.load("ur5").cga_chain("arm")
    q = np.array(robots.load("ur5").chain("arm").q_nominal)
    point, line = up_coefficients(chain.ee_point), np.asarray(plucker_to_blades(chain.ee_line))
    t = interleaved(
        {"kinematics": lambda k: chain.kinematics(q),
         "point": lambda k: chain.carry_and_jacobian(point, q),
         "line": lambda k: chain.carry_and_jacobian(line, q)}, steps,
    )  # fmt: skip
    print(f"\n[3] ur5: chain.kinematics {t['kinematics']:.1f} µs   carry_and_jacobian tool point "
          f"{t['point']:.1f} µs ({t['point'] / t['kinematics']:.2f}x), tool line {t['line']:.1f} "
          f"µs ({t['line'] / t['kinematics']:.2f}x)")  # fmt: skip


def compiled_loop(
    step: Any, reference: Any, q0: np.ndarray, task_list: bool, steps: int
) -> Callable[[int], Any]:
    """A zero-order-hold loop whose every call is one compiled step with diagnostics (the
    reference samples are loaded before the timing: the compiled loop samples in numba)."""
    state = {"q": q0.copy()}
    buffers = [step.load_reference(reference.sample(k * DT)).copy() for k in range(steps)]

    def call(k: int) -> None:
        if task_list:
            step(k * DT, state["q"], buffers[k])
        else:
            step(state["q"], buffers[k])
        state["q"] = state["q"] + DT * step.qdot

    return call


def section_compiled(steps: int) -> None:
    from cgactl import robots
    from cgactl.control import CircleReference, TaskLaw, TrackingController
    from cgactl.control.compiled import CompiledTaskStep
    from cgactl.control.tasks import TaskController, TaskStack

    entry = robots.load("ur5")
    chain, q0 = entry.cga_chain("arm"), np.array(entry.chain("arm").q_nominal)
    kin = chain.kinematics(q0)
    reference = CircleReference(centre=kin.position - [0.05, 0.0, 0.0], radius=0.05,
                                omega=np.pi, plane="xy", direction=kin.direction)  # fmt: skip
    law = TaskLaw(k1=5.0, k2=5.0, error_path="cga")
    stack = TaskStack(law.tasks(), pinv=law.pinv_solver, exact_null=False)
    law_step = CompiledTaskStep(TrackingController(chain, law))  # over law.tasks()
    list_step = CompiledTaskStep(TaskController(chain, stack))
    t = interleaved(
        {"law": compiled_loop(law_step, reference, q0, True, steps),
         "list": compiled_loop(list_step, reference, q0, True, steps)}, steps,
    )  # fmt: skip
    print(f"\n[4] compiled steps with diagnostics, {steps} interleaved closed-loop steps (the "
          "studies' lists: a quarter of them)")  # fmt: skip
    print(f"  ur5 paper pair: compiled TaskLaw step {t['law']:6.2f} µs   compiled task list "
          f"{t['list']:6.2f} µs   ratio list/law = {t['list'] / t['law']:.2f}x")  # fmt: skip
    for file in ("ur5_pen_on_plane.toml", "panda_look_at.toml", "panda_peg_approach.toml"):
        controller, ref, q_start = _study_parts(file, "cga")
        call = python_loop(controller, ref, q_start)
        n = max(steps // 4, 100)
        fast = compiled_loop(CompiledTaskStep(controller), ref, q_start, True, n)
        peer = compiled_loop(law_step, reference, q0, True, n)
        t = interleaved({"compiled": fast, "law": peer}, n)  # the Python step apart: it
        slow = interleaved({"python": call}, n)["python"]  # evicts the caches of the others
        print(f"  {file:24} compiled {t['compiled']:6.2f} µs   compiled TaskLaw step "
              f"{t['law']:.2f} µs: ratio {t['compiled'] / t['law']:.2f}x   Python step "
              f"{slow:7.1f} µs ({slow / t['compiled']:.0f}x the compiled one)")  # fmt: skip


def python_loop(controller: Any, reference: Any, q0: np.ndarray) -> Callable[[int], Any]:
    """:func:`closed_loop` with every step on the Python path."""
    from cgactl.control import use_path

    call = closed_loop(controller, reference, q0)

    def step(k: int) -> None:
        with use_path("python"):
            call(k)

    return step


#: the shipped task-list QP cases (study file, case)
TASK_QP_CASES = (("ur5_pen_on_plane.toml", "qp"), ("ur5_keep_out.toml", "qp"),
                 ("ur5_keep_out.toml", "qp_pinocchio"), ("panda_look_at.toml", "qp"),
                 ("panda_peg_approach.toml", "qp"), ("paper_arm_on_circle.toml", "qp"))  # fmt: skip


def section_task_qp(steps: int) -> None:
    from bench_control import pink_stepper

    print(f"\n[5] task-list QP steps (osqp), {steps} interleaved closed-loop steps; pink: "
          "solve_ik (osqp) on the ur5 tool0 frame task")  # fmt: skip
    for file, case in TASK_QP_CASES:
        fast, ref, q_start = _study_parts(file, case)
        slow, _, _ = _study_parts(file, case)
        if fast._fast is None:
            raise RuntimeError(f"{file} {case}: no fast path ({fast.fast_path_reason})")
        pink = pink_stepper("osqp")
        t = interleaved(
            {"fast": closed_loop(fast, ref, q_start), "python": python_loop(slow, ref, q_start),
             "pink": pink}, steps,
        )  # fmt: skip
        label = f"{file.removesuffix('.toml')}/{case}"
        print(f"  {label:31} fast {t['fast']:6.1f} µs   Python {t['python']:7.1f} µs   pink "
              f"{t['pink']:6.1f} µs   fast/Python = {t['fast'] / t['python']:.2f}x   "
              f"fast/pink = {t['fast'] / t['pink']:.2f}x")  # fmt: skip


TASK_STUDIES = ("panda_look_at.toml", "panda_peg_approach.toml", "paper_arm_on_circle.toml",
                "ur5_keep_out.toml", "ur5_pen_on_plane.toml")  # fmt: skip


def section_pinocchio_tasks(steps: int) -> None:
    from cgactl.control import simulate, use_path

    print(f"\n[6] the task studies' pinocchio lists, {steps}-step closed-loop runs (wall time "
          "per step, median of 3 alternated runs per path)")  # fmt: skip
    cases = [(file, "pinocchio") for file in TASK_STUDIES] + [("ur5_keep_out.toml", "qp_pinocchio")]
    for file, case in cases:
        controller, reference, q0 = _study_parts(file, case)

        def run(
            path: str, c: Any = controller, r: Any = reference, q: Any = q0,
            name: str = f"{file.removesuffix('.toml')}/{case}",
        ) -> float:  # fmt: skip
            with use_path(path):
                tic = time.perf_counter()
                result = simulate(c, r, q, dt=DT, duration=(steps - 1) * DT)
                wall = time.perf_counter() - tic
            if result.path != ("compiled-step" if path == "auto" else "python"):
                raise RuntimeError(f"{name}: ran {result.path} ({result.path_reason})")
            return wall / steps * 1e6

        run("auto")  # numba's cache loaded, Pinocchio warm
        times: dict[str, list[float]] = {"auto": [], "python": []}
        for _ in range(3):
            for path, values in times.items():
                values.append(run(path))
        fast, slow = float(np.median(times["auto"])), float(np.median(times["python"]))
        label = f"{file.removesuffix('.toml')}/{case}"
        print(f"  {label:31} compiled-step {fast:6.1f} µs/step   Python {slow:7.1f} µs/step   "
              f"ratio compiled/Python = {fast / slow:.3f}x")  # fmt: skip


def section_public_task_step(steps: int) -> None:
    """[7]: the public ``TaskController.step`` (point on a plane + axis through a point +
    posture on the ur5) vs its Python path vs pink's ``solve_ik`` step with daqp, each timing
    only its step (``bench_control``'s loops: dt 10 ms, the sample taken outside the timing)."""
    from bench_control import controller_stepper, interleaved_median_us, pink_stepper
    from compiled_control import BLOCK, blocked_median_us

    from cgactl import robots
    from cgactl.control import CircleReference, use_path
    from cgactl.control.tasks import (
        AxisThroughPoint,
        PointOnPlane,
        PostureTask,
        TaskController,
        TaskStack,
    )

    entry = robots.load("ur5")
    chain, q0 = entry.cga_chain("arm"), np.array(entry.chain("arm").q_nominal)
    kin = chain.kinematics(q0)
    x, n = kin.position, kin.direction
    stack = TaskStack([
        PointOnPlane(normal=[0.0, 0.0, 1.0], offset=float(x[2]), gain=5.0),
        AxisThroughPoint(x + 0.3 * n + np.array([0.05, 0.0, 0.0]), gain=2.0),
        PostureTask(q0, gain=0.5, priority=1),
    ])  # fmt: skip
    reference = CircleReference(centre=x - [0.05, 0.0, 0.0], radius=0.05, omega=np.pi,
                                plane="xy", direction=n)  # fmt: skip
    python = controller_stepper(TaskController(chain, stack), reference, q0)

    def python_step(k: int) -> float:
        with use_path("python"):
            return python(k)

    def loops() -> dict[str, Callable[[int], float]]:
        return {"public": controller_stepper(TaskController(chain, stack), reference, q0),
                "pink": pink_stepper("daqp")}  # fmt: skip

    t = interleaved_median_us({**loops(), "python": python_step}, steps)
    warm = blocked_median_us(loops(), steps)
    print(f"\n[7] TaskController.step on the ur5, point on a plane + axis through a point + "
          f"posture, {steps} closed-loop steps; pink: solve_ik (daqp) on the ur5 tool0 frame "
          "task")  # fmt: skip
    print(f"  interleaved: public step {t['public']:6.1f} µs   Python path {t['python']:7.1f} µs"
          f"   pink daqp {t['pink']:6.1f} µs   public/pink = {t['public'] / t['pink']:.3f}x "
          f"(goal ≤ 0.15x)   python/pink = {t['python'] / t['pink']:.3f}x")  # fmt: skip
    print(f"  in blocks of {BLOCK} steps (warm caches): public step {warm['public']:6.1f} µs   "
          f"pink daqp {warm['pink']:6.1f} µs   public/pink = {warm['public'] / warm['pink']:.3f}x"
          )  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="closed-loop steps per method")
    parser.add_argument("--sections", default="1234567", help="which sections to run, e.g. 4")
    args = parser.parse_args()
    if "1" in args.sections:
        section_pair(args.steps)
    if "2" in args.sections:
        section_primitives(max(args.steps // 4, 100))
    if "3" in args.sections:
        section_entity_jacobian(args.steps)
    if "4" in args.sections:
        section_compiled(args.steps)
    if "5" in args.sections:
        section_task_qp(max(args.steps // 4, 100))
    if "6" in args.sections:
        section_pinocchio_tasks(args.steps)
    if "7" in args.sections:
        section_public_task_step(max(args.steps // 4, 100))


if __name__ == "__main__":
    main()
