"""The closed loop of :func:`cgactl.control.simulate` for a compiled task list (numba).

The integrators of :mod:`.loop` (zero-order hold; RK4 with the reference at t_k, t_k + dt/2,
t_k + dt) around :func:`.stack_step.stack_step`, recording every step's state, command, pose,
point and line, reference, e_p and e_o, the diagnostics, the null-space dimension and every
task's and monitor's residual.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.control.compiled import layout as lay
from cgactl.control.compiled import reference
from cgactl.control.compiled import stack_step as stack_step_module
from cgactl.control.compiled import task_layout as tl
from cgactl.control.compiled.loop import LoopRun
from cgactl.control.compiled.reference import sample
from cgactl.control.compiled.stack_step import SOURCE_STAMP as STEP_STAMP
from cgactl.control.compiled.stack_step import source_stamp, stack_step
from cgactl.control.compiled.task_form import StackForm

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def _rate_entry(stamp: str) -> Any:
    """One RK4 stage's q̇, a closure over ``stamp`` (see :func:`.stack_step._entry_point`)."""

    @njit(cache=True)
    def _rate(
        chain: FloatArray, stack: FloatArray, rows: FloatArray, order: IntArray, starts: IntArray,
        measured: IntArray, homes: FloatArray, params: FloatArray, t: float, q: FloatArray,
        ref: FloatArray, mats: tuple[FloatArray, ...], cubes: tuple[FloatArray, ...],
        vecs: tuple[FloatArray, ...], out: FloatArray, diag: FloatArray,
    ) -> int:  # fmt: skip  # pragma: no cover - compiled
        _ = stamp  # part of numba's cache key (see stack_step._entry_point)
        code = sample(params, t, ref)
        if code != lay.OK:
            return code
        code = stack_step(chain, stack, rows, order, starts, measured, homes, q, t, ref, mats,
                          cubes, vecs, out, diag, False)  # fmt: skip
        return int(code)

    return _rate


def _entry_point(stamp: str) -> Any:
    """The compiled loop as a closure over ``stamp`` (see :func:`.stack_step._entry_point`; the
    functions it calls are module globals, not closure cells: a dispatcher in a cell would
    change the cache key in every process)."""

    @njit(cache=True)
    def run_task_loop(
        chain: FloatArray, stack: FloatArray, rows: FloatArray, order: IntArray, starts: IntArray,
        measured: IntArray, homes: FloatArray, offsets: IntArray, params: FloatArray,
        q0: FloatArray, dt: float, rk4: bool, mats: tuple[FloatArray, ...],
        cubes: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...], Q: FloatArray, QD: FloatArray,
        POSE: FloatArray, PL: FloatArray, REF: FloatArray, E: FloatArray, DIAG: FloatArray,
        RES: FloatArray,
    ) -> tuple[int, int]:  # fmt: skip  # pragma: no cover - compiled
        """Run ``Q.shape[0]`` samples from q0 (``offsets[i]``: task i's first column of RES).
        Returns (OK, n) or (FAIL_*, failing step)."""
        _ = stamp
        n, dof = Q.shape
        q = q0.copy()
        stage = np.empty(dof)
        s2 = np.empty(dof)
        s3 = np.empty(dof)
        s4 = np.empty(dof)
        ref = np.empty(lay.REF_SIZE)
        scratch = np.empty(tl.DIAG_SIZE)
        residuals = mats[tl.M_RES]
        for k in range(n):
            t = k * dt
            Q[k] = q  # first, so that a failing step leaves its state for the replay
            code = sample(params, t, REF[k])
            if code != lay.OK:
                return code, k
            code = stack_step(chain, stack, rows, order, starts, measured, homes, q, t, REF[k],
                              mats, cubes, vecs, QD[k], DIAG[k], True)  # fmt: skip
            if code != lay.OK:
                return code, k
            POSE[k] = mats[tl.M_POSE]
            PL[k] = vecs[tl.V_PL]
            E[k] = vecs[tl.V_E]
            for i in range(rows.shape[0]):
                for c in range(offsets[i + 1] - offsets[i]):
                    RES[k, offsets[i] + c] = residuals[i, c]
            if k == n - 1:
                break
            s1 = QD[k]
            if not rk4:
                for j in range(dof):
                    q[j] = q[j] + dt * s1[j]
                continue
            half = t + 0.5 * dt
            for j in range(dof):
                stage[j] = q[j] + 0.5 * dt * s1[j]
            code = _rate(chain, stack, rows, order, starts, measured, homes, params, half, stage,
                         ref, mats, cubes, vecs, s2, scratch)  # fmt: skip
            if code != lay.OK:
                return code, k
            for j in range(dof):
                stage[j] = q[j] + 0.5 * dt * s2[j]
            code = _rate(chain, stack, rows, order, starts, measured, homes, params, half, stage,
                         ref, mats, cubes, vecs, s3, scratch)  # fmt: skip
            if code != lay.OK:
                return code, k
            for j in range(dof):
                stage[j] = q[j] + dt * s3[j]
            code = _rate(chain, stack, rows, order, starts, measured, homes, params, t + dt, stage,
                         ref, mats, cubes, vecs, s4, scratch)  # fmt: skip
            if code != lay.OK:
                return code, k
            for j in range(dof):
                q[j] = q[j] + (dt / 6.0) * (s1[j] + 2.0 * s2[j] + 2.0 * s3[j] + s4[j])
        return lay.OK, n

    return run_task_loop


