"""Inverse kinematics of a :class:`~cgactl.SerialChain` on its compiled CGA kinematics.

``CgaIK(chain).solve(target, seed, restarts)`` runs the damped least-squares iteration of
:mod:`cgactl.ik.kernels` from ``seed``, then from each row of ``restarts`` in turn, until the
pose error is within ``tolerance`` on every position axis [m] and every rotation axis [rad].
The whole solve, restarts included, is one compiled call (a few µs per iteration) that
releases the GIL. ``solve_many`` solves many targets on threads that run the compiled kernel
without the GIL (every core by default; no OpenMP, so the process can still fork), row by row
equal to ``solve``; ``solve_tasks`` solves for a list of geometric tasks of
:mod:`cgactl.control.tasks` instead of a full pose (:mod:`cgactl.ik.task_kernels`).
"""

from __future__ import annotations

import functools
import math
import os
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.serial_chain import SerialChain
from cgactl.errors import InvalidInputError, ShapeError
from cgactl.ik import kernels as ik
from cgactl.ik import task_kernels
from cgactl.ik.task_rows import pack_tasks
from cgactl.kernel_entry import entry_point
from cgactl.validation import bounds, ordered_bounds, real_array

FloatArray = NDArray[np.float64]
_F64 = np.dtype(np.float64)

#: TRAC-IK's tolerance: every position axis within 1e-5 m and every rotation axis within 1e-5 rad.
DEFAULT_TOLERANCE = 1e-5
#: Targets per work item of :meth:`CgaIK.solve_many`'s threads: small items keep the threads
#: busy to the end whatever the spread of the solves' costs (a solve that needs many restarts
#: takes 100× one that needs none) or the load of the machine.
PARALLEL_CHUNK = 4
#: The most threads :meth:`CgaIK.solve_many` accepts.
MAX_THREADS = 256
#: Tolerance of :meth:`CgaIK.solve_tasks`: every task residual row within 1e-6 in its unit.
TASK_TOLERANCE = 1e-6

_SIG_SOLVE = (
    "boolean(float64[::1], float64[:, ::1], float64[::1], float64[:, ::1], float64[::1],"
    " float64[::1], float64[::1], float64[::1], float64[::1], int64[::1])"
)
_SIG_ERROR = "void(float64[:, ::1], float64[:, ::1], float64[::1])"
_SIG_MANY = (
    "void(float64[::1], float64[:, :, ::1], float64[:, ::1], float64[:, :, ::1], float64[::1],"
    " float64[::1], float64[::1], float64[:, ::1], float64[:, ::1], int64[:, ::1], boolean[::1],"
    " int64, int64)"
)
_SIG_TASKS = (
    "boolean(float64[::1], float64[:, ::1], float64[:, ::1], float64[::1], float64[:, ::1],"
    " float64[::1], float64[::1], float64[::1], float64[::1], float64[::1], int64[::1])"
)


@functools.cache
def _compiled() -> dict[str, Any]:
    """The kernels for the signatures used here, called without numba's type dispatch."""
    return {
        "solve": entry_point(ik.solve, _SIG_SOLVE),
        "error": entry_point(ik.pose_error, _SIG_ERROR),
    }


@functools.cache
def _compiled_many() -> Any:
    """The row-range kernel of :meth:`CgaIK.solve_many` (compiled on first use)."""
    return entry_point(ik.solve_rows, _SIG_MANY)


@functools.cache
def _compiled_tasks() -> Any:
    """The task-list kernel (compiled on first use)."""
    return entry_point(task_kernels.solve_tasks, _SIG_TASKS)


@dataclass(frozen=True)
class IKResult:
    """One inverse-kinematics solve.

    Attributes:
        q: ``(dof,)`` final configuration [rad or m] (the solution when ``converged``).
        converged: the method's own stopping test passed.
        iterations: iterations (linearised steps) over all attempts.
        restarts: restarts used (0 when the first attempt succeeded).
        residual: ``(m,)`` the stacked task residuals at q, each row in its task's unit
            (:meth:`CgaIK.solve_tasks`; None for a pose solve).
    """

    q: FloatArray
    converged: bool
    iterations: int
    restarts: int
    residual: FloatArray | None = None


