"""QP differential-IK baseline: joint velocities from a weighted least-squares task under limits.

Each control step solves, for the joint velocity q̇ [rad/s or m/s],

    min_q̇  ½‖J q̇ − v‖² + ½ ε ‖q̇‖²
    s.t.    max(−v_lim, (lower − q)/dt) ≤ q̇ ≤ min(v_lim, (upper − q)/dt)

i.e. hard position limits turned into velocity bounds over one control period ``dt`` [s],
intersected with the joint velocity limits. In QP form ``P = JᵀJ + εI``, ``p = −Jᵀv``.

The default backend is OSQP used through its own API: the problem is set up once with a fixed
sparsity pattern (dense upper-triangular P, identity constraint matrix) and every later step
only updates ``Px, q, l, u`` and warm-starts from the previous primal/dual solution; ``daqp``
is called directly; any other installed ``qpsolvers`` backend (``proxqp``, …) can be chosen by
name (:mod:`baselines.qp_common`). P and p are assembled into arrays allocated once.

:class:`baselines.qp.QPController` wraps the solver in the controller contract of
docs/architecture.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from cgactl.baselines.errors import JointLimitError, QPSolveError
from cgactl.baselines.qp_common import SOLVER_INFINITY, controller_limits
from cgactl.baselines.qp_constrained import ConstrainedQP
from cgactl.errors import ShapeError
from cgactl.validation import bounds, real_array

FloatArray = NDArray[np.float64]
_ND = np.ndarray
_F64 = np.dtype(np.float64)
_maximum, _minimum = np.maximum, np.minimum
_isfinite = np.isfinite

__all__ = ["SOLVER_INFINITY", "QPDifferentialIK", "box_into", "velocity_bounds"]


def velocity_bounds(
    q: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    velocity_limit: FloatArray,
    dt: float,
    *,
    joint_names: Sequence[str] | None = None,
    limit_tolerance: float = 1e-9,
) -> tuple[FloatArray, FloatArray]:
    """Velocity box ``(lb, ub)`` [unit/s] that keeps ``q + dt q̇`` inside ``[lower, upper]``
    (``(n,)`` arrays; bounds beyond ±SOLVER_INFINITY, i.e. none, clamped to it).

    Raises :class:`JointLimitError` naming the joints where ``q`` is outside the limits by more
    than ``limit_tolerance`` [rad or m]. Inside that tolerance ``q`` is clamped onto the limit
    for the bound computation (so round-off after integrating onto a limit stays feasible).
    """
    lb, ub = np.empty(q.shape[0]), np.empty(q.shape[0])
    if box_into(q, lower, upper, velocity_limit, float(dt), limit_tolerance, lb, ub) < 0:
        return lb, ub
    mask = (q < lower - limit_tolerance) | (q > upper + limit_tolerance)
    outside = [int(i) for i in np.flatnonzero(mask)]
    names = [joint_names[i] if joint_names else f"joint {i}" for i in outside]
    details = ", ".join(
        f"{name}: q = {q[i]:.6g} not in [{lower[i]:.6g}, {upper[i]:.6g}]"
        for name, i in zip(names, outside, strict=True)
    )
    raise JointLimitError(
        names,
        q.copy(),
        f"{details}; start the QP controller from a configuration inside the limits",
    )


@njit(cache=True)
def box_into(
    q: FloatArray, lower: FloatArray, upper: FloatArray, velocity_limit: FloatArray, dt: float,
    limit_tolerance: float, lb: FloatArray, ub: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The box of :func:`velocity_bounds` into ``lb``, ``ub`` (the one copy of its arithmetic,
    every path's); returns -1, or the index of a joint outside the limits (lb, ub then
    unspecified)."""
    for i in range(q.shape[0]):
        if q[i] < lower[i] - limit_tolerance or q[i] > upper[i] + limit_tolerance:
            return i
    for i in range(q.shape[0]):
        inside = min(max(q[i], lower[i]), upper[i])
        lo = max(-velocity_limit[i], (lower[i] - inside) / dt)
        hi = min(velocity_limit[i], (upper[i] - inside) / dt)
        lb[i] = max(lo, -SOLVER_INFINITY)
        ub[i] = min(hi, SOLVER_INFINITY)
    return -1