#: SHA-256 of the modules the loop calls into.
SOURCE_STAMP = source_stamp(stack_step_module, reference, lay, tl) + STEP_STAMP
_rate = _rate_entry(SOURCE_STAMP)
run_task_loop = _entry_point(SOURCE_STAMP)


def run(form: StackForm, params: FloatArray, q0: FloatArray, dt: float, n: int,
        integrator: str) -> LoopRun:  # fmt: skip
    """Allocate the records of n samples and run the compiled task-list loop over them."""
    dof = form.dof
    mats, cubes, vecs = form.workspace()
    Q, QD = np.empty((n, dof)), np.empty((n, dof))
    POSE, PL, REF = np.empty((n, 4, 4)), np.empty((n, 9)), np.empty((n, lay.REF_SIZE))
    E, DIAG = np.empty((n, 6)), np.empty((n, tl.DIAG_SIZE))
    RES = np.empty((n, int(form.offsets[-1])))
    start = time.perf_counter()
    code, step = run_task_loop(
        form.chain, form.stack, form.rows, form.order, form.starts, form.measured, form.homes,
        form.offsets, params, np.ascontiguousarray(q0, dtype=np.float64), float(dt),
        integrator == "rk4", mats, cubes, vecs, Q, QD, POSE, PL, REF, E, DIAG, RES,
    )  # fmt: skip
    wall = time.perf_counter() - start
    arrays = {
        "q": Q, "qdot": QD, "pose": POSE,
        "position": np.ascontiguousarray(PL[:, :3]),
        "direction": np.ascontiguousarray(PL[:, 3:6]),
        "ref_position": np.ascontiguousarray(REF[:, lay.R_POS : lay.R_POS + 3]),
        "ref_velocity": np.ascontiguousarray(REF[:, lay.R_VEL : lay.R_VEL + 3]),
        "ref_direction": np.ascontiguousarray(REF[:, lay.R_DIR : lay.R_DIR + 3]),
        "e_p": np.ascontiguousarray(E[:, :3]),
        "e_o": np.ascontiguousarray(E[:, 3:]),
        "compute_time": np.full(n, wall / max(n, 1)),
        "nullspace_dim": np.ascontiguousarray(DIAG[:, tl.D_NULL]),
    }  # fmt: skip
    for i, name in enumerate(lay.DIAG_NAMES):
        arrays[name] = np.ascontiguousarray(DIAG[:, i])
    residuals = {
        name: np.ascontiguousarray(RES[:, form.offsets[i] : form.offsets[i + 1]])
        for i, name in enumerate(form.names)
    }
    return LoopRun(arrays, int(code), int(step), wall, residuals)
