"""A kinematic tracking controller: a kinematics provider plus a :class:`TaskLaw`.

The CGA controller is ``TrackingController(serial_chain, law, name="cga")`` (kinematics by CGA
motors); the Pinocchio baseline is the same class over
``baselines.pinocchio_kinematics.PinocchioKinematics`` with ``name="pinocchio"``. Both use the
law's error path (numpy by default; ``TaskLaw(error_path="cga")`` evaluates eq. 29/38 with
Multivectors and is tested equal).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.chain.result import ChainKinematics
from cgactl.control.dls import manipulability
from cgactl.control.law import SolveInfo, TaskLaw
from cgactl.control.references import ReferenceSample
from cgactl.errors import NonFiniteError
from cgactl.validation import real_array

FloatArray = NDArray[np.float64]
#: Singular values below this share of the largest count as zero in ``nullspace_dim``.
RANK_RTOL = 1e-10


class KinematicsProvider(Protocol):
    """Anything with ``dof``, ``joint_names`` and ``kinematics(q) -> ChainKinematics``."""

    @property
    def dof(self) -> int: ...

    @property
    def joint_names(self) -> Sequence[str]: ...

    def kinematics(self, q: FloatArray) -> ChainKinematics: ...


class Controller(Protocol):
    """What :func:`cgactl.control.simulate` drives: :class:`TrackingController` or a baseline.

    ``velocity`` is the continuous-time law without diagnostics (used by RK4 stages);
    ``step`` adds the diagnostics and the compute time.
    """

    name: str

    @property
    def dof(self) -> int: ...

    @property
    def kinematics(self) -> KinematicsProvider: ...

    def check_q(self, q: ArrayLike) -> FloatArray: ...

    def velocity(
        self, q: FloatArray, ref: ReferenceSample
    ) -> tuple[FloatArray, ChainKinematics, SolveInfo]: ...

    def step(self, t: float, q: ArrayLike, ref: ReferenceSample) -> ControlOutput: ...


@dataclass(frozen=True)
class ControlOutput:
    """One controller step.

    Attributes:
        qdot: ``(dof,)`` joint velocity command [rad/s].
        pose: ``(4, 4)`` end-effector pose in the chain base frame; position ``(3,)``
            [length unit] and unit direction ``(3,)`` of the tool line.
        e_p: ``(3,)`` position error [length unit]; e_o: orientation error (3 or 6).
        V_p, V_o: Lyapunov values ½|e_p|², ½‖e_o‖².
        alpha: DLS damping used; h: its manipulability measure.
        manipulability: sqrt(det(J_x J_xᵀ)) [length³ for a 6-DOF arm].
        sigma_min, condition: smallest singular value and condition number of the
            independent task rows (condition is ``inf`` when sigma_min is 0).
        compute_time: wall time [s] of kinematics + law solve (time.perf_counter).
        info: the :class:`SolveInfo` (task, α, h) for callers that need the matrices.
        residuals: task name → residual of a task-list controller (empty for a TaskLaw).
        nullspace_dim: dof − rank of the independent task rows (-1 when not computed).
    """

    qdot: FloatArray
    pose: FloatArray
    position: FloatArray
    direction: FloatArray
    e_p: FloatArray
    e_o: FloatArray
    V_p: float
    V_o: float
    alpha: float
    h: float
    manipulability: float
    sigma_min: float
    condition: float
    compute_time: float
    info: SolveInfo
    residuals: Mapping[str, FloatArray] = field(default_factory=dict)
    nullspace_dim: int = -1


def check_kinematics(kin: ChainKinematics) -> None:
    """Raise NonFiniteError naming the field if the provider returned NaN/inf."""
    for name in ("position", "line", "J_x", "J_L"):
        value = getattr(kin, name)
        if not np.isfinite(value).all():
            index = int(np.flatnonzero(~np.isfinite(value.ravel()))[0])
            raise NonFiniteError(f"kinematics {name}", index, "the kinematics provider failed")


def control_output(
    t: float,
    qdot: FloatArray,
    kin: ChainKinematics,
    info: SolveInfo,
    h_measure: str,
    compute_time: float,
    residuals: Mapping[str, FloatArray] | None = None,
    nullspace: bool = False,
) -> ControlOutput:
    """The :class:`ControlOutput` of one step: q̇ plus the diagnostics every controller reports
    (σ_min and condition number of the independent task rows, h, α, errors, V; with
    ``nullspace`` also dof − their rank, singular values below 1e-10·σ_max counting as zero).

    Raises:
        NonFiniteError: q̇ has NaN/inf (names t).
    """
    bad = np.flatnonzero(~np.isfinite(qdot))
    if bad.size:
        raise NonFiniteError(
            f"qdot at t = {t!r}", int(bad[0]), "the kinematics or the law produced NaN/inf"
        )
    task = info.task
    sv = np.linalg.svd(task.J_independent, compute_uv=False)
    sigma_min = float(sv[-1]) if sv.size else 0.0
    condition = float(sv[0] / sigma_min) if sigma_min > 0.0 else float("inf")
    null = -1
    if nullspace:  # a Python loop over ≤ dof numbers beats numpy's call overhead
        cut = RANK_RTOL * float(sv[0]) if sv.size else 0.0
        null = qdot.shape[0] - sum(1 for s in sv.tolist() if s > cut)
    return ControlOutput(
        qdot=qdot,
        pose=kin.pose,
        position=kin.position,
        direction=kin.direction,
        e_p=task.e_p,
        e_o=task.e_o,
        V_p=task.V_p,
        V_o=task.V_o,
        alpha=info.alpha,
        h=info.h,
        manipulability=info.h if h_measure == "position" else manipulability(task.J_x),
        sigma_min=sigma_min,
        condition=condition,
        compute_time=compute_time,
        info=info,
        residuals={} if residuals is None else residuals,
        nullspace_dim=null,
    )


class TrackingController:
    """Closed-loop kinematic tracking controller over any kinematics provider.

    :meth:`step` runs the compiled step (:mod:`cgactl.control.compiled.outputs`) when the
    controller has one (a ``TaskLaw`` over a ``SerialChain``; for a ``TaskController`` shipped
    tasks over one) and the path in force (``use_path``, ``$CGACTL_PATH``) is not ``"python"``;
    it is built at the first step and rebuilt when ``kinematics`` or ``law`` is replaced.
    :meth:`python_step` is the readable reference path.
    """

    def __init__(self, kinematics: KinematicsProvider, law: TaskLaw, name: str = "cga") -> None:
        self.kinematics = kinematics
        self.law = law
        self.name = name
        self._fast: tuple[Any, Any, Any] | None = None  # (kinematics, law, compiled step)

    @property
    def dof(self) -> int:
        """Number of joints."""
        return int(self.kinematics.dof)

    def __repr__(self) -> str:
        return f"TrackingController(name={self.name!r}, dof={self.dof}, law={self.law!r})"

    def check_q(self, q: ArrayLike) -> FloatArray:
        """Validate a configuration: real numbers, shape ``(dof,)``, finite."""
        return real_array(
            q, "q", (self.dof,), expected=f"({self.dof},)",
            detail="the joint state diverged or was invalid",
        )  # fmt: skip

    def velocity(
        self, q: FloatArray, ref: ReferenceSample
    ) -> tuple[FloatArray, ChainKinematics, SolveInfo]:
        """q̇ [rad/s] only (no diagnostics): the continuous-time law for integrators."""
        kin = self.kinematics.kinematics(q)
        check_kinematics(kin)
        qdot, info = self.law.solve(kin, ref)
        return qdot, kin, info

    def step(self, t: float, q: ArrayLike, ref: ReferenceSample) -> ControlOutput:
        """Evaluate the law at time t [s], configuration q [rad] and reference sample ref: the
        compiled step when there is one (class docstring), else (and for any step it hands
        back: it raises nothing of its own) :meth:`python_step`."""
        fast = self._fast
        if fast is None or fast[0] is not self.kinematics or fast[1] is not self.law:
            fast = self._fast = (self.kinematics, self.law, _compiled_step(self))
        if fast[2] is not None:
            out: ControlOutput | None = fast[2].step(t, q, ref)
            if out is not None:
                return out
        return self.python_step(t, q, ref)

    def python_step(self, t: float, q: ArrayLike, ref: ReferenceSample) -> ControlOutput:
        """:meth:`step` through the Python objects (the readable reference path)."""
        q_arr = self.check_q(q)
        start = time.perf_counter()
        qdot, kin, info = self.velocity(q_arr, ref)
        elapsed = time.perf_counter() - start
        return control_output(t, qdot, kin, info, self.law.h_measure, elapsed)


#: Hook: the builder of a controller's compiled public step (returns it or None), set by
#: :mod:`cgactl.control.compiled.outputs` when :mod:`cgactl.control` imports it (the compiled
#: package recognises the controllers, so it builds on this module, not the other way round).
COMPILED_STEP: list[Callable[[Any], Any]] = []


def _compiled_step(controller: TrackingController) -> Any:
    """The compiled public step of ``controller`` or None (no builder: the Python step)."""
    return COMPILED_STEP[-1](controller) if COMPILED_STEP else None