@dataclass(frozen=True)
class BatchResult:
    """Many inverse-kinematics solves (:meth:`CgaIK.solve_many`), row i for target i.

    Attributes:
        q: ``(n, dof)`` final configurations [rad or m].
        converged: ``(n,)`` the stopping test passed.
        iterations: ``(n,)`` iterations over all attempts.
        restarts: ``(n,)`` restarts used.
    """

    q: FloatArray
    converged: NDArray[np.bool_]
    iterations: NDArray[np.int64]
    restarts: NDArray[np.int64]

    def __len__(self) -> int:
        return int(self.converged.shape[0])

    def result(self, i: int) -> IKResult:
        """Row i as an :class:`IKResult`."""
        return IKResult(
            self.q[i], bool(self.converged[i]), int(self.iterations[i]), int(self.restarts[i])
        )


def pose_error(target: Any, pose: Any) -> tuple[FloatArray, FloatArray]:
    """Position error ``p_t - p`` [m] and rotation error ``log(R_t Rᵀ)`` [rad] of a 4×4 pose
    against a 4×4 target, both in the same (base) frame."""
    t = _pose(target, "target")
    p = _pose(pose, "pose")
    out = np.empty(6)
    _compiled()["error"](t, p, out)
    return out[:3], out[3:]


def pose_error_kernel() -> Callable[[FloatArray, FloatArray, FloatArray], None]:
    """``error(target, pose, out)``: :func:`pose_error` for C-contiguous float64 4×4 poses into
    ``out (6,)``, without its checks (for the inner loops of the IK baselines)."""
    kernel: Callable[[FloatArray, FloatArray, FloatArray], None] = _compiled()["error"]
    return kernel


def wrap_angles(q: FloatArray, continuous: NDArray[np.bool_]) -> FloatArray:
    """``q`` with the continuous joints' angles wrapped into [-π, π)."""
    out = q.copy()
    out[continuous] = (out[continuous] + math.pi) % (2.0 * math.pi) - math.pi
    return out


def _ready(value: Any, ndim: int) -> bool:
    """``value`` is a C-contiguous float64 ndarray of ``ndim`` dimensions (a kernel argument
    as it is)."""
    return (
        type(value) is np.ndarray
        and value.dtype is _F64
        and value.ndim == ndim
        and value.flags.c_contiguous
    )


def _pose(value: Any, name: str) -> FloatArray:
    """A finite (4, 4) float64 C-contiguous array (the rigidity of a target is not checked on
    this hot path: a pose error is defined for any finite matrix pair it is given)."""
    return np.ascontiguousarray(real_array(value, name, (4, 4), expected="(4, 4)"))


