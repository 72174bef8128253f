"""Compiled inverse kinematics on a serial chain's packed kernel data (numba).

The pose error of a configuration against a target ``(R_t, p_t)`` is the 6-vector
``e = (p_t - p, log(R_t Rᵀ))``: position axes [m] and the rotation vector [rad] of the rotation
error, both in the base frame. Near the solution ``e(q + dq) ≈ e(q) - J dq`` with the
world-aligned geometric Jacobian ``J = [J_x; J_w]`` of the end-effector point, so each
iteration is one damped least-squares (Levenberg–Marquardt) step

    (Jᵀ J + λ I) dq = Jᵀ e,    λ = μ ½|e|² + λ_min  (then λ = μ + λ_min),

scaled down to ``|dq|_∞ ≤ max_step``, followed by clamping ``q + dq`` into the joint limits.
In the first :data:`SCALED_ATTEMPTS` = 10 attempts of a solve the damping scales with the
error (Chan and Lawrence's λ = k ½|e|², as in the Robotics Toolbox's ``ik_LM``): strong far
from the target, vanishing at it, so the last iterations are Gauss–Newton steps and converge
quadratically; it takes the fewest iterations from most starts. A target that ten attempts
did not reach is a hard one (near the edge of the workspace or the limits), from which the
error-scaled damping steers into a local minimum from nearly every start; the later attempts
use λ = μ + λ_min, which falls to Gauss–Newton steps within the ``max_step`` box after a few
good steps and finds those solutions from 1-5 % of the starts. A joint that sits on a limit
and that the step would push further out is held (its column dropped) and the step is solved
again on the other joints, so the iteration slides along the limit instead of stalling on it.
A step that lowers ``|e|²`` is taken, one that does not is refused and μ grows (×10). After a
taken step μ follows its gain ratio ρ, the drop of ``|e|²`` over the drop the linear model
predicts for the step taken (Fletcher's rule): ρ > 0.75, μ shrinks (×0.1, down to its start
μ₀ = k while the damping scales with the error, to λ_min after); ρ < 0.25, μ grows (×4);
otherwise it stays. Every attempt starts at μ = μ₀. A step makes progress when it brings
``|e|²`` below :data:`PROGRESS` = 0.9 × its value before the step; after :data:`PATIENCE` = 5
iterations in a row without progress (refused steps, or taken steps that gain less than 10 %),
or when μ passes ``lambda_max``, the attempt is stuck (a local minimum, or a minimum pressed
against a limit, or a crawl) and ends; the solver then restarts from the next of the given
restart configurations. Every decision depends only on the numbers, never on the clock, so a
solve is reproducible bit for bit. :func:`damping`, :func:`damping_floor`,
:func:`predicted_drop` and :func:`schedule` are the rule, shared by every IK loop of the
project (the pose and task kernels, and the IK baseline's Python loops, ``baselines/ik_loop.py``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.chain.kernels import kinematics_one

FloatArray = NDArray[np.float64]

#: μ (the damping per unit of ½|e|²) is multiplied by LAMBDA_DOWN after a taken step whose gain
#: ratio is above GOOD_GAIN, by SHRUNK_GAIN_UP after one below POOR_GAIN, by LAMBDA_UP after a
#: refused step.
LAMBDA_UP = 10.0
LAMBDA_DOWN = 0.1
SHRUNK_GAIN_UP = 4.0
GOOD_GAIN = 0.75
POOR_GAIN = 0.25
#: A taken step makes progress when it brings |e|² below this fraction of its value before.
PROGRESS = 0.9
#: An attempt ends after this many iterations in a row without progress.
PATIENCE = 5
_LARGEST = np.finfo(np.float64).max


#: The first attempts of a solve scale the damping with the error; the later ones do not.
SCALED_ATTEMPTS = 10


@njit(cache=True)
def damping(mu: float, err: float, lam_min: float, attempt: int) -> float:  # pragma: no cover
    """The damping of a step from a configuration with ``|e|² = err`` in attempt ``attempt``
    (0 from the seed): λ = μ ½|e|² + λ_min in the first :data:`SCALED_ATTEMPTS`, then
    λ = μ + λ_min."""
    return (mu * 0.5 * err if attempt < SCALED_ATTEMPTS else mu) + lam_min


@njit(cache=True)
def damping_floor(mu0: float, lam_min: float, attempt: int) -> float:  # pragma: no cover
    """The smallest μ of attempt ``attempt``: μ₀ while the damping scales with the error, then
    λ_min."""
    return mu0 if attempt < SCALED_ATTEMPTS else lam_min


@njit(cache=True)
def predicted_drop(
    J: FloatArray, e: FloatArray, q: FloatArray, q_trial: FloatArray
) -> float:  # pragma: no cover - compiled
    """``|e|² - |e - J (q_trial - q)|²``: the drop of ``|e|²`` the linear model predicts for the
    step actually taken (after scaling and clamping); J ``(m, n)``, e ``(m,)``."""
    total = 0.0
    for k in range(J.shape[0]):
        moved = 0.0
        for j in range(J.shape[1]):
            moved += J[k, j] * (q_trial[j] - q[j])
        total += moved * (2.0 * e[k] - moved)
    return total


@njit(cache=True)
def schedule(
    err_trial: float, err: float, predicted: float, mu: float, stalled: int, mu_floor: float,
    mu_max: float,
) -> tuple[bool, float, int, bool]:  # fmt: skip  # pragma: no cover - compiled
    """The verdict on a trial step from ``|e|² = err`` to ``err_trial`` (``predicted``: the
    drop :func:`predicted_drop`; ``mu_floor``: :func:`damping_floor`): ``(taken, μ,
    iterations in a row without progress, attempt over)`` (see the module docstring)."""
    if err_trial < err:
        stalled = stalled + 1 if err_trial > PROGRESS * err else 0
        gain = (err - err_trial) / predicted if predicted > 0.0 else 0.0
        if gain > GOOD_GAIN:
            mu = max(mu * LAMBDA_DOWN, mu_floor)
        elif gain < POOR_GAIN:
            mu *= SHRUNK_GAIN_UP
        return True, mu, stalled, stalled >= PATIENCE or mu > mu_max
    mu *= LAMBDA_UP
    stalled += 1
    return False, mu, stalled, stalled >= PATIENCE or mu > mu_max


@njit(cache=True)
def rotation_log(R: Any, out: FloatArray) -> None:  # pragma: no cover - compiled
    """Rotation vector θ a [rad] of the rotation matrix ``R (3, 3)`` (an array, or a tuple of
    three row tuples) into ``out (3,)``.

    θ = atan2(|s|, c) with ``s = vee(R - Rᵀ)/2 = sin θ a`` and ``c = (tr R - 1)/2`` is accurate
    near θ = 0; past 3π/4 the axis comes from the symmetric part ``(R + Rᵀ)/2 - c I =
    (1 - c) a aᵀ`` (its largest diagonal entry), its sign from s."""
    c = 0.5 * (R[0][0] + R[1][1] + R[2][2] - 1.0)
    s0 = 0.5 * (R[2][1] - R[1][2])
    s1 = 0.5 * (R[0][2] - R[2][0])
    s2 = 0.5 * (R[1][0] - R[0][1])
    sn = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    c = min(1.0, max(-1.0, c))
    theta = math.atan2(sn, c)
    if c > -0.7:
        k = theta / sn if sn > 1e-300 else 1.0
        out[0], out[1], out[2] = k * s0, k * s1, k * s2
        return
    one_minus_c = 1.0 - c
    d0 = (R[0][0] - c) / one_minus_c
    d1 = (R[1][1] - c) / one_minus_c
    d2 = (R[2][2] - c) / one_minus_c
    if d0 >= d1 and d0 >= d2:
        a0 = math.sqrt(max(d0, 0.0))
        a1 = 0.5 * (R[0][1] + R[1][0]) / (one_minus_c * a0)
        a2 = 0.5 * (R[0][2] + R[2][0]) / (one_minus_c * a0)
    elif d1 >= d2:
        a1 = math.sqrt(max(d1, 0.0))
        a0 = 0.5 * (R[0][1] + R[1][0]) / (one_minus_c * a1)
        a2 = 0.5 * (R[1][2] + R[2][1]) / (one_minus_c * a1)
    else:
        a2 = math.sqrt(max(d2, 0.0))
        a0 = 0.5 * (R[0][2] + R[2][0]) / (one_minus_c * a2)
        a1 = 0.5 * (R[1][2] + R[2][1]) / (one_minus_c * a2)
    if a0 * s0 + a1 * s1 + a2 * s2 < 0.0:
        a0, a1, a2 = -a0, -a1, -a2
    norm = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    out[0], out[1], out[2] = theta * a0 / norm, theta * a1 / norm, theta * a2 / norm


@njit(cache=True)
def pose_error(target: FloatArray, pose: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """``out (6,)`` = (p_t - p [m], log(R_t Rᵀ) [rad]) of two 4×4 poses in one frame."""
    for r in range(3):
        out[r] = target[r, 3] - pose[r, 3]
    rows = (_row_times_rt(target, pose, 0), _row_times_rt(target, pose, 1),
            _row_times_rt(target, pose, 2))  # fmt: skip
    rotation_log(rows, out[3:])


@njit(cache=True, inline="always")
def _row_times_rt(
    target: FloatArray, pose: FloatArray, r: int
) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """Row r of ``R_t Rᵀ`` (the rotation blocks of two 4×4 poses)."""
    return (
        target[r, 0] * pose[0, 0] + target[r, 1] * pose[0, 1] + target[r, 2] * pose[0, 2],
        target[r, 0] * pose[1, 0] + target[r, 1] * pose[1, 1] + target[r, 2] * pose[1, 2],
        target[r, 0] * pose[2, 0] + target[r, 1] * pose[2, 1] + target[r, 2] * pose[2, 2],
    )


@njit(cache=True)
def converged(e: FloatArray, tolerance: float) -> bool:  # pragma: no cover - compiled
    """Every position axis [m] and every rotation axis [rad] of ``e`` within ``tolerance``."""
    for k in range(6):  # noqa: SIM110 - a loop, not a generator, in compiled code
        if abs(e[k]) > tolerance:
            return False
    return True


@njit(cache=True)
def damped_step(
    J: FloatArray, e: FloatArray, lam: float, max_step: float, free: NDArray[np.bool_],
    A: FloatArray, dq: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """``dq`` solving ``(Jᵀ J + λ I) dq = Jᵀ e`` over the ``free`` joints (the others keep
    dq = 0) by Cholesky (J (m, n), e (m,), A (n, n) workspace), then scaled so that
    ``max |dq_j| ≤ max_step``."""
    m, n = J.shape[0], J.shape[1]
    for i in range(n):  # the products for every joint, then zero where a joint is held
        g = 0.0
        for k in range(m):
            g += J[k, i] * e[k]
        dq[i] = g if free[i] else 0.0
        for j in range(i + 1):
            s = 0.0
            for k in range(m):
                s += J[k, i] * J[k, j]
            A[i, j] = s if free[i] and free[j] else 0.0
        A[i, i] += lam
    for j in range(n):  # in-place Cholesky, lower triangle; the diagonal holds 1 / L_jj
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        inv = 1.0 / math.sqrt(s) if s > 0.0 else 1e300
        A[j, j] = inv
        for i in range(j + 1, n):
            t = A[i, j]
            for k in range(j):
                t -= A[i, k] * A[j, k]
            A[i, j] = t * inv
    for i in range(n):  # L y = g
        t = dq[i]
        for k in range(i):
            t -= A[i, k] * dq[k]
        dq[i] = t * A[i, i]
    for i in range(n - 1, -1, -1):  # Lᵀ x = y
        t = dq[i]
        for k in range(i + 1, n):
            t -= A[k, i] * dq[k]
        dq[i] = t * A[i, i]
    biggest = 0.0
    for i in range(n):
        biggest = max(biggest, abs(dq[i]))
    if biggest > max_step:
        scale = max_step / biggest
        for i in range(n):
            dq[i] *= scale


@njit(cache=True)
def _error_at(
    data: FloatArray, q: FloatArray, target: FloatArray, pose: FloatArray, point_line: FloatArray,
    J_L: FloatArray, J: FloatArray, e: FloatArray,
) -> float:  # fmt: skip  # pragma: no cover - compiled
    """Kinematics at q (pose, J = [J_x; J_w]) and the pose error e; returns |e|²."""
    kinematics_one(data, q, pose, point_line, J_L, J)
    pose_error(target, pose, e)
    total = 0.0
    for k in range(6):
        total += e[k] * e[k]
    return total


@njit(cache=True)
def all_finite(a: FloatArray) -> bool:  # pragma: no cover - compiled
    """No entry of ``a`` (any shape, C-contiguous) is NaN or ±inf (a loop without branches or
    a floating-point dependency chain, so it vectorises)."""
    flat = a.ravel()
    bad = False
    for k in range(flat.shape[0]):
        bad |= not abs(flat[k]) <= _LARGEST
    return not bad


@njit(cache=True)
def clamp(q: FloatArray, lower: FloatArray, upper: FloatArray) -> None:  # pragma: no cover
    """``q`` clipped into ``[lower, upper]`` in place."""
    for j in range(q.shape[0]):
        q[j] = min(upper[j], max(lower[j], q[j]))


@njit(cache=True)
def limited_step(
    J: FloatArray, e: FloatArray, lam: float, max_step: float, q: FloatArray,
    lower: FloatArray, upper: FloatArray, free: NDArray[np.bool_], A: FloatArray,
    dq: FloatArray, q_trial: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """One damped step from ``q`` towards ``J dq = e`` inside the limits: a joint on a limit
    that the step pushes outwards is held (``free`` false) and the step re-solved on the
    others; ``q_trial = clamp(q + dq)``. The step of every IK iteration (pose and tasks)."""
    dof = q.shape[0]
    for j in range(dof):
        free[j] = True
    for _ in range(dof):
        damped_step(J, e, lam, max_step, free, A, dq)
        pinned = False
        for j in range(dof):
            if free[j] and (
                (q[j] <= lower[j] and dq[j] < 0.0) or (q[j] >= upper[j] and dq[j] > 0.0)
            ):
                free[j] = False
                pinned = True
        if not pinned:
            break
    for j in range(dof):
        q_trial[j] = q[j] + dq[j]
    clamp(q_trial, lower, upper)


@njit(cache=True, nogil=True)
def solve(
    data: FloatArray, target: FloatArray, seed: FloatArray, restarts: FloatArray,
    lower: FloatArray, upper: FloatArray, settings: FloatArray, q_out: FloatArray,
    error_out: FloatArray, counts: NDArray[np.int64],
) -> bool:  # fmt: skip  # pragma: no cover - compiled
    """Levenberg–Marquardt IK with restarts (see the module docstring).

    Args:
        data: the chain's packed kernel data (``SerialChain._data``).
        target: ``(4, 4)`` base → tip target pose.
        seed: ``(dof,)`` first start; restarts ``(R, dof)`` the next ones, in order.
        lower, upper: ``(dof,)`` joint limits (±inf for none).
        settings: ``(iterations per attempt, tolerance [m and rad], μ₀, λ_min, μ_max,
            max_step [rad or m])``.
        q_out: ``(dof,)`` the last configuration of the last attempt (the solution on success).
        error_out: ``(6,)`` its pose error.
        counts: ``(2,)`` written with (iterations in total, restarts used); ``(-1, -1)``, and
            nothing else written, when target, seed or restarts hold NaN or ±inf (the caller
            then names the entry).
    Returns True when the pose error is within the tolerance on every axis.
    """
    if not (all_finite(target) and all_finite(seed) and all_finite(restarts)):
        counts[0] = -1
        counts[1] = -1
        return False
    dof = seed.shape[0]
    iterations = int(settings[0])
    tolerance, lam0, lam_min, lam_max, max_step = (
        settings[1],
        settings[2],
        settings[3],
        settings[4],
        settings[5],
    )
    pose = np.empty((4, 4))
    point_line = np.empty(9)
    J_L = np.empty((6, dof))
    J = np.empty((6, dof))
    J_trial = np.empty((6, dof))
    e = np.empty(6)
    e_trial = np.empty(6)
    A = np.empty((dof, dof))
    dq = np.empty(dof)
    q = np.empty(dof)
    q_trial = np.empty(dof)
    free = np.empty(dof, dtype=np.bool_)
    total_iterations = 0
    success = False
    attempt = 0
    for attempt in range(restarts.shape[0] + 1):
        start = seed if attempt == 0 else restarts[attempt - 1]
        for j in range(dof):
            q[j] = start[j]
        clamp(q, lower, upper)
        err = _error_at(data, q, target, pose, point_line, J_L, J, e)
        mu = lam0
        floor = damping_floor(lam0, lam_min, attempt)
        stalled = 0
        for _ in range(iterations):
            if converged(e, tolerance):
                break
            total_iterations += 1
            lam = damping(mu, err, lam_min, attempt)
            limited_step(J, e, lam, max_step, q, lower, upper, free, A, dq, q_trial)
            predicted = predicted_drop(J, e, q, q_trial)
            err_trial = _error_at(data, q_trial, target, pose, point_line, J_L, J_trial, e_trial)
            verdict = schedule(err_trial, err, predicted, mu, stalled, floor, lam_max)
            taken, mu, stalled, over = verdict
            if taken:
                err = err_trial
                q, q_trial = q_trial, q
                e, e_trial = e_trial, e
                J, J_trial = J_trial, J
            if over:
                break
        success = converged(e, tolerance)
        if success:
            break
    for j in range(dof):
        q_out[j] = q[j]
    for k in range(6):
        error_out[k] = e[k]
    counts[0] = total_iterations
    counts[1] = attempt
    return success


@njit(cache=True, nogil=True)
def solve_rows(
    data: FloatArray, targets: FloatArray, seeds: FloatArray, restarts: FloatArray,
    lower: FloatArray, upper: FloatArray, settings: FloatArray, q_out: FloatArray,
    error_out: FloatArray, counts: NDArray[np.int64], ok: NDArray[np.bool_], first: int,
    last: int,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """:func:`solve` for rows ``first..last-1`` of ``targets (n, 4, 4)`` and ``seeds (n,
    dof)``, each row by the same kernel with its own work arrays, so row i equals ``solve`` of
    row i bit for bit whichever thread runs it. Releases the GIL: threads run disjoint row
    ranges at once (no OpenMP, so a process that used it can still fork). ``restarts``
    ``(1, R, dof)`` (the same rows for every target) or ``(n, R, dof)``; outputs ``q_out (n,
    dof)``, ``error_out (n, 6)``, ``counts (n, 2)`` and ``ok (n,)``."""
    shared = restarts.shape[0] == 1
    for i in range(first, last):
        rows = restarts[0] if shared else restarts[i]
        ok[i] = solve(
            data,
            targets[i],
            seeds[i],
            rows,
            lower,
            upper,
            settings,
            q_out[i],
            error_out[i],
            counts[i],
        )
