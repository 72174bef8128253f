"""The fast path of :class:`baselines.qp.QPController`: compiled rows, the same QP solve.

For a :class:`~cgactl.control.TaskLaw` over a :class:`~cgactl.SerialChain` with the ``daqp``
or ``osqp`` backend, one step is one numba call (:func:`baselines.qp_rows.qp_rows`: kinematics,
errors, task rows, velocity box, P, p and the diagnostics, written into arrays allocated once)
and the Python path's solve on those arrays
(:meth:`~baselines.qp_solver.QPDifferentialIK.solve_assembled`: daqp or the controller's
persistent, warm-started OSQP problem, and the one active-set refinement of
:mod:`baselines.qp_active_set`). :meth:`QPFastPath.step` builds the
``ControlOutput`` the Python path builds; :meth:`QPFastPath.run` is a whole zero-order-hold
closed loop, recording into one preallocated array (the loop itself stays in Python around the
solver call). Anything the fast path cannot take (other inputs, a failing step) is handed back
to the Python path, which raises its specific errors.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, NoReturn

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines import qp_rows as rows
from cgactl.baselines.errors import QPSolveError
from cgactl.baselines.qp_solver import QPDifferentialIK
from cgactl.chain.result import ChainKinematics, PackedKinematics
from cgactl.chain.serial_chain import SerialChain
from cgactl.control import ControlOutput, SolveInfo
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled.form import law_params
from cgactl.control.compiled.loop import LoopRun
from cgactl.control.compiled.reference import load_sample, reference_params
from cgactl.control.law import Task
from cgactl.control.references import ReferenceSample
from cgactl.errors import CgaError, SimulationError

FloatArray = NDArray[np.float64]
_ND, _F64 = np.ndarray, np.dtype(np.float64)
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
        width = 2 * dof + 25 + lay.REF_SIZE + n_e + lay.DIAG_SIZE
        rec = np.empty((n, width))
        rec[0, :dof] = q0
        x = np.zeros(dof)
        step, solve, dt = rows.loop_step, self.solve, float(dt)
        args = (self.chain, self.law, params, dt, self.box, self.work)
        out = self.out
        start = time.perf_counter()
        for k in range(n):
            code = step(k, *args, x, out, rec)
            if code != lay.OK:
                self._replay(reference, k, k * dt, rec[k, :dof].copy(), code)
            try:
                x = solve()
            except QPSolveError as exc:
                raise SimulationError(k, k * dt, str(exc)) from exc
        step(n, *args, x, out, rec)
        wall = time.perf_counter() - start
        return LoopRun(self._arrays(rec, n_e, wall), lay.OK, n, wall, path="compiled-step")

    def _replay(self, reference: Any, k: int, t: float, q: FloatArray, code: int) -> NoReturn:
        """Raise what the Python path raises for the failed step k (SimulationError)."""
        try:
            self.python_step(t, q, reference.sample(t))
        except (CgaError, np.linalg.LinAlgError) as exc:
            raise SimulationError(k, t, str(exc)) from exc
        reason = lay.FAILURES.get(code, "the configuration is outside the joint limits")
        raise SimulationError(k, t, f"the compiled step failed: {reason}")

    def _arrays(self, rec: FloatArray, n_e: int, wall: float) -> dict[str, FloatArray]:
        """The recorded columns as ``SimulationResult`` fields."""
        dof = self.n
        cols: dict[str, tuple[int, int]] = {}
        c = 0
        for name, size in (
            ("q", dof), ("qdot", dof), ("pose", 16), ("position", 3), ("direction", 3),
            ("line_moment", 3), ("ref_position", 3), ("ref_velocity", 3), ("ref_direction", 3),
            ("ref_rate", 3), ("e_p", 3), ("e_o", n_e - 3),
        ):  # fmt: skip
            cols[name] = (c, c + size)
            c += size
        arrays = {
            name: np.ascontiguousarray(rec[:, a:b])
            for name, (a, b) in cols.items()
            if name not in ("line_moment", "ref_rate")
        }
        arrays["pose"] = arrays["pose"].reshape(-1, 4, 4)
        for i, name in enumerate(lay.DIAG_NAMES):
            arrays[name] = np.ascontiguousarray(rec[:, c + i])
        arrays["compute_time"] = np.full(rec.shape[0], wall / max(rec.shape[0], 1))
        return arrays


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
