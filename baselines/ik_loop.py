"""The damped least-squares IK iteration with restarts, in Python, for kinematics computed
elsewhere (Pinocchio). It is the iteration of :mod:`cgactl.ik.kernels` step for step: the same
pose error, the same damping and the same rule to take a step or end an attempt (the kernels'
own :func:`~cgactl.ik.kernels.damping`, :func:`~cgactl.ik.kernels.damping_floor`,
:func:`~cgactl.ik.kernels.predicted_drop` and :func:`~cgactl.ik.kernels.schedule`), the same
restarts and stopping test; only the step solver is a parameter (damped normal equations with
limit pinning, or a QP with the limits as bounds).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import lapack

from cgactl.ik import DEFAULT_TOLERANCE, IKResult
from cgactl.ik.kernels import damping, damping_floor, predicted_drop, schedule

FloatArray = NDArray[np.float64]
_dposv = lapack.dposv
#: ``evaluate(q) -> (e (6,), J (6, dof))``: pose error (position [m], rotation vector [rad],
#: base frame) and the world-aligned geometric Jacobian [J_x; J_w] at q.
Evaluate = Callable[[FloatArray], tuple[FloatArray, FloatArray]]
#: ``step(J, e, lam, q) -> dq``.
Step = Callable[[FloatArray, FloatArray, float, FloatArray], FloatArray]


@dataclass(frozen=True)
class LoopSettings:
    """Budget and damping of the iteration (the defaults of :class:`cgactl.ik.CgaIK`).

    Attributes: ``iterations`` per attempt, ``tolerance`` [m and rad] on every axis,
    ``lambda0``/``lambda_max``: start and giving-up value of μ (:class:`cgactl.ik.CgaIK`);
    ``lambda_min``: the damping's floor [units of Jᵀ J]; ``max_step`` [rad or m].
    """

    iterations: int = 100
    tolerance: float = DEFAULT_TOLERANCE
    lambda0: float = 0.1
    lambda_min: float = 1e-12
    lambda_max: float = 1e6
    max_step: float = 0.5


def within(e: FloatArray, tolerance: float) -> bool:
    """Every position [m] and rotation [rad] axis of the pose error within ``tolerance``."""
    return bool(np.abs(e).max() <= tolerance)


def pinned_damped_step(
    J: FloatArray,
    e: FloatArray,
    lam: float,
    q: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    max_step: float,
) -> FloatArray:
    """``(Jᵀ J + λ I) dq = Jᵀ e`` with the joints that sit on a limit and would be pushed out
    held at dq = 0, scaled to ``|dq|_∞ ≤ max_step`` (the step of :mod:`cgactl.ik.kernels`)."""
    n = J.shape[1]
    dq = _damped_solve(J, e, lam)
    biggest = float(np.abs(dq).max())
    if biggest > max_step:
        dq *= max_step / biggest
    push = ((q <= lower) & (dq < 0.0)) | ((q >= upper) & (dq > 0.0))
    if not push.any():
        return dq
    free = ~push
    for _ in range(n):
        dq = np.zeros(n)
        if free.any():
            dq[free] = _damped_solve(J[:, free], e, lam)
        biggest = float(np.abs(dq).max()) if free.any() else 0.0
        if biggest > max_step:
            dq *= max_step / biggest
        push = free & (((q <= lower) & (dq < 0.0)) | ((q >= upper) & (dq > 0.0)))
        if not push.any():
            break
        free &= ~push
    return dq


def _damped_solve(J: FloatArray, e: FloatArray, lam: float) -> FloatArray:
    """``(Jᵀ J + λ I)⁻¹ Jᵀ e`` by Cholesky (LAPACK ``dposv``; λ > 0 makes the matrix positive
    definite), by LU where rounding defeats Cholesky."""
    A = J.T @ J
    A.flat[:: A.shape[0] + 1] += lam
    b = J.T @ e
    _, x, info = _dposv(A, b)
    if info != 0:
        return np.asarray(np.linalg.solve(A, b), dtype=np.float64)
    return np.asarray(x, dtype=np.float64)


def solve_with_restarts(
    evaluate: Evaluate,
    step: Step,
    seed: FloatArray,
    restarts: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    settings: LoopSettings,
) -> IKResult:
    """Run the iteration from ``seed``, then from each restart row while the previous failed."""
    total = 0
    attempt = 0
    q = seed
    e = np.full(6, np.inf)
    for attempt in range(restarts.shape[0] + 1):
        start = seed if attempt == 0 else restarts[attempt - 1]
        q = np.minimum(np.maximum(start, lower), upper)
        e, J = evaluate(q)
        err = float(e @ e)
        mu, stalled = settings.lambda0, 0
        floor = damping_floor(settings.lambda0, settings.lambda_min, attempt)
        for _ in range(settings.iterations):
            if within(e, settings.tolerance):
                break
            total += 1
            lam = damping(mu, err, settings.lambda_min, attempt)
            q_trial = np.minimum(np.maximum(q + step(J, e, lam, q), lower), upper)
            predicted = predicted_drop(J, e, q, q_trial)
            e_trial, J_trial = evaluate(q_trial)
            err_trial = float(e_trial @ e_trial)
            taken, mu, stalled, over = schedule(
                err_trial, err, predicted, mu, stalled, floor, settings.lambda_max
            )
            if taken:
                q, e, J, err = q_trial, e_trial, J_trial, err_trial
            if over:
                break
        if within(e, settings.tolerance):
            return IKResult(q, True, total, attempt)
    return IKResult(q, False, total, attempt)
