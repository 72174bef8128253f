"""The accuracy reference for IK to geometric primitives: ipopt (casadi) on the Euclidean
residuals of the tasks,

    min_q ½ ‖r(q)‖²   s.t.  lower ≤ q ≤ upper,

where r stacks, per task, the residual rows of its Euclidean twin (:mod:`baselines.
twins`) written on casadi symbols: n·x − d (point on plane), n' − n_ref (direction),
|x − c| − ρ (point on sphere), n' × (p − c') (axis through point) and (n' − n_L, c' × n' − m_L)
(axis on line), for the tool point x and the tool axis (n', c' = n' × m') carried by the chain's
CGA motor on SX symbols. One NLP per list of task types (the targets are its parameters), reused
for every target and start; an attempt ends on ipopt's budget and is followed by the next
restart while some residual row exceeds the tolerance.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines.ik_nlp import built_once, c_compiler, chain_key, ipopt_options
from cgactl.chain.serial_chain import SerialChain
from cgactl.conformal import up
from cgactl.entities.line import (
    DIRECTION_INDEX,
    DIRECTION_SIGN,
    MOMENT_E4,
    MOMENT_E5,
    plucker_multivector,
)
from cgactl.errors import InvalidInputError
from cgactl.ik import TASK_TOLERANCE, IKResult, wrap_angles

FloatArray = NDArray[np.float64]
#: parameters per task type: what the symbolic residual reads from the task.
SIZES = {"point_on_plane": 4, "direction": 3, "point_on_sphere": 4, "axis_through_point": 3,
         "axis_on_line": 6}  # fmt: skip


def parameters(task: Any) -> FloatArray:
    """The Euclidean target numbers of ``task`` (its twin's inputs)."""
    kind = task.type
    if kind == "point_on_plane":
        return np.concatenate([task.target.normal, [task.target.offset]])
    if kind == "direction":
        if task.direction is None:
            raise InvalidInputError(f"task {task.name!r}: give it a fixed direction for IK")
        return np.asarray(task.direction, dtype=np.float64)
    if kind == "point_on_sphere":
        return np.concatenate([task.target.centre, [task.target.radius]])
    if kind == "axis_through_point":
        return np.asarray(task.point, dtype=np.float64)
    if kind == "axis_on_line":
        return np.concatenate([task.target.direction, task.target.moment])
    raise InvalidInputError(
        f"task {task.name!r} ({kind}) has no NLP residual; valid: {sorted(SIZES)}"
    )


def _residual(kind: str, p: Any, x: Any, n: Any, c: Any) -> Any:
    import casadi

    if kind == "point_on_plane":
        return casadi.dot(p[0:3], x) - p[3]
    if kind == "direction":
        return n - p[0:3]
    if kind == "point_on_sphere":
        return casadi.norm_2(x - p[0:3]) - p[3]
    if kind == "axis_through_point":
        return casadi.cross(n, p[0:3] - c)
    return casadi.vertcat(n - p[0:3], casadi.cross(c, n) - p[3:6])


class NlpTaskIK:
    """ipopt IK to a list of tasks on the chain's CGA motor (see the module docstring).

    Args:
        chain: the serial chain (its tool point and line).
        lower, upper: ``(dof,)`` limits [rad or m] (±inf for continuous joints).
        iterations: ipopt iterations per attempt; ``tolerance`` on every residual row.
        jit: compile the NLP's functions to C (as :class:`baselines.ik_nlp.NlpIK`).
    """

    def __init__(
        self, chain: SerialChain, lower: Any, upper: Any, *, iterations: int = 30,
        tolerance: float = TASK_TOLERANCE, jit: bool = False,
    ) -> None:  # fmt: skip
        self.chain = chain
        self.dof = chain.dof
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self.continuous = np.isinf(self.lower) & np.isinf(self.upper)
        self.tolerance = tolerance
        self.iterations = int(iterations)
        self.jit = jit
        self._lbx = np.where(np.isinf(self.lower), -1e20, self.lower)
        self._ubx = np.where(np.isinf(self.upper), 1e20, self.upper)
        self._nlps: dict[tuple[str, ...], tuple[Any, Any]] = {}

    def _nlp(self, kinds: tuple[str, ...]) -> tuple[Any, Any]:
        """(ipopt solver, residual function r(q, p)) for a list of task types, built once per
        process for the chain, the types and the settings (``ik_nlp.built_once``)."""
        if kinds not in self._nlps:
            compiler = c_compiler() if self.jit else None
            key = ("tasks", *chain_key(self.chain), kinds, self.iterations, compiler)
            self._nlps[kinds] = built_once(key, lambda: self._build(kinds, compiler))
        return self._nlps[kinds]

    def _build(self, kinds: tuple[str, ...], compiler: str | None) -> tuple[Any, Any]:
        import casadi

        q = casadi.SX.sym("q", self.dof)
        p = casadi.SX.sym("p", sum(SIZES[k] for k in kinds))
        X = self.chain.carry(up(np.asarray(self.chain.ee_point, dtype=np.float64)), q)
        L = self.chain.carry(plucker_multivector(np.asarray(self.chain.ee_line)), q)
        cx, cl = X.coefficients, L.coefficients
        x = casadi.vertcat(*[cx[1 + k] for k in range(3)])
        n = casadi.vertcat(*[DIRECTION_SIGN[k] * cl[DIRECTION_INDEX[k]] for k in range(3)])
        m = casadi.vertcat(*[0.5 * (cl[MOMENT_E4[k]] + cl[MOMENT_E5[k]]) for k in range(3)])
        c = casadi.cross(n, m)
        rows, at = [], 0
        for kind in kinds:
            rows.append(_residual(kind, p[at : at + SIZES[kind]], x, n, c))
            at += SIZES[kind]
        r = casadi.vertcat(*rows)
        problem = {"x": q, "p": p, "f": 0.5 * casadi.dot(r, r)}
        options = ipopt_options(self.iterations, 1e-14, compiler)
        solver = casadi.nlpsol("tasks", "ipopt", problem, options)
        return solver, casadi.Function("r", [q, p], [r])

    def solve_tasks(self, tasks: Sequence[Any], seed: Any, restarts: Any) -> IKResult:
        """Solve from ``seed``, then each row of ``restarts`` while the last attempt failed."""
        kinds = tuple(t.type for t in tasks)
        numbers = np.concatenate([parameters(t) for t in tasks])
        solver, residual = self._nlp(kinds)
        starts = np.asarray(restarts, dtype=np.float64).reshape(-1, self.dof)
        total, attempt, ok = 0, 0, False
        q = np.asarray(seed, dtype=np.float64)
        r = np.full(1, np.inf)
        for attempt in range(starts.shape[0] + 1):
            start = np.asarray(seed, dtype=np.float64) if attempt == 0 else starts[attempt - 1]
            start = np.minimum(np.maximum(start, self.lower), self.upper)
            solution = solver(x0=start, p=numbers, lbx=self._lbx, ubx=self._ubx)
            total += int(solver.stats()["iter_count"])
            q = np.minimum(np.maximum(np.array(solution["x"]).reshape(-1), self.lower), self.upper)
            r = np.array(residual(q, numbers)).reshape(-1)
            ok = bool(np.abs(r).max() <= self.tolerance)
            if ok:
                break
        return IKResult(wrap_angles(q, self.continuous), ok, total, attempt, r)
