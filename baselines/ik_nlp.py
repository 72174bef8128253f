"""The accuracy reference: IK as a nonlinear program solved by ipopt (casadi).

    min_q ½ ‖r(q)‖²   s.t.  lower ≤ q ≤ upper,

where r holds the six grade-2 coefficients of the error motor ``E = M̃_t M(q)``, ×2: for the
CGA motor ``M(q)`` of the chain (:meth:`cgactl.SerialChain.motor` on casadi ``SX`` symbols) and
the target motor ``M_t``, E = ±1 exactly when the pose is reached; its (e23, e31, e12) part is
∓sin(θ/2)·axis of the rotation error and its (e1∞, e2∞, e3∞) part ∓½ of the translation
error in the target frame, so r is the pose error in metres and radians to first order. The
NLP (with exact Hessian) is built once per chain with M_t as its parameter and reused for every
target and start. The answer is judged by the same pose-error test as every method; an
attempt that ipopt ends without reaching it is followed by the next restart.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.kernels import motor_from_pose
from cgactl.chain.serial_chain import SerialChain
from cgactl.ik import DEFAULT_TOLERANCE, IKResult, pose_error, wrap_angles
from cgactl.motors import motor_coefficients, motor_multivector

FloatArray = NDArray[np.float64]


def c_compiler() -> str | None:
    """The C compiler casadi's jit calls (``$CC``, else ``cc``, else ``gcc``), or None."""
    for name in (os.environ.get("CC", ""), "cc", "gcc"):
        if name and shutil.which(name):
            return name
    return None


def motor_residual(chain: SerialChain) -> tuple[Any, Any, Any]:
    """``(q, p, r)``: casadi SX joint symbols (dof), target-motor parameters (8) and the
    residual r(q; p) (6) of the module docstring."""
    import casadi

    q = casadi.SX.sym("q", chain.dof)
    p = casadi.SX.sym("p", 8)
    target = motor_multivector([p[k] for k in range(8)])
    error = motor_coefficients((~target * chain.motor(q)).coefficients)
    r = casadi.vertcat(*[2.0 * error[k] for k in range(1, 7)])
    return q, p, r


class NlpIK:
    """ipopt IK on the chain's CGA motor (see the module docstring).

    Args:
        chain: the serial chain (base → tip).
        lower, upper: ``(dof,)`` limits [rad or m] (±inf for continuous joints).
        iterations: ipopt iterations per attempt.
        tolerance: [m and rad] of the success test on every axis; ipopt's own ``tol`` is
            set far below it (1e-12), with the adaptive barrier update (fewer iterations
            than the monotone one on this problem).
        jit: compile the NLP's functions (objective, gradient, exact Hessian) to C with the
            system compiler (casadi's jit; ~3 s per chain and process) instead of running them
            in casadi's interpreter, which takes ~⅔ of a solve's time. Without a C compiler
            the interpreter runs and :attr:`compiled` is False. The arithmetic is the same.
    """

    def __init__(
        self,
        chain: SerialChain,
        lower: Any,
        upper: Any,
        *,
        iterations: int = 100,
        tolerance: float = DEFAULT_TOLERANCE,
        jit: bool = False,
    ) -> None:
        self.chain = chain
        self.dof = chain.dof
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self.continuous = np.isinf(self.lower) & np.isinf(self.upper)
        self.tolerance = tolerance
        compiler = c_compiler() if jit else None
        self.compiled = compiler is not None
        self.nlp = built_nlp(chain, int(iterations), compiler)
        self._lbx = np.where(np.isinf(self.lower), -1e20, self.lower)
        self._ubx = np.where(np.isinf(self.upper), 1e20, self.upper)

    def solve(self, target: Any, seed: Any, restarts: Any) -> IKResult:
        """Solve for the 4×4 base → tip ``target`` from ``seed``, then the ``restarts`` rows."""
        target = np.ascontiguousarray(target, dtype=np.float64)
        motor = np.array(motor_from_pose(target))
        starts = np.asarray(restarts, dtype=np.float64).reshape(-1, self.dof)
        total = 0
        attempt = 0
        ok = False
        q = np.asarray(seed, dtype=np.float64)
        for attempt in range(starts.shape[0] + 1):
            start = np.asarray(seed, dtype=np.float64) if attempt == 0 else starts[attempt - 1]
            start = np.minimum(np.maximum(start, self.lower), self.upper)
            solution = self.nlp(x0=start, p=motor, lbx=self._lbx, ubx=self._ubx)
            total += int(self.nlp.stats()["iter_count"])
            q = np.minimum(np.maximum(np.array(solution["x"]).reshape(-1), self.lower), self.upper)
            pos, rot = pose_error(target, self.chain.pose(q))
            ok = bool(max(np.abs(pos).max(), np.abs(rot).max()) <= self.tolerance)
            if ok:
                break
        return IKResult(wrap_angles(q, self.continuous), ok, total, attempt)


#: The NLPs built in this process, by what they are built from (the chain's packed kinematics,
#: the problem, the iteration limit and the C compiler): casadi's jit takes ~3 s per build and
#: a benchmark run builds a solver for every chunk of targets. A built NLP is a function of its
#: inputs (x0, p, bounds): ipopt keeps no state between calls, so solvers may share it.
_BUILT: dict[tuple[Any, ...], Any] = {}


def built_once(key: tuple[Any, ...], build: Callable[[], Any]) -> Any:
    """``build()`` the first time this process asks for ``key``, then the same object."""
    if key not in _BUILT:
        _BUILT[key] = build()
    return _BUILT[key]


def chain_key(chain: SerialChain) -> tuple[Any, ...]:
    """What a chain's NLP is built from: its packed kinematics, tool point and tool line."""
    return (
        chain.packed.tobytes(), chain.packed.shape,
        np.asarray(chain.ee_point, dtype=np.float64).tobytes(),
        np.asarray(chain.ee_line, dtype=np.float64).tobytes(),
    )  # fmt: skip


def ipopt_options(iterations: int, tol: float, compiler: str | None) -> dict[str, Any]:
    """casadi's ipopt options of the IK NLPs: silent, at most ``iterations``, ``tol`` as the
    (acceptable) tolerance, the adaptive barrier update; ``compiler``: casadi's jit through it
    (None: the interpreter)."""
    options: dict[str, Any] = {
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "print_time": False,
        "ipopt.max_iter": iterations,
        "ipopt.tol": tol,
        "ipopt.acceptable_tol": tol,
        "ipopt.mu_strategy": "adaptive",
        "error_on_fail": False,
    }
    if compiler is not None:
        jit = {"compiler": compiler, "flags": ["-O1"], "verbose": False}
        options.update(jit=True, compiler="shell", jit_options=jit)
    return options


def built_nlp(chain: SerialChain, iterations: int, compiler: str | None) -> Any:
    """casadi's ipopt ``nlpsol`` of ``chain``'s motor residual (built once per process for each
    chain, ``iterations`` and ``compiler``; None: casadi's interpreter)."""
    key = ("pose", *chain_key(chain), iterations, compiler)

    def build() -> Any:
        import casadi

        q, p, r = motor_residual(chain)
        objective = {"x": q, "p": p, "f": 0.5 * casadi.dot(r, r)}
        return casadi.nlpsol("ik", "ipopt", objective, ipopt_options(iterations, 1e-12, compiler))

    return built_once(key, build)
