"""Fixed-period kinematic closed-loop simulation of a :class:`TrackingController`."""

from __future__ import annotations

import importlib
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.control.compiled.integrate import loop_for
from cgactl.control.compiled.layout import FAILURES, OK
from cgactl.control.compiled.run import compiled_run
from cgactl.control.controller import Controller, ControlOutput
from cgactl.control.references import Reference, ReferenceSample
from cgactl.control.task_errors import orientation_angle
from cgactl.errors import CgaError, InvalidInputError, SimulationError, UnknownNameError
from cgactl.validation import bounds, ordered_bounds, real_array

FloatArray = NDArray[np.float64]
INTEGRATORS = ("zoh", "rk4")
FAIL_REPLAY = -1  # the replay of a failed compiled step stops after that step


@dataclass(frozen=True)
class SimulationResult:
    """Every recorded sample of a run (index k = 0..N, t_k = k·dt, the last at ``duration``).

    Arrays have a leading ``(N+1,)`` axis. Positions in the chain base frame [length unit],
    angles [rad], velocities [rad/s], times [s]. ``limit_margin`` is
    ``min(q − lower, upper − q)`` per joint (negative = violated) or None without limits.
    A task-list controller also gives ``residuals`` (task name → ``(N+1, dim)`` in the task's
    units) and ``nullspace_dim`` ``(N+1,)`` (dof − rank of the task rows). ``path`` says which
    loop ran: ``"compiled"`` (:mod:`cgactl.control.compiled`; ``compute_time`` is then the
    loop's wall time shared equally by the steps), ``"compiled-step"`` (a Python loop around
    one compiled call per step and what numba cannot call: a provider's ``kinematics_feed``
    fill, e.g. Pinocchio (:mod:`cgactl.control.compiled.task_feed`; ``compute_time`` is each step's
    wall time), or a QP solver (a controller's own ``compiled_run`` loop; ``compute_time``
    shared equally)) or ``"python"`` (the Python objects), and ``path_reason`` why
    the Python loop ran (empty when a compiled path did).
    """

    controller: str
    integrator: str
    dt: float
    joint_names: tuple[str, ...]
    t: FloatArray
    q: FloatArray
    qdot: FloatArray
    pose: FloatArray
    position: FloatArray
    direction: FloatArray
    ref_position: FloatArray
    ref_velocity: FloatArray
    ref_direction: FloatArray
    e_p: FloatArray
    e_o: FloatArray
    V_p: FloatArray
    V_o: FloatArray
    alpha: FloatArray
    h: FloatArray
    manipulability: FloatArray
    sigma_min: FloatArray
    condition: FloatArray
    compute_time: FloatArray
    path: str = "python"
    path_reason: str = ""
    limit_margin: FloatArray | None = None
    lower: FloatArray | None = None
    upper: FloatArray | None = None
    residuals: Mapping[str, FloatArray] = field(default_factory=dict)
    nullspace_dim: FloatArray | None = None

    @property
    def position_error(self) -> FloatArray:
        """``(N+1,)`` |x'_p − x_ref| [length unit]."""
        return np.asarray(np.linalg.norm(self.e_p, axis=1), dtype=np.float64)

    @property
    def orientation_angle(self) -> FloatArray:
        """``(N+1,)`` angle between tool and reference directions [rad]."""
        return orientation_angle(self.direction, self.ref_direction)

    def to_dataframe(self) -> Any:
        """A ``pandas.DataFrame``, one row per sample; pandas is imported here (study side)."""
        pd = importlib.import_module("pandas")  # lazily: cgactl needs only numpy

        cols: dict[str, Any] = {"t": self.t}
        for j, name in enumerate(self.joint_names):
            cols[f"q[{name}]"] = self.q[:, j]
            cols[f"qdot[{name}]"] = self.qdot[:, j]
        for i, axis in enumerate("xyz"):
            cols[f"x_{axis}"] = self.position[:, i]
            cols[f"ref_x_{axis}"] = self.ref_position[:, i]
            cols[f"n_{axis}"] = self.direction[:, i]
            cols[f"ref_n_{axis}"] = self.ref_direction[:, i]
        cols["position_error"] = self.position_error
        cols["orientation_angle"] = self.orientation_angle
        for name in (
            "V_p", "V_o", "alpha", "h", "manipulability", "sigma_min", "condition",
            "compute_time",
        ):  # fmt: skip
            cols[name] = getattr(self, name)
        if self.limit_margin is not None:
            cols["min_limit_margin"] = self.limit_margin.min(axis=1)
        return pd.DataFrame(cols)


