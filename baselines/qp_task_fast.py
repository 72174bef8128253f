"""The fast path of :class:`baselines.qp_tasks.TaskQPController` (and so of
:class:`baselines.qp.QPController`, the same controller over a law's task list): compiled tasks
and level QPs.

For a :class:`~cgactl.control.tasks.TaskStack` with a compiled form and the ``osqp`` or ``daqp``
backend, over a :class:`~cgactl.SerialChain` (cgactl's compiled tasks,
:mod:`baselines.qp_task_chain`) or a provider with a ``task_feed`` hook (Pinocchio's fill and
the compiled Euclidean twins, :mod:`baselines.qp_task_feed`), one step is a handful of calls:
one numba call evaluates the tasks and builds the levels' rows, the box, the inequality rows,
the diagnostics and the first level's QP (:func:`baselines.qp_task_rows.rows_and_diagnostics`);
each lower level's QP is one numba call more; the backend solves each level (daqp, or the
controller's own persistent, warm-started OSQP problems with the exact re-solve on OSQP's active
set: ``controller.qps``); the exact step's check at the predicted state is one call. No task
object is evaluated and no matrix is built in Python. :meth:`TaskQPFastPath.step` and
:meth:`~TaskQPFastPath.velocity` return what the Python path returns, built by the public task
step's :class:`~cgactl.control.compiled.outputs.TaskOutputs` from one copy of the step's buffer;
:meth:`~TaskQPFastPath.run` is a whole zero-order-hold closed loop recording into preallocated
arrays (path ``"compiled-step"``: the loop of :mod:`cgactl.control.compiled.integrate` around
the compiled calls and the solver). Anything the fast path cannot take as it is (other inputs, a
step whose compiled evaluation fails) is handed back to the Python path, which raises its
specific errors; a solver failure raises the Python path's :class:`QPSolveError`.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines import qp_task_rows as kern
from cgactl.baselines.errors import QPSolveError
from cgactl.baselines.qp_constrained import ConstrainedQP
from cgactl.baselines.qp_task_chain import ChainTasks
from cgactl.baselines.qp_task_feed import FedTasks, fed_tasks
from cgactl.chain.result import PackedKinematics
from cgactl.chain.serial_chain import SerialChain
from cgactl.control import ControlOutput
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled import task_layout as tl
from cgactl.control.compiled.integrate import LoopForm, LoopRun, run_form
from cgactl.control.compiled.outputs import TaskOutputs
from cgactl.control.compiled.reference import load_sample, reference_params, sample
from cgactl.control.compiled.task_form import StackForm, list_form, solve_rows, task_list_form
from cgactl.control.compiled.task_loop import task_arrays
from cgactl.control.controller import control_output
from cgactl.control.references import ReferenceSample
from cgactl.errors import CgaError, SimulationError

if TYPE_CHECKING:
    from cgactl.control import SolveInfo

FloatArray = NDArray[np.float64]
_ND, _F64 = np.ndarray, np.dtype(np.float64)
#: who evaluates the tasks: cgactl's compiled tasks over a SerialChain or a provider's feed
Tasks = ChainTasks | FedTasks
#: backends the fast path calls directly
SOLVERS = ("osqp", "daqp")


class TaskQPOwner(Protocol):
    """What the fast path reads of its :class:`~baselines.qp_tasks.TaskQPController` (public
    attributes; ``corrections`` it counts up)."""

    kinematics: Any
    law: Any
    lower: FloatArray
    upper: FloatArray
    velocity_limit: FloatArray
    dt: float
    exact: bool
    corrections: int
    inequalities: list[int]
    rates: FloatArray
    task_names: tuple[str, ...]
    all_tasks: tuple[Any, ...]
    reference_offsets: tuple[int, int]
    solver: str
    regularization: float

    @property
    def dof(self) -> int: ...

    def level_qps(self, sizes: list[int], inequalities: int) -> list[ConstrainedQP]: ...

    def python_step(self, t: float, q: Any, ref: ReferenceSample) -> ControlOutput: ...


class TaskQPFastPath:
    """Buffers and calls of the fast path of one TaskQPController (:func:`fast_path`)."""

    def __init__(self, controller: TaskQPOwner, form: StackForm, tasks: Tasks,
                 buffers: kern.LevelBuffers) -> None:  # fmt: skip
        self.controller = controller
        self.form = form
        self.tasks = tasks
        self.buf = b = buffers
        self.n = controller.dof
        self.mats, self.cubes, self.vecs, self.ref = tasks.mats, tasks.cubes, tasks.vecs, b.ref
        self.ineq = b.ineq
        sizes = [
            sum(solve_rows(form.rows[i]) for i in level) for level in controller.law.levels
        ]  # fmt: skip
        self.sizes = sizes
        b.levels(np.array(sizes, dtype=np.int64), controller.regularization)
        b.qdot = self.qdot = tasks.qdot  # the answer and the diagnostics in the tasks' buffer
        tasks.bind(b)
        self.diag = tasks.diag
        self.outputs = TaskOutputs(form, tasks.work, tasks.mats, tasks.cubes, tasks.vecs,
                                   tasks.qdot, tasks.diag)  # fmt: skip

    # ------------------------------------------------------------------ one step
    def _cascade(self, assembled: bool = False) -> int:
        """The level QPs in priority order (``TaskQPController._cascade``) into ``qdot``: each
        assembled compiled (the first already, when ``assembled``: by the tasks' ``begin``),
        solved and refined by the Python path's ``solve_rows``."""
        b, n = self.buf, self.n
        qps = self.controller.level_qps(self.sizes[:-1], self.ineq.size)
        P, p, Px, lo, hi, Ax, Gk = b.P, b.p, b.Px, b.lo, b.hi, b.Ax, b.Gk
        JA, VA = self.mats[tl.M_JA], self.vecs[tl.V_VA]
        for k, qp in enumerate(qps):
            if k > 0 or not assembled:
                code = kern.assemble(k, b.lev, b.held, JA, VA, b.Gi, b.gi, b.lb, b.ub, b.qdot,
                                     b.eps, P, p, Px, lo, hi, Ax, Gk)  # fmt: skip
                if code != lay.OK:
                    return int(code)
            m = qp.m
            x = qp.solve_rows(P, p, Gk[:m], lo[: n + m], hi[: n + m], Ax[: (m + 1) * n], Px)
            np.minimum(np.maximum(x, b.lb), b.ub, out=b.qdot)
        return lay.OK

    def _solve(self, q: FloatArray, t: float) -> int:
        """The step at (q, t, the reference sample in ``ref``): q̇ into ``qdot``, the tasks and
        diagnostics in the buffers. Returns OK or a failure code (the Python path then takes
        the step); raises QPSolveError as the Python path does."""
        c = self.controller
        code = self.tasks.begin(q, t)
        if code != lay.OK:
            return int(code)
        code = self._cascade(assembled=True)
        if code != lay.OK:
            return code
        if c.exact and self.ineq.size:
            for _ in range(kern.MAX_CORRECTIONS + 1):
                code = self.tasks.predict(q, c.dt, t + c.dt)
                if code == lay.OK:
                    break
                if code != kern.AGAIN:
                    return int(code)
                c.corrections += 1
                code = self._cascade()
                if code != lay.OK:
                    return code
            else:
                raise QPSolveError(
                    c.solver, "exact step did not converge",
                    {"q": q, "qdot": self.qdot.copy(), "c": self.buf.c.copy()},
                    f"the inequalities stay {float(-self.buf.c.min()):.3g} below the damper after "
                    f"{kern.MAX_CORRECTIONS} corrections",
                )  # fmt: skip
        return lay.OK

    def _take(self, q: Any, ref: Any) -> float | None:
        """Solve the step for (q, ref): its wall time [s], or None (the Python path takes it)."""
        if type(q) is not _ND or q.dtype is not _F64 or q.shape != (self.n,):
            return None
        if type(ref) is not ReferenceSample:
            return None
        load_sample(ref, self.ref)
        start = time.perf_counter()
        if self._solve(q, float(ref.t)) != lay.OK:
            return None
        return time.perf_counter() - start

    def step(self, t: float, q: Any, ref: Any) -> ControlOutput | None:
        """``controller.step(t, q, ref)``, or None (then the Python path takes the step)."""
        elapsed = self._take(q, ref)
        if elapsed is None:
            return None
        qdot = self.qdot
        if not math.isfinite(qdot @ qdot):  # control_output raises the Python path's error
            c = self.controller
            info = self.outputs.info(self.outputs.copy(), ref)
            return control_output(t, self.qdot.copy(), self.tasks.kinematics(), info,
                                  c.law.h_measure, elapsed, nullspace=True)  # fmt: skip
        return self.outputs.output(self.outputs.copy(), elapsed, ref)

    def velocity(self, q: Any, ref: Any) -> tuple[FloatArray, PackedKinematics, SolveInfo] | None:
        """``controller.velocity(q, ref)``, or None (then the Python path takes it)."""
        if self._take(q, ref) is None:
            return None
        copy = self.outputs.copy()
        return copy[: self.n], self.tasks.kinematics(), self.outputs.info(copy, ref)

    # ------------------------------------------------------------------ a closed loop
    def run(
        self, reference: Any, q0: FloatArray, dt: float, n: int, integrator: str
    ) -> LoopRun | None:
        """The zero-order-hold loop of :func:`cgactl.control.simulate` for n samples, or None
        (RK4, or a reference without a compiled form: the Python loop runs). A step the
        compiled calls cannot take is taken by the Python path (which raises its errors as
        :class:`SimulationError` naming the step)."""
        if integrator != "zoh":
            return None
        params = reference_params(reference)
        if params is None:
            return None
        f, dof = self.form, self.n
        Q, QD = np.empty((n, dof)), np.empty((n, dof))
        POSE, PL, REF = np.empty((n, 4, 4)), np.empty((n, 9)), np.empty((n, lay.REF_SIZE))
        E, DIAG = np.empty((n, 6)), np.empty((n, tl.DIAG_SIZE))
        RES = np.empty((n, int(f.offsets[-1])))
        mats, vecs = self.mats, self.vecs
        times, clock = np.zeros(n), time.perf_counter

        def step(_: Any, t: float, q: FloatArray, qdot: FloatArray, k: int, record: bool) -> int:
            tic = clock()
            Q[k] = q
            code = sample(params, t, self.ref)
            REF[k] = self.ref
            if code == lay.OK:
                try:
                    code = self._solve(Q[k], t)
                except QPSolveError as exc:
                    raise SimulationError(k, t, str(exc)) from exc
            if code != lay.OK:
                self._replay(reference, k, t, Q[k], QD[k], POSE[k], PL[k], REF[k], E[k], DIAG[k],
                             RES[k])  # fmt: skip
            else:
                QD[k] = self.qdot
                POSE[k] = mats[tl.M_POSE]
                PL[k] = vecs[tl.V_PL]
                E[k] = vecs[tl.V_E]
                DIAG[k] = self.diag
                res = mats[tl.M_RES]
                for i in range(len(f.names)):
                    a, b = f.offsets[i], f.offsets[i + 1]
                    RES[k, a:b] = res[i, : b - a]
            qdot[:] = QD[k]
            times[k] = clock() - tic
            return lay.OK

        def finish(code: int, k: int, wall: float) -> LoopRun:
            recs = (Q, QD, POSE, PL, REF, E, DIAG, RES)
            arrays, residuals = task_arrays(f, recs, times)
            return LoopRun(arrays, code, k, wall, residuals, path="compiled-step")

        return run_form(LoopForm(step, None, finish), q0, dt, n, integrator)

    def _replay(self, reference: Any, k: int, t: float, q: FloatArray, *rows: FloatArray) -> None:
        """Step k through the Python path: its errors as SimulationError, else its output
        recorded into the rows ``(qdot, pose, point/line, ref, errors, diagnostics, residuals)``."""
        try:
            ref = reference.sample(t)
            out = self.controller.python_step(t, q, ref)
        except (CgaError, np.linalg.LinAlgError) as exc:
            raise SimulationError(k, t, str(exc)) from exc
        qd, pose, pl, rref, e, diag, res = rows
        qd[:], pose[:], pl[:3], pl[3:6] = out.qdot, out.pose, out.position, out.direction
        pl[6:] = np.nan  # the line's moment is not recorded
        load_sample(ref, rref)
        e[:3], e[3:] = out.e_p, out.e_o
        diag[:] = [out.V_p, out.V_o, out.alpha, out.h, out.manipulability, out.sigma_min,
                   out.condition, out.nullspace_dim]  # fmt: skip
        res[:] = np.concatenate([np.ravel(r) for r in out.residuals.values()])


def fast_path(controller: TaskQPOwner) -> TaskQPFastPath | str:
    """The fast path of a TaskQPController, or why it has none: its backend must be one of
    SOLVERS, its stack have a compiled form and its kinematics be a SerialChain (the compiled
    CGA tasks, :mod:`baselines.qp_task_chain`) or offer a ``task_feed`` hook (Pinocchio's
    compiled twins, :mod:`baselines.qp_task_feed`)."""
    if controller.solver not in SOLVERS:
        return f"the QP backend {controller.solver!r} has no fast path (only {', '.join(SOLVERS)})"
    kin, law, offsets = controller.kinematics, controller.law, controller.reference_offsets
    limits = (controller.lower, controller.upper, controller.velocity_limit, controller.dt)
    buffers = kern.LevelBuffers(np.array(controller.inequalities, dtype=np.int64),
                                np.asarray(controller.rates, dtype=np.float64), limits)  # fmt: skip
    tasks: Tasks | str
    if type(kin) is SerialChain:
        form = task_list_form(kin, law, offsets, pinv_solved=False)
        if isinstance(form, str):
            return form
        tasks = ChainTasks(form, kin.packed)
    elif callable(getattr(kin, "task_feed", None)):
        form = list_form(law, offsets, controller.dof, pinv_solved=False)
        if isinstance(form, str):
            return form
        inequalities = [law.tasks[i] for i in controller.inequalities]
        tasks = fed_tasks(kin, controller.all_tasks, inequalities, form, buffers.ref)
    else:
        return f"its kinematics {type(kin).__name__} is not a SerialChain and has no task_feed hook"
    if isinstance(tasks, str):
        return tasks
    return TaskQPFastPath(controller, form, tasks, buffers)