class CgaIK:
    """Levenberg–Marquardt IK with joint limits and restarts on a chain's CGA kinematics.

    Args:
        chain: the serial chain; its limits are used unless ``lower``/``upper`` are given.
        lower: ``(dof,)`` lower joint limits [rad or m], -inf for none (continuous joints).
        upper: ``(dof,)`` upper joint limits [rad or m], +inf for none.
        iterations: iterations per attempt (≥ 1).
        tolerance: stop when every position axis [m] and rotation axis [rad] is within it.
        lambda0: μ₀, the start of μ in every attempt: the damping per unit of ½|e|² (Chan's
            k, λ = μ ½|e|² + λ_min) in the first ten attempts, and its floor there; the damping
            itself [units of Jᵀ J] (λ = μ + λ_min) in the later ones (:mod:`cgactl.ik.kernels`).
        lambda_min: the damping's floor λ_min [units of Jᵀ J].
        lambda_max: giving-up μ: the attempt stops when μ passes it.
        max_step: largest joint change per iteration [rad or m].

    Joints whose limits are both infinite are continuous: their result is wrapped into
    [-π, π).
    """

    def __init__(
        self,
        chain: SerialChain,
        *,
        lower: Any = None,
        upper: Any = None,
        iterations: int = 100,
        tolerance: float = DEFAULT_TOLERANCE,
        lambda0: float = 0.1,
        lambda_min: float = 1e-12,
        lambda_max: float = 1e6,
        max_step: float = 0.5,
    ) -> None:
        if not isinstance(chain, SerialChain):
            raise InvalidInputError(f"chain must be a SerialChain, got {type(chain).__name__}")
        self.chain = chain
        self.dof = chain.dof
        self.lower = np.ascontiguousarray(
            bounds(chain.lower if lower is None else lower, "lower", self.dof, scalar=False)
        )
        self.upper = np.ascontiguousarray(
            bounds(chain.upper if upper is None else upper, "upper", self.dof, scalar=False)
        )
        ordered_bounds(self.lower, self.upper, chain.joint_names)
        self.continuous = np.isinf(self.lower) & np.isinf(self.upper)
        self._wraps = bool(self.continuous.any())
        if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1:
            raise InvalidInputError(f"iterations must be a whole number >= 1, got {iterations!r}")
        numbers = {
            "tolerance": tolerance,
            "lambda0": lambda0,
            "lambda_min": lambda_min,
            "lambda_max": lambda_max,
            "max_step": max_step,
        }
        for name, value in numbers.items():
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise InvalidInputError(f"{name} must be a finite number > 0, got {value!r}")
        if not lambda_min <= lambda0 <= lambda_max:
            raise InvalidInputError("need lambda_min <= lambda0 <= lambda_max")
        self.iterations = iterations
        self.tolerance = float(tolerance)
        self._settings = np.array(
            [iterations, tolerance, lambda0, lambda_min, lambda_max, max_step], dtype=np.float64
        )
        self._solve = _compiled()["solve"]
        self._no_restarts = np.empty((0, self.dof))

    def solve(self, target: Any, seed: Any, restarts: Any = None) -> IKResult:
        """Solve for the 4×4 base → tip ``target`` from ``seed (dof,)``, then from each row
        of ``restarts (R, dof)`` while the previous attempt failed."""
        # float64 C-contiguous arrays of the right shapes go to the kernel as they are (it
        # refuses NaN and inf itself); anything else is converted and checked first
        t = target if _ready(target, 2) and target.shape == (4, 4) else _pose(target, "target")
        q0 = seed if _ready(seed, 1) and seed.shape[0] == self.dof else self._seed(seed)
        if restarts is None:
            starts = self._no_restarts
        elif _ready(restarts, 2) and restarts.shape[1] == self.dof:
            starts = restarts
        else:
            starts = self._restarts(restarts)
        q = np.empty(self.dof)
        error = np.empty(6)
        counts = np.empty(2, dtype=np.int64)
        ok = self._solve(
            self.chain.packed,
            t,
            q0,
            starts,
            self.lower,
            self.upper,
            self._settings,
            q,
            error,
            counts,
        )
        if counts[0] < 0:
            self._refuse(target, seed, restarts)
        if self._wraps:
            q = wrap_angles(q, self.continuous)
        return IKResult(q, bool(ok), int(counts[0]), int(counts[1]))

    def _refuse(self, target: Any, seed: Any, restarts: Any) -> None:
        """Raise the validators' error on inputs the kernel found not finite."""
        _pose(target, "target")
        self._seed(seed)
        self._restarts(restarts)
        raise InvalidInputError("target, seed and restarts must be finite")  # not reached

    def solve_many(
        self, targets: Any, seeds: Any, restarts: Any = None, *, threads: int | None = None
    ) -> BatchResult:
        """:meth:`solve` for each of ``targets (n, 4, 4)`` from ``seeds (n, dof)`` on threads
        that run the compiled kernel without the GIL, row i equal bit for bit to
        ``solve(targets[i], seeds[i], restarts[i])``. ``restarts``: None, ``(R, dof)`` (the
        same rows for every target) or ``(n, R, dof)``. ``threads``: worker threads (default
        every core this process may use; 1 runs on this thread only); the results do not
        depend on it."""
        ts = np.ascontiguousarray(real_array(targets, "targets"))
        if ts.ndim != 3 or ts.shape[1:] != (4, 4):
            raise ShapeError("targets", "(n, 4, 4)", tuple(ts.shape))
        n = ts.shape[0]
        q0 = np.ascontiguousarray(real_array(seeds, "seeds"))
        if q0.shape != (n, self.dof):
            raise ShapeError("seeds", f"({n}, {self.dof})", tuple(q0.shape))
        if restarts is None:
            starts = np.empty((1, 0, self.dof))
        else:
            starts = np.ascontiguousarray(real_array(restarts, "restarts"))
            if starts.ndim == 2 and starts.shape[1] == self.dof:
                starts = starts[None]
            elif not (starts.ndim == 3 and starts.shape[0] == n and starts.shape[2] == self.dof):
                raise ShapeError(
                    "restarts", f"(R, {self.dof}) or ({n}, R, {self.dof})", tuple(starts.shape)
                )
        count = _threads(threads)
        q = np.empty((n, self.dof))
        error = np.empty((n, 6))
        counts = np.zeros((n, 2), dtype=np.int64)
        ok = np.zeros(n, dtype=np.bool_)
        kernel = _compiled_many()
        data = (self.chain.packed, ts, q0, starts, self.lower, self.upper, self._settings, q,
                error, counts, ok)  # fmt: skip
        _run_rows(kernel, data, n, count)
        if self._wraps:
            q[:, self.continuous] = wrap_angles(q.T, self.continuous).T[:, self.continuous]
        return BatchResult(q, ok, counts[:, 0].copy(), counts[:, 1].copy())

    def solve_tasks(
        self,
        tasks: Sequence[Any],
        seed: Any,
        restarts: Any = None,
        *,
        tolerance: float = TASK_TOLERANCE,
    ) -> IKResult:
        """Solve for a list of equality tasks of :mod:`cgactl.control.tasks` (a point on a
        plane, an axis through a point, ...; gains, weights and priorities ignored) from
        ``seed``, then each row of ``restarts (R, dof)``: converged when every residual row is
        within ``tolerance`` in its task's unit [m or 1] (q is inside the limits by
        construction). The directions the tasks leave free stay free. ``residual`` of the
        result is the stacked residual reached (also when not converged)."""
        if not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance) and tolerance > 0):
            raise InvalidInputError(f"tolerance must be a finite number > 0, got {tolerance!r}")
        rows, homes, m = pack_tasks(self.chain, tasks)
        q0 = self._seed(seed)
        starts = self._restarts(restarts)
        settings = self._settings.copy()
        settings[1] = tolerance
        q = np.empty(self.dof)
        residual = np.empty(m)
        counts = np.zeros(2, dtype=np.int64)
        ok = _compiled_tasks()(
            self.chain.packed, rows, homes, q0, starts, self.lower, self.upper, settings, q,
            residual, counts,
        )  # fmt: skip
        if self.continuous.any():
            q = wrap_angles(q, self.continuous)
        return IKResult(q, bool(ok), int(counts[0]), int(counts[1]), residual)

    def _seed(self, seed: Any) -> FloatArray:
        return np.ascontiguousarray(
            real_array(seed, "seed", (self.dof,), expected=f"({self.dof},)")
        )

    def _restarts(self, restarts: Any) -> FloatArray:
        if restarts is None:
            return self._no_restarts
        starts = np.ascontiguousarray(real_array(restarts, "restarts"))
        if starts.ndim != 2 or starts.shape[1] != self.dof:
            raise ShapeError("restarts", f"(R, {self.dof})", tuple(starts.shape))
        return starts