def simulate(
    controller: Controller,
    reference: Reference,
    q0: ArrayLike,
    *,
    dt: float = 1e-3,
    duration: float,
    integrator: str = "zoh",
    lower: ArrayLike | None = None,
    upper: ArrayLike | None = None,
) -> SimulationResult:
    """Run the kinematic closed loop q̇ = law(q, ref(t)) at the fixed period dt [s].

    Conventions:
        - Samples k = 0..N with ``N = round(duration/dt)`` and ``t_k = k·dt``; sample k records
          the state q_k, the reference at t_k and the command computed from them.
        - ``"zoh"`` (zero-order hold, what a digital controller does): q̇_k is computed once
          from (t_k, q_k, ref(t_k)) — the feed-forward ẋ_ref(t_k) enters inside the law — and
          held for the period: ``q_{k+1} = q_k + dt·q̇_k``.
        - ``"rk4"``: classical Runge–Kutta on the continuous-time law, with the reference
          sampled at t_k, t_k + dt/2 and t_k + dt; ``compute_time`` sums its four evaluations.
        - Joint limits (``lower``/``upper`` [rad], scalars or ``(dof,)``) are only recorded as
          margins; the kinematic loop does not enforce them.
        - The loop runs compiled when the controller and the reference have compiled forms
          (:mod:`cgactl.control.compiled`; over a provider with a ``kinematics_feed`` hook,
          the step runs compiled in a Python loop) unless ``use_path("python")`` or
          ``CGACTL_PATH=python`` asks for the Python loop; ``result.path`` says which ran. A
          failing compiled step is replayed in Python, so both paths raise the same errors.

    Raises:
        SimulationError: the reference or the state became NaN/inf (or the law failed) at
            a step; the error names the step, its time and the reason.
    """
    if integrator not in INTEGRATORS:
        raise UnknownNameError("integrator", integrator, list(INTEGRATORS))
    if not (dt > 0 and np.isfinite(dt) and duration >= 0 and np.isfinite(duration)):
        raise InvalidInputError(f"need dt > 0 and duration >= 0 (finite), got {dt}, {duration}")
    dof = controller.dof
    q = np.array(real_array(q0, "q0", (dof,), expected=f"({dof},)", finite=False))
    lo = None if lower is None else bounds(lower, "lower", dof)
    hi = None if upper is None else bounds(upper, "upper", dof)
    if lo is not None and hi is not None:
        ordered_bounds(lo, hi)
    n = round(duration / dt) + 1
    rec: dict[str, FloatArray] = {}
    residuals: dict[str, FloatArray] = {}

    def record(k: int, out: ControlOutput, ref: ReferenceSample, qk: FloatArray) -> None:
        if not rec:
            shapes = {
                "q": (dof,), "qdot": (dof,), "pose": (4, 4), "position": (3,),
                "direction": (3,), "ref_position": (3,), "ref_velocity": (3,),
                "ref_direction": (3,), "e_p": (3,), "e_o": out.e_o.shape,
            }  # fmt: skip
            for key, shape in shapes.items():
                rec[key] = np.empty((n, *shape))
            for key in ("V_p", "V_o", "alpha", "h", "manipulability", "sigma_min",
                        "condition", "compute_time"):  # fmt: skip
                rec[key] = np.empty(n)
            residuals.update({name: np.empty((n, *v.shape)) for name, v in out.residuals.items()})
            if out.nullspace_dim >= 0:
                rec["nullspace_dim"] = np.empty(n)
        rec["q"][k], rec["qdot"][k], rec["pose"][k] = qk, out.qdot, out.pose
        rec["position"][k], rec["direction"][k] = out.position, out.direction
        rec["ref_position"][k], rec["ref_velocity"][k] = ref.position, ref.velocity
        rec["ref_direction"][k], rec["e_p"][k], rec["e_o"][k] = ref.direction, out.e_p, out.e_o
        for key in ("V_p", "V_o", "alpha", "h", "manipulability", "sigma_min", "condition",
                    "compute_time"):  # fmt: skip
            rec[key][k] = getattr(out, key)
        for key, value in out.residuals.items():
            residuals[key][k] = value
        if out.nullspace_dim >= 0:
            rec["nullspace_dim"][k] = out.nullspace_dim

    def evaluate(k: int, t: float, qk: FloatArray) -> tuple[ControlOutput, ReferenceSample]:
        try:
            ref = reference.sample(t)
            return controller.step(t, qk, ref), ref
        except (CgaError, np.linalg.LinAlgError) as exc:
            raise SimulationError(k, t, str(exc)) from exc

    def rate(k: int, t: float, qk: FloatArray) -> FloatArray:
        try:
            qdot = controller.velocity(controller.check_q(qk), reference.sample(t))[0]
        except (CgaError, np.linalg.LinAlgError) as exc:
            raise SimulationError(k, t, f"inside the RK4 stage at t = {t:.6g} s: {exc}") from exc
        if not np.isfinite(qdot).all():
            raise SimulationError(k, t, f"q̇ is NaN/inf inside the RK4 stage at t = {t:.6g} s")
        return qdot

    def step(_: Any, t: float, qk: FloatArray, qdot: FloatArray, k: int, sample: bool) -> int:
        """The Python objects' step for the loop of :mod:`.compiled.integrate` (it raises)."""
        qk = qk.copy()  # the loop overwrites its state in place
        if sample:
            out, ref = evaluate(k, t, qk)
            record(k, out, ref, qk)
            qdot[:] = out.qdot
            return OK
        start = time.perf_counter()
        qdot[:] = rate(k, t, qk)
        rec["compute_time"][k] += time.perf_counter() - start
        return OK

    path = "python"
    compiled = compiled_run(controller, reference, q, dt, n, integrator)
    reason = compiled if isinstance(compiled, str) else ""
    if not isinstance(compiled, str):
        path = compiled.path
        if compiled.code != OK:  # the Python step raises the specific error
            k = compiled.step

            def stop(_: Any, t: float, qk: FloatArray, qdot: FloatArray, i: int, s: bool) -> int:
                return FAIL_REPLAY if s and i > k else step(_, t, qk, qdot, i, s)

            loop_for(stop)(None, compiled.arrays["q"][k], dt, k, min(k + 2, n), integrator == "rk4")
            raise SimulationError(k, k * dt, f"the compiled step failed: {FAILURES[compiled.code]}")
        rec.update(compiled.arrays)
        residuals.update(compiled.residuals)
    else:
        loop_for(step)(None, q, dt, 0, n, integrator == "rk4")

    margin = None
    if lo is not None or hi is not None:
        qs = rec["q"]
        below = qs - lo if lo is not None else np.full_like(qs, np.inf)
        above = hi - qs if hi is not None else np.full_like(qs, np.inf)
        margin = np.minimum(below, above)
    names = tuple(getattr(controller.kinematics, "joint_names", [f"q{i}" for i in range(dof)]))
    return SimulationResult(
        controller=controller.name,
        integrator=integrator,
        dt=float(dt),
        joint_names=names,
        t=np.arange(n, dtype=np.float64) * float(dt),
        lower=lo,
        upper=hi,
        limit_margin=margin,
        residuals=residuals,
        path=path,
        path_reason=reason,
        **rec,
    )