class QPDifferentialIK(ConstrainedQP):
    """Box-constrained damped least-squares solver for joint velocities (see module docstring):
    the task QP's :class:`~baselines.qp_constrained.ConstrainedQP` with no rows but the box
    (one assembly, one set of backends, one exact re-solve on OSQP's active set).

    Args:
        n: number of joint velocities (columns of J).
        solver: ``"osqp"`` (persistent OSQP object, default), ``"daqp"`` (called directly) or
            any other name in ``qpsolvers.available_solvers`` such as ``"proxqp"``.
        regularization: ε ≥ 0, Tikhonov weight on ‖q̇‖² [task units² / (rad/s)²]. ε > 0
            makes the minimiser unique; with ε = 0 and a redundant task the backends may
            return different minimisers (daqp can also fail on the singular P).
        eps_abs, eps_rel: OSQP convergence tolerances (proxqp uses eps_abs = 1e-12 unless
            ``solver_options`` says otherwise; daqp is an exact active-set method).
        refine: after OSQP converges, re-solve the equality-constrained QP on OSQP's active set
            exactly and keep it when it satisfies the KKT conditions (this is OSQP's "polish"
            step without its δ-regularisation and without the line it prints on every call).
        max_iter: OSQP iteration limit.
        joint_names: names used in :class:`JointLimitError` messages.
        limit_tolerance: [rad or m] how far outside the limits a configuration may be before
            :meth:`solve` raises :class:`JointLimitError`.
        solver_options: extra keyword options for the backend (OSQP settings, daqp settings or
            qpsolvers options).

    Raises :class:`UnknownNameError` for an unknown solver.
    """

    def __init__(
        self,
        n: int,
        *,
        solver: str = "osqp",
        regularization: float = 1e-6,
        eps_abs: float = 1e-9,
        eps_rel: float = 1e-9,
        refine: bool = True,
        max_iter: int = 100_000,
        joint_names: Sequence[str] | None = None,
        limit_tolerance: float = 1e-9,
        solver_options: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(
            n, 0, solver=solver, regularization=regularization, eps_abs=eps_abs,
            eps_rel=eps_rel, refine=refine, max_iter=max_iter, solver_options=solver_options,
        )  # fmt: skip
        if joint_names is not None and len(joint_names) != n:
            raise ShapeError("joint_names", f"({n},)", (len(joint_names),))
        self.joint_names = list(joint_names) if joint_names is not None else None
        self.limit_tolerance = float(limit_tolerance)
        self._last_raw: FloatArray = np.zeros(self.n)
        self._last_clipped: FloatArray = np.zeros(self.n)
        # arrays the assembly writes into, allocated once
        self._P = np.empty((self.n, self.n))
        self._p = np.empty(self.n)
        self._no_rows = np.zeros((0, self.n))

    # ----------------------------------------------------------------------------- public API
    def solve(  # type: ignore[override]  # the box-only QP's own arguments
        self,
        J: ArrayLike,
        v: ArrayLike,
        q: ArrayLike,
        lower: ArrayLike,
        upper: ArrayLike,
        velocity_limit: ArrayLike,
        dt: float,
    ) -> FloatArray:
        """Joint velocity q̇ ``(n,)`` for task ``(J (m,n), v (m,))`` at configuration ``q (n,)``.

        ``lower``/``upper`` [rad or m] and ``velocity_limit`` [unit/s] are ``(n,)`` or scalars
        (±inf for none); ``dt`` [s] is the control period.

        Raises :class:`ShapeError`, :class:`NonFiniteError` (NaN/inf in J, v or q),
        :class:`JointLimitError` (q outside ``[lower, upper]``; the error names the joints),
        :class:`InvalidInputError` (dt ≤ 0, negative velocity limit, lower > upper) and
        :class:`QPSolveError` (the backend did not solve the problem).
        """
        n = self.n
        q_arr = real_array(q, "q", (n,), expected=f"({n},)", detail="pass finite values")
        names = self.joint_names or [f"joint {i}" for i in range(n)]
        lower_arr, upper_arr, vlim, dt = controller_limits(names, lower, upper, velocity_limit, dt)
        lb, ub = velocity_bounds(
            q_arr, lower_arr, upper_arr, vlim, float(dt), joint_names=self.joint_names,
            limit_tolerance=self.limit_tolerance,
        )  # fmt: skip
        return self.solve_box(J, v, lb, ub)

    def solve_bounded(self, J: ArrayLike, v: ArrayLike, lb: ArrayLike, ub: ArrayLike) -> FloatArray:
        """q̇ ``(n,)`` minimising the task cost under the velocity box ``lb ≤ q̇ ≤ ub`` [unit/s].

        The returned q̇ is clipped into the box, which removes the solver's feasibility
        tolerance (``last_bound_violation`` holds what was clipped). An empty box (lb > ub)
        raises :class:`QPSolveError`.
        """
        return self.solve_box(J, v, bounds(lb, "lb", self.n), bounds(ub, "ub", self.n))

    def solve_box(self, J: ArrayLike, v: ArrayLike, lb: FloatArray, ub: FloatArray) -> FloatArray:
        """:meth:`solve_bounded` for ``lb, ub`` already checked to be ``(n,)`` without NaN (the
        IK loop's step)."""
        n = self.n
        J_arr: Any = J
        if type(J) is not _ND or J.dtype is not _F64 or J.ndim != 2:
            J_arr = np.asarray(J, dtype=np.float64)
        if J_arr.ndim != 2 or J_arr.shape[1] != n or J_arr.shape[0] < 1:
            raise ShapeError("J", f"(m, {n}) with m ≥ 1", J_arr.shape)
        v_arr: Any = v
        if type(v) is not _ND or v.dtype is not _F64 or v.shape != (J_arr.shape[0],):
            v_arr = real_array(
                v, "v", (J_arr.shape[0],), expected=f"({J_arr.shape[0]},) matching J",
                detail="pass finite values",
            )  # fmt: skip
        if not (_isfinite(J_arr).all() and _isfinite(v_arr).all()):
            real_array(J_arr, "J", J_arr.shape, expected=f"(m, {n})", detail="pass finite values")
            real_array(v_arr, "v", v_arr.shape, detail="pass finite values")
        lb_arr = _maximum(lb, -SOLVER_INFINITY)
        ub_arr = _minimum(ub, SOLVER_INFINITY)
        P, p = self.assemble(J_arr, v_arr, self._P, self._p)
        if (lb_arr > ub_arr).any():
            bad = np.flatnonzero(lb_arr > ub_arr).tolist()
            raise QPSolveError(
                self.solver, "primal infeasible (lb > ub)",
                {**self._data(P, p, self._no_rows, lb_arr, ub_arr), "J": J_arr.copy(),
                 "v": v_arr.copy()},
                f"the velocity box is empty at joints {bad}",
            )  # fmt: skip
        x = self.solve_rows(P, p, self._no_rows, lb_arr, ub_arr)
        clipped = _minimum(_maximum(x, lb_arr), ub_arr)
        self._last_raw, self._last_clipped = x, clipped
        return clipped

    @property
    def last_bound_violation(self) -> float:
        """How far [unit/s] the last raw solver answer lay outside the box (what was clipped)."""
        return float(np.abs(self._last_clipped - self._last_raw).max())
