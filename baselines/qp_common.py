"""What the QP baselines share: option checks, the persistent OSQP problem, the direct daqp call.

:class:`QPBackend` is the base of :class:`baselines.qp_solver.QPDifferentialIK` (box only) and
:class:`baselines.qp_constrained.ConstrainedQP` (box and general rows): it checks the options
once, holds the OSQP settings, and solves ``min ½ xᵀPx + pᵀx s.t. lo ≤ A x ≤ hi`` with

- ``"osqp"``: one ``osqp.OSQP`` object set up at the first solve with a fixed sparsity
  pattern; later solves only update ``Px, Ax, q, l, u`` and warm-start from the previous
  primal/dual solution. The update, warm start and solve go straight to OSQP's compiled
  solver object when it has the methods of osqp 1.x (the Python wrapper's per-call sanity
  copies and its results namespace cost more than the 6-variable solve); otherwise, through
  the public ``update``/``warm_start``/``solve``. Both hand OSQP the same numbers.
- ``"daqp"``: ``daqp.solve`` called directly (the dense problem qpsolvers would build for it,
  without its conversions).
- any other ``qpsolvers`` backend through ``qpsolvers.solve_problem``.

:func:`controller_limits` holds the checks both QP controllers make of their limits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import osqp
import qpsolvers
from numpy.typing import ArrayLike, NDArray

from cgactl.errors import InvalidInputError, UnknownNameError
from cgactl.validation import bounds, ordered_bounds

FloatArray = NDArray[np.float64]

#: Bounds beyond this magnitude are passed to the solvers as "no bound" (OSQP's OSQP_INFTY).
SOLVER_INFINITY = 1e30
_SOLVED = osqp.SolverStatus.OSQP_SOLVED


def check_solver(solver: str) -> str:
    """``solver`` if it is ``"osqp"`` or an installed qpsolvers backend, else UnknownNameError."""
    valid = sorted({*qpsolvers.available_solvers, "osqp"})
    if solver not in valid:
        raise UnknownNameError("QP solver", solver, valid)
    return solver


def controller_limits(
    joint_names: Sequence[str], lower: ArrayLike, upper: ArrayLike, velocity_limit: ArrayLike,
    dt: float,
) -> tuple[FloatArray, FloatArray, FloatArray, float]:  # fmt: skip
    """``(lower, upper, velocity_limit, dt)`` of a QP controller, checked: ``(dof,)`` or
    scalar limits [rad or m], lower ≤ upper, velocity limits ≥ 0 [unit/s] (inf for none) and
    a finite control period dt > 0 [s]. Raises InvalidInputError (or ShapeError)."""
    dof = len(joint_names)
    lo = bounds(lower, "lower", dof)
    hi = bounds(upper, "upper", dof)
    vlim = bounds(velocity_limit, "velocity_limit", dof)
    ordered_bounds(lo, hi, list(joint_names))
    if (vlim < 0.0).any():
        bad = np.flatnonzero(vlim < 0.0).tolist()
        raise InvalidInputError(f"velocity_limit must be ≥ 0 (inf for none); negative at {bad}")
    if not (np.isfinite(dt) and dt > 0.0):
        raise InvalidInputError(f"dt must be a finite control period > 0 s, got {dt}")
    return lo, hi, vlim, float(dt)


class QPBackend:
    """Options and backends of a QP for ``n`` joint velocities (module docstring).

    Args: ``solver``, ``regularization`` ε ≥ 0 (Tikhonov weight, added to P by the subclass),
    OSQP tolerances ``eps_abs``/``eps_rel``, ``refine`` (exact re-solve on OSQP's active set,
    done by the subclass), ``max_iter`` (OSQP) and ``solver_options`` (extra backend options).

    Attributes: ``setup_count`` (OSQP set-ups, 1 after the first OSQP solve),
    ``warm_start_count`` (OSQP solves started from the previous solution), ``last_status``,
    ``last_iterations``, ``last_refined``.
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
        solver_options: dict[str, Any] | None = None,
    ) -> None:
        check_solver(solver)
        if int(n) != n or n < 1:
            raise InvalidInputError(f"n must be a positive integer number of joints, got {n!r}")
        if not (np.isfinite(regularization) and regularization >= 0.0):
            raise InvalidInputError(f"regularization must be finite and ≥ 0, got {regularization}")
        self.n = int(n)
        self.solver = solver
        self.regularization = float(regularization)
        self.eps_abs = float(eps_abs)
        self.eps_rel = float(eps_rel)
        self.refine = refine
        self.max_iter = int(max_iter)
        self.solver_options = dict(solver_options or {})
        self.setup_count = 0
        self.warm_start_count = 0
        self.last_status = ""
        self.last_iterations = 0
        self.last_refined = False
        self._regularization_matrix = self.regularization * np.eye(self.n)
        # Upper-triangular entries of P in CSC (column-major) order: column j holds rows 0..j.
        cols, rows = np.tril_indices(self.n)
        self._triu_rows, self._triu_cols = rows, cols
        self._P_indptr = np.concatenate([[0], np.cumsum(np.arange(1, self.n + 1))])
        self._osqp: Any = None
        self._fast: Any = None  # OSQP's compiled solver object, when usable directly
        self._fresh = False  # set up but not solved yet
        self._x_prev: FloatArray | None = None
        self._y_prev: FloatArray | None = None
        self._sense: dict[int, NDArray[np.intc]] = {}  # daqp's constraint types (inequalities)
        self._daqp_solve: Any = None  # daqp.solve, imported when daqp first solves

    def assemble(
        self, J: FloatArray, v: FloatArray, P: FloatArray | None = None,
        p: FloatArray | None = None,
    ) -> tuple[FloatArray, FloatArray]:  # fmt: skip
        """The least-squares QP of every QP path: ``P = JᵀJ + εI`` (n, n) and ``p = −Jᵀv``
        (n,) for the task ``(J (k, n), v (k,))``, into ``P``, ``p`` when given."""
        JT = J.T
        P = np.matmul(JT, J, out=P)
        P += self._regularization_matrix
        p = np.matmul(JT, v, out=p)
        np.negative(p, out=p)
        return P, p

    # ------------------------------------------------------------------ OSQP
    def osqp_settings(self) -> dict[str, Any]:
        """The OSQP settings: quiet, the tolerances, no polishing, warm starting, then
        ``solver_options``."""
        settings: dict[str, Any] = {
            "verbose": False,
            "eps_abs": self.eps_abs,
            "eps_rel": self.eps_rel,
            "max_iter": self.max_iter,
            "polishing": False,
            "warm_starting": True,
        }
        settings.update(self.solver_options)
        return settings

    def _osqp_setup(self, P: Any, p: FloatArray, A: Any, lo: FloatArray, hi: FloatArray) -> None:
        """Set up the persistent OSQP problem with the sparsity patterns of P and A."""
        self._osqp = osqp.OSQP()
        self._osqp.setup(P, p, A, lo, hi, **self.osqp_settings())
        solver = getattr(self._osqp, "_solver", None)
        needed = ("update_data_vec", "update_data_mat", "warm_start", "solve", "info", "solution")
        self._fast = solver if all(hasattr(solver, k) for k in needed) else None
        self._fresh = True  # the first solve uses the set-up data as they are
        self.setup_count += 1

    def _osqp_run(
        self, Px: FloatArray, Ax: FloatArray | None, p: FloatArray, lo: FloatArray, hi: FloatArray
    ) -> tuple[FloatArray, FloatArray] | None:
        """Update the set-up problem (``lo``/``hi`` already within ±SOLVER_INFINITY), warm
        start it and solve: ``(x, y)`` (copies), or None when OSQP did not solve it
        (``last_status`` says why; the next solve then starts cold). The first solve after
        the set-up uses its data as they are (an update would rescale them once more)."""
        fast, fresh = self._fast, self._fresh
        self._fresh = False
        warm = not fresh and self._x_prev is not None and self._y_prev is not None
        self.warm_start_count += warm
        if fast is not None:
            if not fresh:
                fast.update_data_vec(q=p, l=lo, u=hi)
                fast.update_data_mat(P_x=Px, P_i=None, A_x=Ax, A_i=None)
            if warm:
                fast.warm_start(self._x_prev, self._y_prev)
            fast.solve()
            info, solution = fast.info, fast.solution
        else:
            if not fresh:
                self._osqp.update(Px=Px, q=p, l=lo, u=hi, **({} if Ax is None else {"Ax": Ax}))
            if warm:
                self._osqp.warm_start(x=self._x_prev, y=self._y_prev)
            solution = self._osqp.solve(raise_error=False)
            info = solution.info
        self.last_status = str(info.status)
        self.last_iterations = int(info.iter)
        self.last_refined = False
        if info.status_val != _SOLVED:
            self._x_prev = self._y_prev = None
            return None
        x = np.array(solution.x, dtype=np.float64)
        y = np.array(solution.y, dtype=np.float64)
        self._x_prev, self._y_prev = x, y
        return x, y

    # ------------------------------------------------------------------ others
    def _daqp(
        self, P: FloatArray, p: FloatArray, A: FloatArray, lo: FloatArray, hi: FloatArray,
        equal: NDArray[np.bool_] | None = None,
    ) -> FloatArray | None:  # fmt: skip
        """``daqp.solve`` of ``lo ≤ [I; A] x ≤ hi`` (the first n rows simple bounds; rows
        where ``equal`` is True are equalities): x, or None when daqp found none."""
        if self._daqp_solve is None:
            from daqp import solve  # the optional backend, imported when it first solves

            self._daqp_solve = solve
        if equal is None:
            sense = self._sense.get(lo.shape[0])
            if sense is None:
                sense = self._sense[lo.shape[0]] = np.zeros(lo.shape[0], dtype=np.intc)
        else:
            sense = np.zeros(lo.shape[0], dtype=np.intc)
            sense[self.n :][equal] = 5  # daqp's code for an equality row
        x, _, exitflag, info = self._daqp_solve(P, p, A, hi, lo, sense, **self.solver_options)
        self.last_status = "solved" if exitflag > 0 else f"daqp exit flag {exitflag}"
        self.last_iterations = int(info.get("iterations", 0)) if isinstance(info, dict) else 0
        self.last_refined = False
        if exitflag <= 0 or not math.isfinite(x @ x):
            return None
        return x  # type: ignore[no-any-return]  # daqp's float64 array

    def _qpsolvers_options(self) -> dict[str, Any]:
        """Options for a qpsolvers backend: proxqp asks for 1e-12 by default (its error in q̇
        grows like eps_abs × cond(P)), then ``solver_options``."""
        options: dict[str, Any] = (
            {"eps_abs": 1e-12, "eps_rel": 0.0} if self.solver == "proxqp" else {}
        )
        options.update(self.solver_options)
        return options
