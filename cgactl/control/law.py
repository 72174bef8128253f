"""The kinematic tracking law of section 6 (ERRATA-corrected) as a task ``(J, v)`` and its solve.

Position (ERRATA eq. 31/32): ``u₁ = J_x⁺ (ẋ_ref − k₁ (x'_p − x_ref))`` so that
``ε̇_p = −k₁ ε_p`` whenever J_x J_x⁺ = I (not eq. 34's ``(1 − k₁) ε_p``).
Orientation (eq. 40): ``u₂ = −J_o⁺ (k₂ ε_o − Ṙ_ref)`` with ``(J_o, ε_o, Ṙ_ref)`` =
``(J_n, n − n_ref, ṅ_ref)`` in ``"direction"`` mode or ``(J_L, L − L_ref, L̇_ref)`` in ``"line"``.

How the two combine is not stated in the paper (ERRATA, section 7); ``combination`` picks:

- ``"stacked"``: ``q̇ = [J_x; J_o]⁺ [ẋ_ref − k₁e_p; Ṙ_ref − k₂e_o]``;
- ``"priority"``: position first, orientation in its null space,
  ``q̇ = J_x⁺v_p + (J_o N)⁺ (v_o − J_o J_x⁺ v_p)``, ``N = I − J_x⁺J_x``;
- ``"position"`` or ``"orientation"`` alone.

Gains may be scalars or per task axis (the biped's K₁ = [1.9]*3 + [3.2]*3 is
``TaskLaw.with_stacked_gains(K₁)``: 1.9 on position, 3.2 on orientation).

A law is a factory of its task list (:meth:`TaskLaw.tasks`: a position task and a direction or
line task, :mod:`cgactl.control.tasks.from_law`); :meth:`TaskLaw.solve` evaluates and solves
that list as a :class:`~cgactl.control.tasks.TaskStack`, and the compiled step runs the same
list (:mod:`cgactl.control.compiled.form`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.chain.result import ChainKinematics
from cgactl.control.dls import DampedPinv, Pinv, PlainPinv, make_pinv
from cgactl.control.references import ReferenceSample
from cgactl.control.task_errors import ORIENTATION_MODES
from cgactl.errors import InvalidInputError, ShapeError, UnknownNameError

FloatArray = NDArray[np.float64]
Combination = Literal["stacked", "priority", "position", "orientation"]
COMBINATIONS = ("stacked", "priority", "position", "orientation")
ERROR_PATHS = ("numpy", "cga")
H_MEASURES = ("position", "task")


@dataclass(frozen=True)
class Task:
    """The task a kinematic controller solves at one instant: find q̇ with ``J q̇ ≈ v``.

    Attributes:
        J: ``(m, dof)`` stacked task Jacobian (rows of J_x and/or J_o per ``combination``).
        v: ``(m,)`` desired task velocity ``feed-forward − K e``.
        J_x, v_p: position rows ``(3, dof)`` and ``ẋ_ref − k₁ e_p`` [length/s].
        J_o, v_o: orientation rows (3 or 6) and ``Ṙ_ref − k₂ e_o``.
        e_p: ``(3,)`` position error x'_p − x_ref; e_o: orientation error (3 or 6).
        V_p, V_o: Lyapunov values ½|e_p|² and ½‖e_o‖².
        J_independent: the task rows made independent (J_x plus the two direction rows
            tangent to n), used for h, σ_min and the condition number.
    """

    J: FloatArray
    v: FloatArray
    J_x: FloatArray
    v_p: FloatArray
    J_o: FloatArray
    v_o: FloatArray
    e_p: FloatArray
    e_o: FloatArray
    V_p: float
    V_o: float
    J_independent: FloatArray


@dataclass(frozen=True)
class SolveInfo:
    """What :meth:`TaskLaw.solve` did: the ``task``, damping ``alpha`` and measure ``h``."""

    task: Task
    alpha: float
    h: float


def tangent_basis(n: FloatArray) -> FloatArray:
    """``(3, 2)`` orthonormal basis of the plane perpendicular to the unit vector n."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b1 = a - (a @ n) * n
    b1 /= np.sqrt(b1 @ b1)
    b2 = np.array(
        [n[1] * b1[2] - n[2] * b1[1], n[2] * b1[0] - n[0] * b1[2], n[0] * b1[1] - n[1] * b1[0]]
    )
    return np.column_stack([b1, b2])


def _gain(name: str, value: ArrayLike, sizes: tuple[int, ...]) -> FloatArray:
    raw = np.asarray(value)
    if raw.dtype.kind not in "fiu":
        raise InvalidInputError(
            f"{name} must be a real gain [1/s] or array of gains, got {value!r}"
        )
    arr = raw.astype(np.float64)
    if arr.ndim == 0:
        arr = np.full(max(sizes), float(arr))
    elif arr.shape not in [(s,) for s in sizes]:
        raise ShapeError(name, " or ".join(f"({s},)" for s in sizes) + " or a scalar", arr.shape)
    if not (np.isfinite(arr).all() and (arr > 0).all()):
        raise InvalidInputError(
            f"{name} must be finite and > 0 (ERRATA: the loop is stable for k > 0), got {arr}"
        )
    return arr


