"""Compiled IK to geometric primitives: the damped least-squares iteration of
:mod:`cgactl.ik.kernels` on the stacked residuals of a task list (numba).

The tasks are the packed rows of :mod:`cgactl.control.compiled.task_layout`, evaluated in the
algebra by :func:`cgactl.control.compiled.task_eval.evaluate_task` (the same arithmetic as the
task objects' ``evaluate``) on the chain's kinematics and carried tool entities. With the
stacked residual ``r(q)`` (each task's ``dim`` rows, in its units) and its Jacobian ``J = ∂r/∂q``
each iteration solves ``(Jᵀ J + λ I) dq = −Jᵀ r`` (:func:`~cgactl.ik.kernels.damped_step`, the
same limit pinning, damping schedule :func:`~cgactl.ik.kernels.schedule` and restarts as
the pose IK). Only the residual rows are
constrained: the directions the tasks leave free stay free (no pose is invented). An attempt
converges when every residual row is within the tolerance; a configuration at which a task
cannot be evaluated (the tool point at a sphere's centre) is refused like a step that does not
lower ``|r|²``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.task_eval as task_eval
from cgactl.chain.kernels import kinematics_one
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled import stack_step
from cgactl.control.compiled import task_layout as tl
from cgactl.control.compiled.stack_step import SOURCE_STAMP, carry_entity, source_stamp
from cgactl.ik import kernels as ik
from cgactl.ik.kernels import (
    clamp,
    damping,
    damping_floor,
    limited_step,
    predicted_drop,
    schedule,
)

FloatArray = NDArray[np.float64]


@njit(cache=True)
def _within(r: FloatArray, tolerance: float) -> bool:  # pragma: no cover - compiled
    for k in range(r.shape[0]):  # noqa: SIM110 - a loop, not a generator, in compiled code
        if not abs(r[k]) <= tolerance:
            return False
    return True


def _entry_point(stamp: str) -> Any:
    """The kernel as a closure over ``stamp``, the SHA-256 of the modules it calls into (numba's
    cache keys a function by its own file only; see :mod:`cgactl.control.compiled.stack_step`)."""

    @njit(cache=True)
    def _stacked(
        data: FloatArray, rows: FloatArray, homes: FloatArray, q: FloatArray, r: FloatArray,
        J: FloatArray, work: FloatArray, jac: FloatArray, ind: FloatArray, bas: FloatArray,
    ) -> float:  # fmt: skip  # pragma: no cover - compiled
        """Every task's residual into ``r (m,)`` and Jacobian into ``J (m, dof)`` at q; returns
        ``|r|²``, or inf when a task cannot be evaluated or the kinematics is not finite."""
        _ = stamp  # part of numba's cache key (the task dispatch it calls)
        dof = q.shape[0]
        pose = np.empty((4, 4))
        pl = np.empty(9)
        JL = np.empty((6, dof))
        Jxw = np.empty((6, dof))
        kinematics_one(data, q, pose, pl, JL, Jxw)
        XS = np.zeros((32, dof + 1))
        LS = np.zeros((32, dof + 1))
        x, dx = np.empty(32), np.empty((32, dof))
        point = line = False
        for i in range(rows.shape[0]):
            point = point or rows[i, tl.T_READS_POINT] == 1.0
            line = line or rows[i, tl.T_READS_LINE] == 1.0
        if point:
            carry_entity(data, q, homes[0], x, dx, XS)
        if line:
            carry_entity(data, q, homes[1], x, dx, LS)
        ref = np.zeros(lay.REF_SIZE)
        now, rate, now2, rate2 = np.empty(32), np.empty(32), np.empty(32), np.empty(32)
        B = np.empty(6)
        ff = np.empty(jac.shape[0])
        at = 0
        for i in range(rows.shape[0]):
            code = task_eval.evaluate_task(
                rows[i], q, 0.0, ref, pl, JL, Jxw, pose, XS, LS, now, rate, now2, rate2, B, work,
                jac, ff, ind, bas,
            )  # fmt: skip
            if code != lay.OK:
                return math.inf
            for k in range(int(rows[i, tl.T_DIM])):
                r[at] = work[k]
                for j in range(dof):
                    J[at, j] = jac[k, j]
                at += 1
        total = 0.0
        for k in range(r.shape[0]):
            if not math.isfinite(r[k]):
                return math.inf
            total += r[k] * r[k]
        return total

    @njit(cache=True, nogil=True)
    def solve_tasks(
        data: FloatArray, rows: FloatArray, homes: FloatArray, seed: FloatArray,
        restarts: FloatArray, lower: FloatArray, upper: FloatArray, settings: FloatArray,
        q_out: FloatArray, residual_out: FloatArray, counts: NDArray[np.int64],
    ) -> bool:  # fmt: skip  # pragma: no cover - compiled
        """Levenberg–Marquardt on the stacked task residuals (see the module docstring).

        Args:
            data: the chain's packed kernel data; ``rows`` the packed tasks (n_tasks, row size);
                ``homes (2, 32)`` the tool point and line in the tip frame.
            seed, restarts, lower, upper, settings, counts: as :func:`cgactl.ik.kernels.solve`
                (the tolerance applies to every residual row, in its task's unit).
            q_out: ``(dof,)`` the last configuration of the last attempt.
            residual_out: ``(m,)`` its stacked residual (m = the tasks' rows).
        Returns True when every residual row is within the tolerance.
        """
        _ = stamp  # part of numba's cache key (see _entry_point)
        dof = seed.shape[0]
        m = residual_out.shape[0]
        iterations = int(settings[0])
        tolerance, lam0, lam_min, lam_max, max_step = (
            settings[1], settings[2], settings[3], settings[4], settings[5],
        )  # fmt: skip
        width = max(dof, m)
        work = np.empty(width)
        jac = np.empty((width, dof))
        ind = np.empty((width, dof))
        bas = np.empty((2, width))
        r, r_trial, e = np.empty(m), np.empty(m), np.empty(m)
        J, J_trial = np.empty((m, dof)), np.empty((m, dof))
        A = np.empty((dof, dof))
        dq, q, q_trial = np.empty(dof), np.empty(dof), np.empty(dof)
        free = np.empty(dof, dtype=np.bool_)
        total_iterations = 0
        success = False
        attempt = 0
        for attempt in range(restarts.shape[0] + 1):
            start = seed if attempt == 0 else restarts[attempt - 1]
            for j in range(dof):
                q[j] = start[j]
            clamp(q, lower, upper)
            err = _stacked(data, rows, homes, q, r, J, work, jac, ind, bas)
            mu = lam0
            floor = damping_floor(lam0, lam_min, attempt)
            stalled = 0
            for _ in range(iterations):
                if not math.isfinite(err) or _within(r, tolerance):
                    break
                total_iterations += 1
                for k in range(m):
                    e[k] = -r[k]
                lam = damping(mu, err, lam_min, attempt)
                limited_step(J, e, lam, max_step, q, lower, upper, free, A, dq, q_trial)
                predicted = predicted_drop(J, e, q, q_trial)
                err_trial = _stacked(data, rows, homes, q_trial, r_trial, J_trial, work, jac, ind,
                                     bas)  # fmt: skip
                verdict = schedule(err_trial, err, predicted, mu, stalled, floor, lam_max)
                taken, mu, stalled, over = verdict
                if taken:
                    err = err_trial
                    q, q_trial = q_trial, q
                    r, r_trial = r_trial, r
                    J, J_trial = J_trial, J
                if over:
                    break
            success = math.isfinite(err) and _within(r, tolerance)
            if success:
                break
        for j in range(dof):
            q_out[j] = q[j]
        for k in range(m):
            residual_out[k] = r[k]
        counts[0] = total_iterations
        counts[1] = attempt
        return success

    return solve_tasks


#: SHA-256 of the modules the kernel calls into.
STAMP = SOURCE_STAMP + source_stamp(ik, stack_step)
solve_tasks = _entry_point(STAMP)
