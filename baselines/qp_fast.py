"""The fast path of :class:`baselines.qp.QPController`: compiled rows, the same QP solve.

For a :class:`~cgactl.control.TaskLaw` over a :class:`~cgactl.SerialChain` with the ``daqp``
or ``osqp`` backend, one step is one numba call (:func:`baselines.qp_rows.qp_rows`: kinematics,
errors, task rows, velocity box, P, p and the diagnostics, written into arrays allocated once)
and the Python path's solve on those arrays
(:meth:`~baselines.qp_solver.QPDifferentialIK.solve_assembled`: daqp or the controller's
persistent, warm-started OSQP problem, and the one active-set refinement of
:mod:`baselines.qp_active_set`). :meth:`QPFastPath.step` builds the
``ControlOutput`` the Python path builds; :meth:`QPFastPath.run` is a whole zero-order-hold
closed loop (the loop of :mod:`cgactl.control.compiled.integrate` around the solver call),
recording into one preallocated array. Anything the fast path cannot take (other inputs, a
failing step) is handed back to the Python path, which raises its specific errors.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, NoReturn

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines import qp_rows as rows
from cgactl.baselines.errors import QPSolveError
from cgactl.baselines.law_rows import law_params
from cgactl.baselines.qp_solver import QPDifferentialIK
from cgactl.chain.result import ChainKinematics, PackedKinematics
from cgactl.chain.serial_chain import SerialChain
from cgactl.control import ControlOutput, SolveInfo
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled.integrate import LoopForm, LoopRun, run_form
from cgactl.control.compiled.records import result_arrays, split_records
from cgactl.control.compiled.reference import load_sample, reference_params, sample
from cgactl.control.law import Task
from cgactl.control.references import ReferenceSample
from cgactl.errors import CgaError, SimulationError

FloatArray = NDArray[np.float64]
_ND, _F64 = np.ndarray, np.dtype(np.float64)
_maximum, _minimum = np.maximum, np.minimum
#: backends the fast path calls directly
SOLVERS = ("daqp", "osqp")


class QPFastPath:
    """Buffers and calls of the fast path of one :class:`~baselines.qp.QPController`.

    Build it with :func:`fast_path` (None when the controller has no fast path): ``chain`` is
    the SerialChain, ``law`` the law's compiled parameters, ``qp`` the controller's solver,
    ``limits`` its ``(lower, upper, velocity_limit, dt)`` and ``python_step`` its readable
    step (which a failing step of :meth:`run` replays for its error).
    """

    def __init__(
        self, chain: SerialChain, law: FloatArray, qp: QPDifferentialIK,
        limits: tuple[FloatArray, FloatArray, FloatArray, float],
        python_step: Callable[[float, FloatArray, ReferenceSample], ControlOutput],
    ) -> None:  # fmt: skip
        self.owner = chain.packed
        self.python_step = python_step
        self._diag: list[float] = []
        self.qp = qp
        n = self.n = qp.n
        self.chain, self.law = np.ascontiguousarray(chain.packed), law
        self.n_o = 6 if law[lay.L_MODE] == 1.0 else 3
        combination = law[lay.L_COMB]
        if combination == lay.POSITION:
            self.row0, self.m, self.ni = 0, 3, 3
        elif combination == lay.ORIENTATION:
            self.row0, self.m, self.ni = 3, self.n_o, (4 if self.n_o == 6 else 2)
        else:
            self.row0, self.m, self.ni = 0, 3 + self.n_o, 5
        lower, upper, velocity_limit, dt = limits
        self.box = np.concatenate(
            [lower, upper, velocity_limit, [dt, qp.limit_tolerance, qp.regularization]]
        )
        self.work = np.zeros(rows.work_size(n))
        self.o = rows.offsets(n)
        _, _, _, o_v, o_J, o_ind, o_lb, o_ub, o_P, o_p, o_Px, size = self.o
        self.out = out = np.zeros(size)
        r0, m = self.row0, self.m
        self.J = out[o_J:o_ind].reshape(9, n)[r0 : r0 + m]
        self.v = out[o_v + r0 : o_v + r0 + m]
        self.lb, self.ub = out[o_lb:o_ub], out[o_ub:o_P]
        self.P, self.p, self.Px = out[o_P:o_p].reshape(n, n), out[o_p:o_Px], out[o_Px:size]
        self.ref = np.zeros(lay.REF_SIZE)

    def solve(self) -> FloatArray:
        """q̇ of the QP the kernel assembled in the buffers, by the Python path's solve (raises
        its QPSolveError)."""
        return self.qp.solve_assembled(self.P, self.p, self.lb, self.ub, self.J, self.v, self.Px)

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
        qdot = self.solve()
        return qdot, time.perf_counter() - start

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
        _, o_E, o_diag, o_v, o_J, o_ind, o_lb, *_ = self.o
        c = self.out[:o_lb].copy()
        n, n_o, r0, m = self.n, self.n_o, self.row0, self.m
        kin = PackedKinematics.wrap(c[:o_E], self.owner)
        J_all = c[o_J:o_ind].reshape(9, n)
        v_all = c[o_v : o_v + 3 + n_o]
        J_ind = c[o_ind:o_lb].reshape(6, n)[: self.ni]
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
                                             self.out, self.solve)  # fmt: skip
        _, o_E, o_diag, *_ = self.o

        times, clock = np.zeros(n), time.perf_counter

        def step(_: Any, t: float, q: FloatArray, qdot: FloatArray, k: int, record: bool) -> int:
            tic = clock()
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
            times[k] = clock() - tic
            return lay.OK

        def finish(code: int, k: int, wall: float) -> LoopRun:
            return LoopRun(result_arrays(split_records(rec, dof, self.n_o), times), code, k, wall,
                           path="compiled-step")  # fmt: skip

        return run_form(LoopForm(step, None, finish), q0, dt, n, integrator)

    def _replay(self, reference: Any, k: int, t: float, q: FloatArray, code: int) -> NoReturn:
        """Raise what the Python path raises for the failed step k (SimulationError)."""
        try:
            self.python_step(t, q, reference.sample(t))
        except (CgaError, np.linalg.LinAlgError) as exc:
            raise SimulationError(k, t, str(exc)) from exc
        reason = lay.FAILURES.get(code, "the configuration is outside the joint limits")
        raise SimulationError(k, t, f"the compiled step failed: {reason}")


def fast_path(
    kinematics: Any, law: Any, qp: QPDifferentialIK,
    limits: tuple[FloatArray, FloatArray, FloatArray, float],
    python_step: Callable[[float, FloatArray, ReferenceSample], ControlOutput],
) -> QPFastPath | None:  # fmt: skip
    """The fast path of a QPController (:class:`QPFastPath`'s arguments, with the controller's
    kinematics provider and TaskLaw): a TaskLaw (not ``priority``) over a SerialChain with the
    daqp or osqp backend; None otherwise."""
    if type(kinematics) is not SerialChain or qp.solver not in SOLVERS:
        return None
    params = law_params(law)
    if params is None or params[lay.L_COMB] == lay.PRIORITY:
        return None
    return QPFastPath(kinematics, params, qp, limits, python_step)
