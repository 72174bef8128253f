"""The one closed-loop integrator of every loop: zero-order hold and RK4 around a given step.

A *step* is ``step(args, t, q, qdot, k, record) -> int``: q̇ [rad/s] at time t [s] and state q
into ``qdot``, from the buffers and the reference parameters in ``args``; with ``record``
(sample k, once per sample, before its RK4 stages) it also writes sample k — q first, so that
a failing step leaves its state for the replay — into its records. It returns layout.OK or a
FAIL_* code; a Python step may raise instead.

:func:`loop_for` makes the loop of a step: for a numba step a compiled loop (cached per step),
for a Python step (a solver or a provider numba cannot call in it) the same source run by
Python. Zero-order hold: ``q_{k+1} = q_k + dt·q̇_k``; RK4: the classical stages on the law
without diagnostics, at t_k + dt/2, t_k + dt/2 and t_k + dt — the same arithmetic, operation
for operation, on every path.
"""

from __future__ import annotations

import functools
import hashlib
import time
import types
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit
from numba.core.registry import CPUDispatcher
from numpy.typing import NDArray

from cgactl.control.compiled import task_eval

FloatArray = NDArray[np.float64]
Loop = Callable[[Any, FloatArray, float, int, int, bool], tuple[int, int]]
_ROOT = Path(__file__).resolve().parents[2]
#: the sources a compiled step may call into: part of the loop's numba cache key
_SOURCES = ("control/compiled", "control/tasks", "chain", "kernels.py", "basis.py", "conformal.py")


@functools.cache
def _stamp() -> str:
    """SHA-256 of every source a compiled step may call: numba's cache keys a function by its
    own file and closure values, not by the functions it calls, so a change there compiles the
    loops afresh instead of loading stale ones."""
    digest = hashlib.sha256(task_eval.STAMP.encode())  # the task dispatch, plugins' kernels too
    for part in _SOURCES:
        path = _ROOT / part
        for f in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            digest.update(f.read_bytes())
    return digest.hexdigest()


def _step(args: Any, t: float, q: FloatArray, qdot: FloatArray, k: int, record: bool) -> int:
    """The step a loop calls: :func:`loop_for` binds this global name to the given step."""
    raise NotImplementedError("a loop made by loop_for calls its own step")


def _template(key: str) -> Any:
    """The loop's source (the step is the global ``_step`` of the function it is made into)."""

    def run_loop(
        args: Any, q0: FloatArray, dt: float, k0: int, n: int, rk4: bool
    ) -> tuple[int, int]:  # pragma: no cover - compiled
        """Samples k0..n-1 from q0 at t_k0 = k0·dt; returns (OK, n) or (FAIL_*, failing step)."""
        _ = key  # numba's cache key: the step and its sources
        # plain bools, not the literals True and False: numba compiles a callee once for each
        # literal it is passed, and the step is the largest kernel there is
        record = n >= 0
        stage_only = not record
        dof = q0.shape[0]
        q = q0.copy()
        s1, s2, s3, s4, stage = (np.empty(dof), np.empty(dof), np.empty(dof), np.empty(dof),
                                 np.empty(dof))  # fmt: skip
        for k in range(k0, n):
            t = k * dt
            code = _step(args, t, q, s1, k, record)
            if code != 0:
                return code, k
            if k == n - 1:
                break
            if not rk4:
                for j in range(dof):
                    q[j] = q[j] + dt * s1[j]
                continue
            half = t + 0.5 * dt
            for j in range(dof):
                stage[j] = q[j] + 0.5 * dt * s1[j]
            code = _step(args, half, stage, s2, k, stage_only)
            if code != 0:
                return code, k
            for j in range(dof):
                stage[j] = q[j] + 0.5 * dt * s2[j]
            code = _step(args, half, stage, s3, k, stage_only)
            if code != 0:
                return code, k
            for j in range(dof):
                stage[j] = q[j] + dt * s3[j]
            code = _step(args, t + dt, stage, s4, k, stage_only)
            if code != 0:
                return code, k
            for j in range(dof):
                q[j] = q[j] + (dt / 6.0) * (s1[j] + 2.0 * s2[j] + 2.0 * s3[j] + s4[j])
        return 0, n

    return run_loop


_LOOPS: dict[Any, Loop] = {}


def loop_for(step: Any) -> Loop:
    """The loop around ``step``: compiled (numba, on-disk cache) for an njit step, run by
    Python for a Python callable; made once per step."""
    compiled = isinstance(step, CPUDispatcher)
    loop = _LOOPS.get(step) if compiled else None
    if loop is None:
        name = f"{step.py_func.__module__}.{step.py_func.__qualname__}" if compiled else ""
        source = _template(f"{name}:{_stamp()}" if compiled else "")
        scope = {**source.__globals__, "_step": step}
        fn = types.FunctionType(source.__code__, scope, source.__name__, None, source.__closure__)
        loop = njit(cache=True)(fn) if compiled else fn
        if compiled:
            _LOOPS[step] = loop
    return loop


@dataclass(frozen=True)
class LoopRun:
    """A run: the recorded arrays (``SimulationResult`` field → array), the return code and
    failing step (``code`` OK, ``step`` = samples, on success), the loop's wall time [s], for
    a task list every task's residuals (name → ``(n, dim)``), and the ``path`` it took
    (``SimulationResult.path``)."""

    arrays: dict[str, FloatArray]
    code: int
    step: int
    wall_time: float
    residuals: Mapping[str, FloatArray] = field(default_factory=dict)
    path: str = "compiled"


def stamped(factory: Callable[[str], Any]) -> Any:
    """``@stamped`` on ``factory(stamp) -> step function``: the step compiled with numba's
    on-disk cache, the SHA-256 of the sources it may call (:func:`_stamp`) in its closure,
    so that a change there compiles it afresh instead of loading a stale one."""
    return njit(cache=True)(factory(_stamp()))


@dataclass(frozen=True)
class LoopForm:
    """A controller's compiled form for one run: its ``step`` (numba or Python), the step's
    state buffers with the reference parameters (``args``, the step's first argument) and
    ``finish(code, step, wall time [s]) -> LoopRun``, which reads the records."""

    step: Any
    args: Any
    finish: Callable[[int, int, float], LoopRun]


def run_form(form: LoopForm, q0: FloatArray, dt: float, n: int, integrator: str) -> LoopRun:
    """n samples of ``form`` from q0 at the period dt [s] (``integrator`` ``"zoh"``/``"rk4"``)."""
    q = np.array(q0, dtype=np.float64)
    loop, rk4 = loop_for(form.step), integrator == "rk4"
    loop(form.args, q, float(dt), 0, 0, rk4)  # no step: compiles or loads it, outside the time
    start = time.perf_counter()
    code, k = loop(form.args, q, float(dt), 0, n, rk4)
    return form.finish(int(code), int(k), time.perf_counter() - start)
