"""Inverse kinematics of a :class:`~cgactl.SerialChain` on its compiled CGA kinematics.

``CgaIK(chain).solve(target, seed, restarts)`` runs the damped least-squares iteration of
:mod:`cgactl.ik.kernels` from ``seed``, then from each row of ``restarts`` in turn, until the
pose error is within ``tolerance`` on every position axis [m] and every rotation axis [rad].
The whole solve, restarts included, is one compiled call (a few µs per iteration).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.serial_chain import SerialChain
from cgactl.errors import InvalidInputError, ShapeError
from cgactl.ik import kernels as ik
from cgactl.kernel_entry import entry_point
from cgactl.validation import bounds, ordered_bounds, real_array

FloatArray = NDArray[np.float64]

#: TRAC-IK's tolerance: every position axis within 1e-5 m and every rotation axis within 1e-5 rad.
DEFAULT_TOLERANCE = 1e-5

_SIG_SOLVE = (
    "boolean(float64[::1], float64[:, ::1], float64[::1], float64[:, ::1], float64[::1],"
    " float64[::1], float64[::1], float64[::1], float64[::1], int64[::1])"
)
_SIG_ERROR = "void(float64[:, ::1], float64[:, ::1], float64[::1])"


@functools.cache
def _compiled() -> dict[str, Any]:
    """The kernels for the signatures used here, called without numba's type dispatch."""
    return {
        "solve": entry_point(ik.solve, _SIG_SOLVE),
        "error": entry_point(ik.pose_error, _SIG_ERROR),
    }


@dataclass(frozen=True)
class IKResult:
    """One inverse-kinematics solve.

    Attributes:
        q: ``(dof,)`` final configuration [rad or m] (the solution when ``converged``).
        converged: the method's own stopping test passed.
        iterations: iterations (linearised steps) over all attempts.
        restarts: restarts used (0 when the first attempt succeeded).
    """

    q: FloatArray
    converged: bool
    iterations: int
    restarts: int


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
        lambda0: initial damping λ [m² or rad², the units of Jᵀ J].
        lambda_min: smallest damping λ [m² or rad²].
        lambda_max: giving-up damping λ [m² or rad²]: the attempt stops above it.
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
        lambda0: float = 1e-3,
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
        t = _pose(target, "target")
        q0 = np.ascontiguousarray(real_array(seed, "seed", (self.dof,), expected=f"({self.dof},)"))
        if restarts is None:
            starts = self._no_restarts
        else:
            starts = np.ascontiguousarray(real_array(restarts, "restarts"))
            if starts.ndim != 2 or starts.shape[1] != self.dof:
                raise ShapeError("restarts", f"(R, {self.dof})", tuple(starts.shape))
        q = np.empty(self.dof)
        error = np.empty(6)
        counts = np.zeros(2, dtype=np.int64)
        ok = self._solve(
            self.chain._data,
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
        if self.continuous.any():
            q = wrap_angles(q, self.continuous)
        return IKResult(q, bool(ok), int(counts[0]), int(counts[1]))
