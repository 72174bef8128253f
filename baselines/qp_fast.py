"""The fast path of :class:`baselines.qp.QPController`: compiled rows, a direct QP solve.

For a :class:`~cgactl.control.TaskLaw` over a :class:`~cgactl.SerialChain` with the ``daqp``
or ``osqp`` backend, one step is one numba call (:func:`baselines.qp_rows.qp_rows`: kinematics,
errors, task rows, velocity box, P, p and the diagnostics, written into arrays allocated once)
and one solver call on those arrays (daqp directly; the controller's persistent, warm-started
OSQP problem with the exact active-set refinement compiled). :meth:`QPFastPath.step` builds the
``ControlOutput`` the Python path builds; :meth:`QPFastPath.run` is a whole zero-order-hold
closed loop (the loop of :mod:`cgactl.control.compiled.integrate` around the solver call),
recording into one preallocated array. Anything the fast path cannot take (other inputs, a
failing step) is handed back to the Python path, which raises its specific errors.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any, NoReturn

import numpy as np
import scipy.sparse as sparse
from numpy.typing import NDArray

from cgactl.baselines import qp_rows as rows
from cgactl.baselines.errors import QPSolveError
from cgactl.chain.result import ChainKinematics, PackedKinematics
from cgactl.chain.serial_chain import SerialChain
from cgactl.control import ControlOutput, SolveInfo
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled.form import law_params
from cgactl.control.compiled.integrate import LoopForm, LoopRun, run_form
from cgactl.control.compiled.loop import result_arrays, split_records
from cgactl.control.compiled.reference import load_sample, reference_params, sample
from cgactl.control.law import Task
from cgactl.control.references import ReferenceSample
from cgactl.errors import CgaError, SimulationError

if TYPE_CHECKING:
    from cgactl.baselines.qp import QPController

FloatArray = NDArray[np.float64]
_ND, _F64 = np.ndarray, np.dtype(np.float64)
_maximum, _minimum = np.maximum, np.minimum
_new = object.__new__
_isfinite = np.isfinite
#: backends the fast path calls directly
SOLVERS = ("daqp", "osqp")


class QPFastPath:
    """Buffers and calls of the fast path of one :class:`~baselines.qp.QPController`.

    Build it with :func:`fast_path` (None when the controller has no fast path).
    """

    def __init__(self, controller: QPController, chain: FloatArray, law: FloatArray) -> None:
        self.controller = controller
        self.owner = controller.kinematics._data  # type: ignore[attr-defined]  # a SerialChain
        self._diag: list[float] = []
        self.qp = controller.qp
        n = self.n = controller.dof
        self.chain, self.law = chain, law
        self.n_o = 6 if law[lay.L_MODE] == 1.0 else 3
        combination = law[lay.L_COMB]
        if combination == lay.POSITION:
            self.row0, self.m, self.ni = 0, 3, 3
        elif combination == lay.ORIENTATION:
            self.row0, self.m, self.ni = 3, self.n_o, (4 if self.n_o == 6 else 2)
        else:
            self.row0, self.m, self.ni = 0, 3 + self.n_o, 5
        self.box = np.concatenate(
            [controller.lower, controller.upper, controller.velocity_limit,
             [controller.dt, self.qp.limit_tolerance, self.qp.regularization]]
        )  # fmt: skip
        self.work = np.zeros(rows.work_size(n))
        self.o = rows.offsets(n)
        *_, o_P, o_p, o_lb, o_ub, o_Px, size = self.o
        self.out = out = np.zeros(size)
        self.P = out[o_P:o_p].reshape(n, n)
        self.p, self.lb, self.ub = out[o_p:o_lb], out[o_lb:o_ub], out[o_ub:o_Px]
        self.Px = out[o_Px:size]
        self.ref = np.zeros(lay.REF_SIZE)
        self.K, self.rhs, self.refined = np.zeros((n, n)), np.zeros(n), np.zeros(n)
        self._sense = np.zeros(n, dtype=np.intc)  # daqp: every box row an inequality
        if self.qp.solver == "daqp":
            from daqp import solve  # as QPBackend._daqp: imported when daqp is the backend

            self._daqp_solve = solve
        self._solve = self._daqp if self.qp.solver == "daqp" else self._osqp

    # ------------------------------------------------------------------ the solve
    def _failure(self) -> QPSolveError:
        """The QPSolveError of the Python path for the problem in the buffers."""
        qp, (_, _, _, o_v, o_J, o_ind, *_) = self.qp, self.o
        J = self.out[o_J:o_ind].reshape(9, self.n)[self.row0 : self.row0 + self.m].copy()
        v = self.out[o_v + self.row0 : o_v + self.row0 + self.m].copy()
        extra = {"iterations": qp.last_iterations} if qp.solver == "osqp" else {}
        problem = qp._problem(self.P, self.p, self.lb.copy(), self.ub.copy(), J, v, **extra)
        return QPSolveError(qp.solver, qp.last_status, problem)

    def _daqp(self) -> FloatArray:
        """``QPBackend._daqp`` with its arguments prepared once (box rows only)."""
        qp = self.qp
        x, _, exitflag, info = self._daqp_solve(
            self.P, self.p, qp._no_rows, self.ub, self.lb, self._sense, **qp.solver_options
        )
        qp.last_iterations = int(info.get("iterations", 0)) if isinstance(info, dict) else 0
        qp.last_refined = False
        if exitflag > 0 and _isfinite(x).all():
            qp.last_status = "solved"
            return np.asarray(x, dtype=np.float64)
        qp.last_status = "solved" if exitflag > 0 else f"daqp exit flag {exitflag}"
        raise self._failure()

    def _osqp(self) -> FloatArray:
        qp = self.qp
        if qp._osqp is None:
            n = self.n
            P_pattern = sparse.csc_matrix(
                (self.Px.copy(), qp._triu_rows, qp._P_indptr), shape=(n, n)
            )
            eye = sparse.csc_matrix((np.ones(n), np.arange(n), np.arange(n + 1)), shape=(n, n))
            qp._osqp_setup(P_pattern, self.p, eye, self.lb, self.ub)
        solved = qp._osqp_run(self.Px, None, self.p, self.lb, self.ub)
        if solved is None:
            raise self._failure()
        x, y = solved
        if qp.refine and rows.refine_box(
            self.P, self.p, self.lb, self.ub, x, y, self.K, self.rhs, self.refined
        ):
            qp.last_refined = True
            return self.refined.copy()
        return x

    # ------------------------------------------------------------------ one step
    def _solved(self, q: Any, ref: Any) -> tuple[FloatArray, float] | None:
        """Fill the buffers for (q, ref) and solve: ``(q̇, seconds)``, or None when the Python
        path must take the step (input it does not take as it is, a failure before the
        solve). Raises QPSolveError as the Python path does."""
        if type(q) is not _ND or q.dtype is not _F64 or q.shape != (self.n,):
            return None
        if type(ref) is not ReferenceSample:
            return None
        buf = load_sample(ref, self.ref)
        start = time.perf_counter()
        if rows.qp_rows(self.chain, self.law, q, buf, self.box, self.work, self.out) != lay.OK:
            return None
        x = self._solve()
        qdot = _minimum(_maximum(x, self.lb), self.ub)
        elapsed = time.perf_counter() - start
        qp = self.qp
        qp._last_raw, qp._last_clipped = x, qdot
        return qdot, elapsed

    def step(self, t: float, q: Any, ref: Any) -> ControlOutput | None:
        """``controller.step(t, q, ref)``, or None (then the Python path takes the step)."""
        solved = self._solved(q, ref)
        if solved is None:
            return None
        kin, info = self._results()
        V_p, V_o, _, _, manip, smin, cond = self._diag
        return ControlOutput(
            qdot=solved[0], pose=kin.pose, position=kin.position, direction=kin.direction,
            e_p=info.task.e_p, e_o=info.task.e_o, V_p=V_p, V_o=V_o, alpha=info.alpha,
            h=info.h, manipulability=manip, sigma_min=smin, condition=cond,
            compute_time=solved[1], info=info,
        )  # fmt: skip

    def velocity(self, q: Any, ref: Any) -> tuple[FloatArray, ChainKinematics, SolveInfo] | None:
        """``controller.velocity(q, ref)``, or None (then the Python path takes it)."""
        solved = self._solved(q, ref)
        if solved is None:
            return None
        kin, info = self._results()
        return solved[0], kin, info

    def _results(self) -> tuple[PackedKinematics, SolveInfo]:
        """The kinematics and the SolveInfo of the step in the buffers, as views into one copy
        of them (``_diag`` holds the diagnostics as floats)."""
        _, o_E, o_diag, o_v, o_J, o_ind, o_P, *_ = self.o
        c = self.out[:o_P].copy()
        n, n_o, r0, m = self.n, self.n_o, self.row0, self.m
        kin = _new(PackedKinematics)
        d = kin.__dict__
        d["_packed"], d["_owner"] = c[:o_E], self.owner
        J_all = c[o_J:o_ind].reshape(9, n)
        v_all = c[o_v : o_v + 3 + n_o]
        J_ind = c[o_ind:o_P].reshape(6, n)[: self.ni]
        e_p, e_o = c[o_E : o_E + 3], c[o_E + 3 : o_E + 3 + n_o]
        self._diag = diag = c[o_diag:o_v].tolist()
        task = Task(
            J_all[r0 : r0 + m], v_all[r0 : r0 + m], J_all[:3], v_all[:3], J_all[3 : 3 + n_o],
            v_all[3:], e_p, e_o, diag[0], diag[1], J_ind,
        )  # fmt: skip
        return kin, SolveInfo(task, diag[2], diag[3])

    # ------------------------------------------------------------------ a closed loop
    def run(
        self, reference: Any, q0: FloatArray, dt: float, n: int, integrator: str
    ) -> LoopRun | None:
        """The zero-order-hold loop of :func:`cgactl.control.simulate` for n samples, or None
        (RK4, or a reference without a compiled form: the Python loop runs). A failing step
        is raised as the Python path raises it (:class:`SimulationError` naming the step)."""
        if integrator != "zoh":
            return None
        params = reference_params(reference)
        if params is None:
            return None
        dof, n_e = self.n, 3 + self.n_o
        o_ref, o_e = 2 * dof + 25, 2 * dof + 25 + lay.REF_SIZE
        rec = np.empty((n, o_e + n_e + lay.DIAG_SIZE))
        chain, law, box, work, out, solve = (self.chain, self.law, self.box, self.work,
                                             self.out, self._solve)  # fmt: skip
        _, o_E, o_diag, *_ = self.o

        def step(_: Any, t: float, q: FloatArray, qdot: FloatArray, k: int, record: bool) -> int:
            row = rec[k]
            row[:dof] = q
            ref = row[o_ref:o_e]
            code = sample(params, t, ref)
            if code == lay.OK:
                code = rows.qp_rows(chain, law, row[:dof], ref, box, work, out)
            if code != lay.OK:
                self._replay(reference, k, t, row[:dof].copy(), code)
            row[2 * dof : o_ref] = out[:25]
            row[o_e : o_e + n_e] = out[o_E : o_E + n_e]
            row[o_e + n_e :] = out[o_diag : o_diag + lay.DIAG_SIZE]
            try:
                x = solve()
            except QPSolveError as exc:
                raise SimulationError(k, t, str(exc)) from exc
            _minimum(_maximum(x, self.lb), self.ub, out=qdot)
            row[dof : 2 * dof] = qdot
            return lay.OK

        def finish(code: int, k: int, wall: float) -> LoopRun:
            times = np.full(n, wall / max(n, 1))
            return LoopRun(result_arrays(split_records(rec, dof, self.n_o), times), code, k, wall,
                           path="compiled-step")  # fmt: skip

        return run_form(LoopForm(step, None, finish), q0, dt, n, integrator)

    def _replay(self, reference: Any, k: int, t: float, q: FloatArray, code: int) -> NoReturn:
        """Raise what the Python path raises for the failed step k (SimulationError)."""
        try:
            self.controller.python_step(t, q, reference.sample(t))
        except (CgaError, np.linalg.LinAlgError) as exc:
            raise SimulationError(k, t, str(exc)) from exc
        reason = lay.FAILURES.get(code, "the configuration is outside the joint limits")
        raise SimulationError(k, t, f"the compiled step failed: {reason}")


def fast_path(controller: QPController) -> QPFastPath | None:
    """The fast path of a QPController: a TaskLaw (not ``priority``) over a SerialChain with
    the daqp or osqp backend; None otherwise."""
    kin = controller.kinematics
    if type(kin) is not SerialChain or controller.qp.solver not in SOLVERS:
        return None
    law = law_params(controller.law)
    if law is None or law[lay.L_COMB] == lay.PRIORITY:
        return None
    return QPFastPath(controller, np.ascontiguousarray(kin._data), law)