def _cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def _threads(threads: int | None) -> int:
    """The number of worker threads: None → every core this process may run on."""
    if threads is None:
        return _cores()
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise InvalidInputError(f"threads must be a whole number >= 1, got {threads!r}")
    if threads > MAX_THREADS:
        raise InvalidInputError(f"threads must be at most {MAX_THREADS}, got {threads}")
    return int(threads)


def _run_rows(kernel: Any, data: tuple[Any, ...], n: int, count: int) -> None:
    """``kernel(*data, first, last)`` over rows 0..n-1 in items of :data:`PARALLEL_CHUNK`
    rows, taken in turn by ``count`` threads (the kernel releases the GIL); the rows are
    independent, so the result does not depend on ``count`` or on which thread ran a row."""
    if count == 1 or n <= PARALLEL_CHUNK:
        kernel(*data, 0, n)
        return
    starts = iter(range(0, n, PARALLEL_CHUNK))
    lock = threading.Lock()

    def work() -> None:
        while True:
            with lock:
                first = next(starts, None)
            if first is None:
                return
            kernel(*data, first, min(first + PARALLEL_CHUNK, n))

    with ThreadPoolExecutor(count, thread_name_prefix="cgactl-ik") as pool:
        for future in [pool.submit(work) for _ in range(count)]:
            future.result()