#: Hook: the builder of a law's task list and its solve (:meth:`TaskLaw.solve`), set by
#: :mod:`cgactl.control.tasks.from_law` (the task objects build on this module).
LAW_SOLVER: list[Callable[[TaskLaw], Any]] = []


@dataclass(frozen=True)
class TaskLaw:
    """Position/orientation tracking law (see module docstring for the equations).

    Attributes:
        k1: position gain [1/s], scalar or (3,).
        k2: orientation gain [1/s], scalar, (3,) for direction mode or (6,) for line mode.
        orientation_mode: ``"direction"`` (n − n_ref) or ``"line"`` (Plücker L − L_ref).
        combination: ``"stacked"``, ``"priority"``, ``"position"`` or ``"orientation"``.
        pinv: a :class:`DampedPinv` (default, eq. 43), :class:`PlainPinv` or ``"plain"``.
        h_measure: matrix h is measured on: ``"position"`` (J_x, default) or ``"task"``
            (the independent task rows).
        error_path: ``"cga"`` (eq. 29 evaluated in the algebra) or ``"numpy"`` (the position
            error as the plain difference x'_p − x_ref, the Pinocchio baseline's path); the
            orientation error is eq. 38 in the algebra on both. They agree to rounding (tests
            hold both to the Multivector evaluation of :mod:`cgactl.control.task_errors`).
    """

    k1: float | FloatArray = 1.0
    k2: float | FloatArray = 2.0
    orientation_mode: str = "direction"
    combination: str = "stacked"
    pinv: Pinv | str = field(default_factory=DampedPinv)
    h_measure: str = "position"
    error_path: str = "numpy"

    def __post_init__(self) -> None:
        for kind, value, valid in (
            ("orientation mode", self.orientation_mode, ORIENTATION_MODES),
            ("task combination", self.combination, COMBINATIONS),
            ("h measure", self.h_measure, H_MEASURES),
            ("error path", self.error_path, ERROR_PATHS),
        ):
            if value not in valid:
                raise UnknownNameError(kind, str(value), list(valid))
        n_o = 3 if self.orientation_mode == "direction" else 6
        object.__setattr__(self, "k1", _gain("k1", self.k1, (3,)))
        object.__setattr__(self, "k2", _gain("k2", self.k2, (n_o,))[:n_o])
        object.__setattr__(self, "pinv", make_pinv(self.pinv))

    @classmethod
    def with_stacked_gains(cls, K: ArrayLike, **kwargs: object) -> TaskLaw:
        """Build from one gain vector on the stacked task ``[position (3); orientation]``."""
        arr = np.asarray(K, dtype=np.float64)
        if arr.ndim != 1 or arr.shape[0] < 4:
            raise ShapeError("K", "(6,) or (9,)", arr.shape)
        return cls(k1=arr[:3], k2=arr[3:], **kwargs)  # type: ignore[arg-type]

    @property
    def pinv_solver(self) -> DampedPinv | PlainPinv:
        """The pseudo-inverse object in use."""
        if isinstance(self.pinv, str):  # unreachable: __post_init__ resolved it
            return make_pinv(self.pinv)
        return self.pinv

    # ------------------------------------------------------------------ solve
    def _solver(self) -> Any:
        """The law's task list and its solve (built on first use, then kept)."""
        solver = self.__dict__.get("_law_solver")
        if solver is None:
            solver = self.__dict__["_law_solver"] = LAW_SOLVER[-1](self)
        return solver

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "_law_solver"}

    def task(self, kin: ChainKinematics, ref: ReferenceSample) -> Task:
        """Errors, Jacobian rows and desired velocities at one configuration."""
        return self.solve(kin, ref)[1].task

    def solve(self, kin: ChainKinematics, ref: ReferenceSample) -> tuple[FloatArray, SolveInfo]:
        """Joint velocities q̇ [rad/s] for the task, with the damping α and measure h used:
        the law's task list (:meth:`tasks`) evaluated and solved as a task stack."""
        result: tuple[FloatArray, SolveInfo] = self._solver().solve(kin, ref)
        return result

    def tasks(self) -> list[Any]:
        """The law as task objects of :mod:`cgactl.control.tasks` following the reference
        (``PositionTask`` with k1, ``DirectionTask`` or ``LineTask`` with k2; in the
        ``"priority"`` combination the orientation at priority 1): a
        :class:`~cgactl.control.tasks.TaskController` over ``TaskStack(law.tasks(), pinv=...,
        h_measure=..., exact_null=False)`` computes the same q̇."""
        return list(self._solver().stack.tasks)
