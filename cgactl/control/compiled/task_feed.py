"""The compiled step of a :class:`~cgactl.control.tasks.TaskController` over a kinematics
provider numba cannot call (Pinocchio), as :mod:`.feed` is for the tracking controller: the
loop stays in Python and each evaluation is the compiled reference sample, the provider's own
calls (its kinematics and the values of its tasks) and one compiled call for the rest (the
level solve and diagnostics of :func:`.stack_solve.solve_stack`, the record of the sample and
the integrator's update). ``SimulationResult.path`` is then ``"compiled-step"``.

The hook, on the provider: ``task_feed(tasks, max_dim, kinematics, values, ref)`` returns a
callable ``fill(q, t)`` that writes the provider's ``kinematics(q)`` at chain coordinates q
``(dof,)`` into the packed buffer ``kinematics`` (:class:`~cgactl.chain.result.PackedKinematics`
layout) and what its ``evaluate_task(task, state)`` hook gives for every task (tasks then
monitors) at time t [s] and the reference sample in ``ref`` (layout R_*) into ``values`` =
[residuals (n, m) | feed-forwards (n, m) | Jacobians (n, m, dof) | independent rows (n, m, dof)
| bases (n, 2, m)], m = ``max_dim``, row-major; or returns a string saying why it cannot (then
the Python loop runs, and says so in ``SimulationResult.path_reason``).
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.chain.kernels import packed_size
from cgactl.chain.serial_chain import SerialChain
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled import linalg, reference, stack_solve, step
from cgactl.control.compiled import task_layout as tl
from cgactl.control.compiled.loop import LoopRun
from cgactl.control.compiled.reference import PARAMS_SIZE, sample
from cgactl.control.compiled.stack_solve import solve_stack
from cgactl.control.compiled.stack_step import source_stamp
from cgactl.control.compiled.step import _finite
from cgactl.control.compiled.task_form import StackForm, list_form
from cgactl.control.tasks import TaskController
from cgactl.errors import CgaError, SimulationError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
PATH = "compiled-step"
N_MATS, N_CUBES, N_VECS = 20, 3, 15  # task_layout.workspace
#: view-table rows of the fixed parts, after the workspace's
F_STACK, F_ROWS, F_PARAMS, F_Q, F_QS, F_S, F_REF, F_DIAG = range(38, 46)
#: rows of the integer table ``ints``: order, starts, measured, offsets (offset, length)
I_ORDER, I_STARTS, I_MEASURED, I_OFFSETS = range(4)


@dataclass(frozen=True)
class TaskFeedForm:
    """A task list whose solve compiles (``form``: no chain of its own), its tasks then
    monitors and its provider."""

    form: StackForm
    tasks: tuple[Any, ...]
    provider: Any


def task_feed_form(controller: Any) -> TaskFeedForm | str | None:
    """The feed form of a task-list ``controller``, why it has none, or None when this path
    does not apply (not a TaskController, a SerialChain, or no ``task_feed`` hook)."""
    if type(controller) is not TaskController:
        return None
    kin = controller.kinematics
    if type(kin) is SerialChain or not callable(getattr(kin, "task_feed", None)):
        return None
    if controller._hook is None:
        return f"{type(kin).__name__} has a task_feed hook but no evaluate_task hook"
    form = list_form(controller.law, controller._offsets, int(kin.dof))
    if isinstance(form, str):
        return form
    stack = controller.law
    return TaskFeedForm(form, (*stack.tasks, *stack.monitors), kin)


def _layout(form: StackForm) -> tuple[FloatArray, IntArray, IntArray, int, int, int]:
    """The flat buffer of one run and its view table (offset, d0, d1, d2): the workspace's
    matrices, cubes and vectors (:func:`.task_layout.workspace`), then the fixed parts (rows
    ``F_*``). The packed kinematics (M_POSE, V_PL, M_JXW, M_JL) and the task values (M_RES,
    M_FF, C_JAC, C_IND, C_BAS) are each one contiguous block. Returns (buffer, table, ints,
    kinematics offset, values offset, values size)."""
    dof = form.dof
    mats, cubes, vecs = form.workspace()
    fixed = [form.stack, form.rows, np.zeros(PARAMS_SIZE), np.zeros(dof), np.zeros(dof),
             np.zeros((4, dof)), np.zeros(lay.REF_SIZE), np.zeros(tl.DIAG_SIZE)]  # fmt: skip
    arrays = [*mats, *cubes, *vecs, *fixed]
    kin_at = sum(a.size for a in fixed)
    values_at = kin_at + packed_size(dof)
    placed = {tl.M_POSE: kin_at, N_MATS + N_CUBES + tl.V_PL: kin_at + 16,
              tl.M_JXW: kin_at + 25, tl.M_JL: kin_at + 25 + 6 * dof}  # fmt: skip
    at = values_at
    for i in (tl.M_RES, tl.M_FF, N_MATS + tl.C_JAC, N_MATS + tl.C_IND, N_MATS + tl.C_BAS):
        placed[i], at = at, at + arrays[i].size
    size = at - values_at
    start = 0
    for i in range(N_MATS + N_CUBES + N_VECS, len(arrays)):
        placed[i], start = start, start + arrays[i].size
    for i, a in enumerate(arrays):
        if i not in placed:
            placed[i], at = at, at + a.size
    table = np.zeros((len(arrays), 4), dtype=np.int64)
    buffer = np.zeros(at)
    for i, a in enumerate(arrays):
        shape = (*a.shape, 1, 1)[:3] if a.ndim < 3 else a.shape
        table[i] = (placed[i], *shape)
        buffer[placed[i] : placed[i] + a.size] = a.ravel()
    head: list[int] = []
    body: list[int] = []
    for part in (form.order, form.starts, form.measured, form.offsets):
        head += [8 + len(body), int(part.size)]
        body += [int(v) for v in part]
    ints = np.array(head + body, dtype=np.int64)
    return buffer, table, ints, kin_at, values_at, size


@njit(cache=True)
def _m(work: FloatArray, t: IntArray, i: int) -> FloatArray:  # pragma: no cover - compiled
    return work[t[i, 0] : t[i, 0] + t[i, 1] * t[i, 2]].reshape((t[i, 1], t[i, 2]))


@njit(cache=True)
def _c(work: FloatArray, t: IntArray, i: int) -> FloatArray:  # pragma: no cover - compiled
    size = t[i, 1] * t[i, 2] * t[i, 3]
    return work[t[i, 0] : t[i, 0] + size].reshape((t[i, 1], t[i, 2], t[i, 3]))


@njit(cache=True)
def _v(work: FloatArray, t: IntArray, i: int) -> FloatArray:  # pragma: no cover - compiled
    return work[t[i, 0] : t[i, 0] + t[i, 1]]


@njit(cache=True)
def _i(ints: IntArray, i: int) -> IntArray:  # pragma: no cover - compiled
    return ints[ints[2 * i] : ints[2 * i] + ints[2 * i + 1]]


@njit(cache=True)
def _views(w: FloatArray, t: IntArray) -> tuple[Any, Any, Any]:  # pragma: no cover - compiled
    """The workspace of :func:`.task_layout.workspace` as views of ``w``."""
    mats = (
        _m(w, t, 0), _m(w, t, 1), _m(w, t, 2), _m(w, t, 3), _m(w, t, 4), _m(w, t, 5),
        _m(w, t, 6), _m(w, t, 7), _m(w, t, 8), _m(w, t, 9), _m(w, t, 10), _m(w, t, 11),
        _m(w, t, 12), _m(w, t, 13), _m(w, t, 14), _m(w, t, 15), _m(w, t, 16), _m(w, t, 17),
        _m(w, t, 18), _m(w, t, 19),
    )  # fmt: skip
    cubes = (_c(w, t, 20), _c(w, t, 21), _c(w, t, 22))
    vecs = (
        _v(w, t, 23), _v(w, t, 24), _v(w, t, 25), _v(w, t, 26), _v(w, t, 27), _v(w, t, 28),
        _v(w, t, 29), _v(w, t, 30), _v(w, t, 31), _v(w, t, 32), _v(w, t, 33), _v(w, t, 34),
        _v(w, t, 35), _v(w, t, 36), _v(w, t, 37),
    )  # fmt: skip
    return mats, cubes, vecs


def _entry_point(stamp: str) -> Any:
    """:func:`prepare` and :func:`task_feed_step` as closures over ``stamp`` (see
    :func:`.stack_step._entry_point`: a change in a module they call compiles them afresh)."""

    @njit(cache=True)
    def prepare(work: FloatArray, table: IntArray, t: float) -> int:  # pragma: no cover
        """The reference sample at t [s] into the step's reference slot; OK or FAIL_REF."""
        _ = stamp  # part of numba's cache key (see stack_step._entry_point)
        return int(sample(_v(work, table, F_PARAMS), t, _v(work, table, F_REF)))

    @njit(cache=True)
    def task_feed_step(
        work: FloatArray, table: IntArray, ints: IntArray, rec: FloatArray, k: int, stage: int,
        dt: float, rk4: bool,
    ) -> int:  # fmt: skip  # pragma: no cover - compiled
        """One evaluation of the task list on the kinematics and task values the provider wrote
        into ``work`` (the reference sampled by :func:`prepare`), as :func:`.feed.feed_step`:
        ``stage`` 0 records sample k (q, q̇, pose, point and line, reference, e_p and e_o, the
        diagnostics and null-space dimension, every task's residual) and advances q (zoh) or
        starts RK4; stages 1-3 are the RK4 stages at qs. Returns layout.OK or a FAIL_* code."""
        _ = stamp
        mats, cubes, vecs = _views(work, table)
        stack, rows = _v(work, table, F_STACK), _m(work, table, F_ROWS)
        q, qs, S = _v(work, table, F_Q), _v(work, table, F_QS), _m(work, table, F_S)
        ref = _v(work, table, F_REF)
        order, starts = _i(ints, I_ORDER), _i(ints, I_STARTS)
        measured, offsets = _i(ints, I_MEASURED), _i(ints, I_OFFSETS)
        dof = q.shape[0]
        state = q if stage == 0 else qs
        for j in range(dof):
            if not math.isfinite(state[j]):
                return lay.FAIL_Q
        pl = vecs[tl.V_PL]
        for i in range(9):
            if not math.isfinite(pl[i]):
                return lay.FAIL_KIN
        if not (_finite(mats[tl.M_JXW], 6) and _finite(mats[tl.M_JL], 6)):
            return lay.FAIL_KIN
        if stage > 0:
            code = solve_stack(stack, rows, order, starts, measured, ref, mats, cubes, vecs,
                               S[stage], _v(work, table, F_DIAG), False)  # fmt: skip
            if code != lay.OK:
                return code
            for j in range(dof):
                if stage == 1:
                    qs[j] = q[j] + 0.5 * dt * S[1, j]
                elif stage == 2:
                    qs[j] = q[j] + dt * S[2, j]
                else:
                    q[j] = q[j] + (dt / 6.0) * (S[0, j] + 2.0 * S[1, j] + 2.0 * S[2, j] + S[3, j])
            return lay.OK
        row = rec[k]
        o_pose = 2 * dof
        o_ref = o_pose + 25
        o_e = o_ref + lay.REF_SIZE
        o_diag = o_e + 6
        o_res = o_diag + tl.DIAG_SIZE
        for j in range(dof):
            row[j] = q[j]
        qdot = row[dof : 2 * dof]
        code = solve_stack(stack, rows, order, starts, measured, ref, mats, cubes, vecs, qdot,
                           row[o_diag : o_diag + tl.DIAG_SIZE], True)  # fmt: skip
        if code != lay.OK:
            return code
        pose, E, RES = mats[tl.M_POSE], vecs[tl.V_E], mats[tl.M_RES]
        for a in range(4):
            for b in range(4):
                row[o_pose + 4 * a + b] = pose[a, b]
        for i in range(9):
            row[o_pose + 16 + i] = pl[i]
        for i in range(lay.REF_SIZE):
            row[o_ref + i] = ref[i]
        for i in range(6):
            row[o_e + i] = E[i]
        for i in range(rows.shape[0]):
            for c in range(offsets[i + 1] - offsets[i]):
                row[o_res + offsets[i] + c] = RES[i, c]
        if k == rec.shape[0] - 1:
            return lay.OK
        for j in range(dof):
            S[0, j] = qdot[j]
            if rk4:
                qs[j] = q[j] + 0.5 * dt * qdot[j]
            else:
                q[j] = q[j] + dt * qdot[j]
        return lay.OK

    return prepare, task_feed_step


