"""The task QP fast path's tasks over a :class:`~cgactl.SerialChain`: cgactl's compiled tasks.

The chain's kinematics, the carried tool entities and every task and monitor
(:func:`cgactl.control.compiled.task_eval.evaluate_task`) evaluated into the work arrays, then
the rows of :mod:`baselines.qp_task_rows`, in one numba call per evaluation (:func:`begin` at
the step's state, :func:`predict` at the exact step's predicted state). :class:`ChainTasks` is
what :class:`baselines.qp_task_fast.TaskQPFastPath` calls.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.task_eval as task_eval
from cgactl.baselines import qp_task_rows as kern
from cgactl.chain.kernels import kinematics_one
from cgactl.chain.result import PackedKinematics
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled import task_layout as tl
from cgactl.control.compiled import work_views
from cgactl.control.compiled.stack_step import SOURCE_STAMP, carry_entity, source_stamp
from cgactl.control.compiled.task_form import StackForm
from cgactl.control.compiled.work_views import workspace_views

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def _entry_point(stamp: str) -> tuple[Any, Any]:
    """:func:`begin` and :func:`predict` as closures over ``stamp``, the SHA-256 of the
    modules they call (numba's on-disk cache keys a function by its own file only; see
    :func:`cgactl.control.compiled.stack_step._entry_point`)."""

    @njit(cache=True)
    def _evaluate(
        chain: FloatArray, stack: FloatArray, rows: FloatArray, which: IntArray, homes: FloatArray,
        q: FloatArray, t: float, ref: FloatArray, mats: tuple[FloatArray, ...],
        cubes: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...],
    ) -> int:  # fmt: skip  # pragma: no cover - compiled
        """Kinematics, the carried entities and the tasks ``which`` at (q, t, ref)."""
        _ = stamp  # part of numba's cache key (see _entry_point)
        pose, JL, Jxw = mats[tl.M_POSE], mats[tl.M_JL], mats[tl.M_JXW]
        pl = vecs[tl.V_PL]
        kinematics_one(chain, q, pose, pl, JL, Jxw)
        if not kern.kinematics_ok(mats, vecs):
            return lay.FAIL_KIN
        if stack[tl.S_POINT] == 1.0:
            carry_entity(chain, q, homes[0], vecs[tl.V_X], mats[tl.M_DX], mats[tl.M_XS])
        if stack[tl.S_LINE] == 1.0:
            carry_entity(chain, q, homes[1], vecs[tl.V_L], mats[tl.M_DL], mats[tl.M_LS])
        RES, FF, JAC, IND, BAS = (mats[tl.M_RES], mats[tl.M_FF], cubes[tl.C_JAC], cubes[tl.C_IND],
                                  cubes[tl.C_BAS])  # fmt: skip
        for i in which:
            code: int = task_eval.evaluate_task(
                rows[i], q, t, ref, pl, JL, Jxw, pose, mats[tl.M_XS], mats[tl.M_LS], vecs[tl.V_E1],
                vecs[tl.V_R1], vecs[tl.V_E2], vecs[tl.V_R2], vecs[tl.V_B], RES[i], JAC[i], FF[i],
                IND[i], BAS[i],
            )  # fmt: skip
            if code != lay.OK:
                return code
        return lay.OK

    @njit(cache=True)
    def begin(
        chain: FloatArray, stack: FloatArray, rows: FloatArray, every: IntArray, order: IntArray,
        homes: FloatArray, ineq: IntArray, rates: FloatArray, box: FloatArray, q: FloatArray,
        t: float, ref: FloatArray, work: FloatArray, table: IntArray, lb: FloatArray,
        ub: FloatArray, Gi: FloatArray, gi: FloatArray, floor: FloatArray, measured: IntArray,
        diag: FloatArray, lev: IntArray, held: IntArray, eps: float, qdot: FloatArray,
        P: FloatArray, p: FloatArray, Px: FloatArray, lo: FloatArray, hi: FloatArray,
        Ax: FloatArray, Gk: FloatArray,
    ) -> int:  # fmt: skip  # pragma: no cover - compiled
        """Every task (``every``) evaluated at (q, t, ref) into the workspace (``work`` and its
        view table), then :func:`~baselines.qp_task_rows.rows_and_diagnostics`. Returns OK or
        a FAIL_* code."""
        _ = stamp
        mats, cubes, vecs = workspace_views(work, table)
        for j in range(q.shape[0]):
            if not math.isfinite(q[j]):
                return lay.FAIL_Q
        code = _evaluate(chain, stack, rows, every, homes, q, t, ref, mats, cubes, vecs)
        if code != lay.OK:
            return code
        return kern.rows_and_diagnostics(rows, order, ineq, rates, box, q, mats, cubes, vecs, lb,
                                         ub, Gi, gi, floor, stack, measured, ref, diag, lev, held,
                                         eps, qdot, P, p, Px, lo, hi, Ax, Gk)  # fmt: skip

    @njit(cache=True)
    def predict(
        chain: FloatArray, stack: FloatArray, rows: FloatArray, ineq: IntArray, homes: FloatArray,
        q: FloatArray, qdot: FloatArray, dt: float, t_next: float, ref: FloatArray,
        floor: FloatArray, mats: tuple[FloatArray, ...], cubes: tuple[FloatArray, ...],
        vecs: tuple[FloatArray, ...], Gi: FloatArray, gi: FloatArray, c: FloatArray,
    ) -> int:  # fmt: skip  # pragma: no cover - compiled
        """The inequalities evaluated at ``q + dt q̇`` and ``t_next`` (in the separate work arrays),
        then :func:`~baselines.qp_task_rows.ahead_rows`."""
        _ = stamp
        n = q.shape[0]
        q_next = np.empty(n)
        for j in range(n):
            q_next[j] = q[j] + dt * qdot[j]
        code = _evaluate(chain, stack, rows, ineq, homes, q_next, t_next, ref, mats, cubes, vecs)
        if code != lay.OK:
            return code
        return kern.ahead_rows(ineq, qdot, dt, floor, mats, cubes, vecs, Gi, gi, c)

    return begin, predict


#: SHA-256 of the modules the kernels call into (the task evaluation's, the QP rows', the views').
STAMP = SOURCE_STAMP + source_stamp(kern, work_views)
begin, predict = _entry_point(STAMP)


class ChainTasks:
    """The tasks of a TaskQPController over a SerialChain (``owner``: its packed data) for
    :class:`~baselines.qp_task_fast.TaskQPFastPath`: the work arrays of the step (with the
    answer ``qdot`` and the diagnostics ``diag``, views of one buffer ``work``) and of the
    predicted state, :meth:`begin`, :meth:`predict` and the step's :meth:`kinematics`."""

    def __init__(self, form: StackForm, owner: FloatArray) -> None:
        self.form = form
        self.owner = owner
        ws = form.workspace((form.dof, tl.DIAG_SIZE))
        self.work, self.mats, self.cubes, self.vecs = ws.work, ws.mats, ws.cubes, ws.vecs
        self.table, self.packed = ws.table, ws.kinematics  # the packed kinematics' run
        self.qdot, self.diag = ws.extras
        self.ahead = form.workspace()[1:4]
        self.every = np.arange(len(form.names), dtype=np.int64)

    def bind(self, b: kern.LevelBuffers) -> None:
        """Take b's arrays for every later call (they are allocated once: the arguments of
        :func:`begin` and :func:`predict` around q and t are built here, not per step)."""
        f = self.form
        self.b = b
        self._begin = (f.chain, f.stack, f.rows, self.every, f.order, f.homes, b.ineq, b.rates,
                       b.box)  # fmt: skip
        self._begun = (b.ref, self.work, self.table, b.lb, b.ub, b.Gi, b.gi, b.floor, f.measured,
                       self.diag, b.lev, b.held, b.eps, b.qdot, b.P, b.p, b.Px, b.lo, b.hi, b.Ax,
                       b.Gk)  # fmt: skip

    def begin(self, q: FloatArray, t: float) -> int:
        """The tasks, rows, diagnostics and first level's QP at (q, t, the bound buffers'
        ``ref``) into their arrays and ``diag`` (:func:`begin`)."""
        return int(begin(*self._begin, q, t, *self._begun))

    def predict(self, q: FloatArray, dt: float, t_next: float) -> int:
        """The exact step's check at ``q + dt b.qdot`` and ``t_next`` (:func:`predict`)."""
        f, b = self.form, self.b
        return int(predict(f.chain, f.stack, f.rows, b.ineq, f.homes, q, b.qdot, dt, t_next,
                           b.ref, b.floor, *self.ahead, b.Gi, b.gi, b.c))  # fmt: skip

    def kinematics(self) -> PackedKinematics:
        """The step's kinematics (a copy) as the chain's ``kinematics(q)`` returns them."""
        return PackedKinematics.wrap(self.packed.copy(), self.owner)
