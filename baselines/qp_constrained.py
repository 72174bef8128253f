"""A least-squares QP for joint velocities with a box and general linear constraints.

    min_q̇  ½‖J q̇ − v‖² + ½ ε ‖q̇‖²
    s.t.    lb ≤ q̇ ≤ ub,      g_lo ≤ G q̇ ≤ g_hi        (G has a fixed number of rows m)

In QP form ``P = JᵀJ + εI``, ``p = −Jᵀv`` and ``A = [I; G]``. The default backend is OSQP used
through its own API, set up once with a fixed sparsity pattern (dense upper-triangular P, A =
identity over a dense m × n block) and warm-started from the previous primal/dual solution;
every later call only updates ``Px, Ax, q, l, u`` (:mod:`baselines.qp_common`). After OSQP
converges, the equality-constrained QP on its active set is solved exactly and kept when it
satisfies the KKT conditions (so active constraints hold to rounding, not to OSQP's
tolerance). ``daqp`` is called directly with the two-sided rows (``g_lo = g_hi`` as
equalities); any other installed ``qpsolvers`` backend (``proxqp``, …) can be named instead, G
rows becoming ``G x ≤ h`` inequalities and ``A x = b`` equalities there.

It serves the task-list QP (:mod:`baselines.qp_tasks`, and with it the law's QP,
:mod:`baselines.qp`) and, with no rows but the box, the IK loop's QP
(:class:`baselines.qp_solver.QPDifferentialIK`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import qpsolvers
import scipy.sparse as sparse
from numpy.typing import NDArray

from cgactl.baselines import qp_active_set as active_set
from cgactl.baselines.errors import QPSolveError
from cgactl.baselines.qp_common import SOLVER_INFINITY, QPBackend
from cgactl.errors import InvalidInputError, ShapeError

FloatArray = NDArray[np.float64]


class ConstrainedQP(QPBackend):
    """The QP of the module docstring for ``n`` velocities and ``m`` constraint rows.

    Args: ``solver`` ("osqp", "daqp" or another qpsolvers name), ``regularization`` ε ≥ 0,
    OSQP tolerances ``eps_abs``/``eps_rel``, ``refine`` (exact re-solve on the active set),
    ``max_iter``, ``solver_options`` (extra backend options); see
    :class:`~baselines.qp_common.QPBackend`, which also lists the attributes.
    """

    def __init__(self, n: int, m: int, **options: Any) -> None:
        if int(m) != m or m < 0:
            raise InvalidInputError(f"need n >= 1 velocities and m >= 0 rows, got {n}, {m}")
        super().__init__(n, **options)
        self.m = int(m)

    def solve(
        self,
        J: FloatArray,
        v: FloatArray,
        lb: FloatArray,
        ub: FloatArray,
        G: FloatArray,
        g_lo: FloatArray,
        g_hi: FloatArray,
    ) -> FloatArray:
        """q̇ ``(n,)`` for the task ``(J (k, n), v (k,))`` under the box and ``G (m, n)`` rows
        (±inf bounds for none; ``g_lo = g_hi`` for an equality). The answer is clipped into the
        box. Raises :class:`QPSolveError` when the backend fails (e.g. infeasible)."""
        n, m = self.n, self.m
        if J.ndim != 2 or J.shape[1] != n or G.shape != (m, n):
            raise ShapeError("J, G", f"(k, {n}) and ({m}, {n})", f"{J.shape}, {G.shape}")
        for name, value in (("J", J), ("v", v), ("G", G)):
            if not np.isfinite(value).all():
                raise QPSolveError(
                    self.solver, "non-finite data", {"name": name}, f"{name} has NaN/inf"
                )
        P, p = self.assemble(J, v)
        lo = np.concatenate([np.maximum(lb, -SOLVER_INFINITY), np.maximum(g_lo, -SOLVER_INFINITY)])
        hi = np.concatenate([np.minimum(ub, SOLVER_INFINITY), np.minimum(g_hi, SOLVER_INFINITY)])
        if np.any(lo > hi):
            bad = np.flatnonzero(lo > hi).tolist()
            raise QPSolveError(
                self.solver,
                "primal infeasible (lower > upper)",
                self._data(P, p, G, lo, hi),
                f"rows {bad}",
            )
        return np.minimum(np.maximum(self.solve_rows(P, p, G, lo, hi), lb), ub)

    def solve_rows(
        self, P: FloatArray, p: FloatArray, G: FloatArray, lo: FloatArray, hi: FloatArray,
        Ax: FloatArray | None = None, Px: FloatArray | None = None,
    ) -> FloatArray:  # fmt: skip
        """The minimiser x (not clipped) of the assembled QP ``P``, ``p`` (:meth:`assemble`)
        under ``lo ≤ [I; G] x ≤ hi`` (bounds within ±SOLVER_INFINITY, lo ≤ hi); ``Ax``: the
        values of ``[I; G]`` and ``Px`` P's upper triangle in OSQP's CSC order when the caller
        has them. Raises
        :class:`QPSolveError` when the backend fails."""
        n = self.n
        if self.solver == "osqp":
            if Px is None:
                Px = P[self._triu_rows, self._triu_cols]
            return self._osqp_solve(P, p, Px, G, lo, hi, self._a_values(G) if Ax is None else Ax)
        if self.solver == "daqp":
            if self.m == 0:  # the box alone
                found = self._daqp(P, p, G, lo, hi)
                if found is None:
                    raise QPSolveError("daqp", self.last_status, self._data(P, p, G, lo, hi))
                return found
            used = G.any(axis=1) | (lo[n:] > 0.0) | (hi[n:] < 0.0)  # zero rows are vacuous
            keep = np.concatenate([np.ones(n, dtype=bool), used])
            found = self._daqp(P, p, np.ascontiguousarray(G[used]), lo[keep], hi[keep],
                               (lo[n:] == hi[n:])[used])  # fmt: skip
            if found is None:
                raise QPSolveError("daqp", self.last_status, self._data(P, p, G, lo, hi))
            return found
        return self._qpsolvers(P, p, G, lo, hi)

    # ------------------------------------------------------------------ backends
    def _data(
        self, P: FloatArray, p: FloatArray, G: FloatArray, lo: FloatArray, hi: FloatArray
    ) -> dict[str, Any]:
        """The problem handed to the backend (and the box ``lb``, ``ub`` of its first n rows),
        attached to :class:`QPSolveError`."""
        n = self.n
        return {"P": P.copy(), "q": p.copy(), "G": G.copy(), "l": lo.copy(), "u": hi.copy(),
                "lb": lo[:n].copy(), "ub": hi[:n].copy(), "regularization": self.regularization,
                "iterations": self.last_iterations, "solver": self.solver}  # fmt: skip

    def _osqp_solve(
        self, P: FloatArray, p: FloatArray, Px: FloatArray, G: FloatArray, lo: FloatArray,
        hi: FloatArray, Ax: FloatArray,
    ) -> FloatArray:  # fmt: skip
        if self._osqp is None:
            self._setup(Px.copy(), Ax.copy(), p.copy(), lo.copy(), hi.copy())
        solved = self._osqp_run(Px, Ax, p, lo, hi)
        if solved is None:
            raise QPSolveError("osqp", self.last_status, self._data(P, p, G, lo, hi))
        x, y = solved
        refined = np.empty(self.n)
        if self.refine and active_set.refine(P, p, G, lo, hi, x, y, refined):
            self.last_refined = True
            return refined
        return x

    def _a_values(self, G: FloatArray) -> FloatArray:
        """CSC values of A = [I; G]: column j holds row j (1) then rows n..n+m-1."""
        block = np.empty((1 + self.m, self.n))
        block[0] = 1.0
        block[1:] = G
        return block.ravel(order="F")

    def _setup(
        self, Px: FloatArray, Ax: FloatArray, p: FloatArray, lo: FloatArray, hi: FloatArray
    ) -> None:
        n, m = self.n, self.m
        P_pattern = sparse.csc_matrix((Px, self._triu_rows, self._P_indptr), shape=(n, n))
        rows = np.concatenate([[j, *range(n, n + m)] for j in range(n)]).astype(np.int64)
        A_pattern = sparse.csc_matrix(
            (Ax, rows, np.arange(0, (m + 1) * (n + 1), m + 1)), shape=(n + m, n)
        )
        self._osqp_setup(P_pattern, p, A_pattern, lo, hi)

    def _qpsolvers(
        self, P: FloatArray, p: FloatArray, G: FloatArray, lo: FloatArray, hi: FloatArray
    ) -> FloatArray:
        n = self.n
        g_lo, g_hi = lo[n:], hi[n:]
        equal = g_lo == g_hi
        upper = ~equal & (g_hi < SOLVER_INFINITY)
        lower = ~equal & (g_lo > -SOLVER_INFINITY)
        G_ineq = np.vstack([G[upper], -G[lower]])
        h_ineq = np.concatenate([g_hi[upper], -g_lo[lower]])
        options = self._qpsolvers_options()
        problem = qpsolvers.Problem(
            P, p,
            G=G_ineq if G_ineq.size else None, h=h_ineq if h_ineq.size else None,
            A=G[equal] if equal.any() else None, b=g_lo[equal] if equal.any() else None,
            lb=lo[:n], ub=hi[:n],
        )  # fmt: skip
        solution = qpsolvers.solve_problem(problem, solver=self.solver, **options)
        self.last_status = "solved" if solution.found else "no solution found"
        self.last_refined = False
        x = solution.x
        if not solution.found or x is None or not np.all(np.isfinite(x)):
            raise QPSolveError(self.solver, self.last_status, self._data(P, p, G, lo, hi))
        return np.asarray(x, dtype=np.float64)