#: SHA-256 of the modules the step calls into.
SOURCE_STAMP = source_stamp(stack_solve, reference, linalg, step, lay, tl)
prepare, task_feed_step = _entry_point(SOURCE_STAMP)


def _arrays(form: StackForm, rec: FloatArray, times: FloatArray) -> tuple[dict[str, Any], Any]:
    """The record array as ``SimulationResult`` fields and the residuals by task name."""
    dof, n = form.dof, rec.shape[0]
    cuts = np.cumsum([0, dof, dof, 16, 9, lay.REF_SIZE, 6, tl.DIAG_SIZE])
    Q, QD, POSE, PL, REF, E, DIAG = (np.ascontiguousarray(rec[:, a:b])
                                     for a, b in itertools.pairwise(cuts))  # fmt: skip
    arrays = {
        "q": Q, "qdot": QD, "pose": POSE.reshape(n, 4, 4),
        "position": np.ascontiguousarray(PL[:, :3]),
        "direction": np.ascontiguousarray(PL[:, 3:6]),
        "ref_position": np.ascontiguousarray(REF[:, lay.R_POS : lay.R_POS + 3]),
        "ref_velocity": np.ascontiguousarray(REF[:, lay.R_VEL : lay.R_VEL + 3]),
        "ref_direction": np.ascontiguousarray(REF[:, lay.R_DIR : lay.R_DIR + 3]),
        "e_p": np.ascontiguousarray(E[:, :3]), "e_o": np.ascontiguousarray(E[:, 3:]),
        "compute_time": times, "nullspace_dim": np.ascontiguousarray(DIAG[:, tl.D_NULL]),
    }  # fmt: skip
    for i, name in enumerate(lay.DIAG_NAMES):
        arrays[name] = np.ascontiguousarray(DIAG[:, i])
    o = int(cuts[-1])
    residuals = {
        name: np.ascontiguousarray(rec[:, o + form.offsets[i] : o + form.offsets[i + 1]])
        for i, name in enumerate(form.names)
    }
    return arrays, residuals


def run(fed: TaskFeedForm, params: FloatArray, q0: FloatArray, dt: float, n: int,
        integrator: str) -> LoopRun | str:  # fmt: skip
    """Run n samples with the provider's fill and :func:`task_feed_step` per evaluation, or
    say why not (the provider's ``task_feed`` declined).

    ``compute_time`` is each step's wall time (reference samples, fills and compiled calls,
    RK4 stages included).

    Raises:
        SimulationError: the provider's fill raised a CgaError (names the step).
    """
    form = fed.form
    dof = form.dof
    work, table, ints, kin_at, values_at, size = _layout(form)
    fill = fed.provider.task_feed(
        fed.tasks,
        form.max_dim,
        work[kin_at : kin_at + packed_size(dof)],
        work[values_at : values_at + size],
        work[table[F_REF, 0] : table[F_REF, 0] + lay.REF_SIZE],
    )
    if isinstance(fill, str):
        return fill
    work[table[F_PARAMS, 0] : table[F_PARAMS, 0] + PARAMS_SIZE] = params
    q = work[table[F_Q, 0] : table[F_Q, 0] + dof]
    qs = work[table[F_QS, 0] : table[F_QS, 0] + dof]
    q[:] = q0
    width = 2 * dof + 25 + lay.REF_SIZE + 6 + tl.DIAG_SIZE + int(form.offsets[-1])
    rec = np.zeros((n, width))
    times = np.zeros(n)
    rk4 = integrator == "rk4"
    dt = float(dt)
    clock = time.perf_counter
    start = clock()
    code, k = lay.OK, 0
    for k in range(n):
        tic = clock()
        t = k * dt
        try:
            code = prepare(work, table, t)
            if code == lay.OK:
                fill(q, t)
                code = task_feed_step(work, table, ints, rec, k, 0, dt, rk4)
            if rk4 and code == lay.OK and k < n - 1:
                for stage, at in ((1, t + 0.5 * dt), (2, t + 0.5 * dt), (3, t + dt)):
                    code = prepare(work, table, at)
                    if code != lay.OK:
                        break
                    fill(qs, at)
                    code = task_feed_step(work, table, ints, rec, k, stage, dt, rk4)
                    if code != lay.OK:
                        break
        except CgaError as exc:
            raise SimulationError(k, t, str(exc)) from exc
        times[k] = clock() - tic
        if code != lay.OK:
            rec[k, :dof] = q  # the failing step's state, for the replay
            break
    wall = clock() - start
    arrays, residuals = _arrays(form, rec, times)
    step = n if code == lay.OK else k
    return LoopRun(arrays, int(code), step, wall, residuals, path=PATH)
