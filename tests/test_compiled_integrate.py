"""The one loop of every closed loop (cgactl.control.compiled.integrate): zero-order hold and
RK4 around a numba step and around a Python step, against the closed forms of both schemes on
a linear time-varying system, and the failing step's code and index."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from numba import njit

from cgactl.control.compiled.integrate import LoopForm, LoopRun, loop_for, run_form

A = np.array([[-1.0, 2.0], [-2.0, -0.5]])
DT, N = 0.05, 41


def _rhs(t: float, q: np.ndarray) -> np.ndarray:
    """q̇ = A q + (t², t)."""
    return A @ q + np.array([t * t, t])


@njit(cache=True)
def _linear(args: Any, t: float, q: Any, qdot: Any, k: int, record: bool) -> int:
    a, Q, stop = args
    if record:
        Q[k] = q
        if k == stop:
            return 7
    qdot[0] = a[0, 0] * q[0] + a[0, 1] * q[1] + t * t
    qdot[1] = a[1, 0] * q[0] + a[1, 1] * q[1] + t
    return 0


def _python(args: Any, t: float, q: Any, qdot: Any, k: int, record: bool) -> int:
    return int(_linear.py_func(args, t, q, qdot, k, record))


def _reference(rk4: bool) -> np.ndarray:
    """The schemes written out: q_{k+1} = q_k + h f(t_k, q_k), or the classical RK4 stages."""
    q = np.array([1.0, -0.5])
    out = [q]
    for k in range(N - 1):
        t = k * DT
        s1 = _rhs(t, q)
        if not rk4:
            q = q + DT * s1
        else:
            s2 = _rhs(t + DT / 2, q + DT / 2 * s1)
            s3 = _rhs(t + DT / 2, q + DT / 2 * s2)
            s4 = _rhs(t + DT, q + DT * s3)
            q = q + DT / 6 * (s1 + 2 * s2 + 2 * s3 + s4)
        out.append(q)
    return np.array(out)


@pytest.mark.parametrize("step", [_linear, _python], ids=["numba", "python"])
@pytest.mark.parametrize("integrator", ["zoh", "rk4"])
def test_the_loop_is_each_scheme(step: Any, integrator: str) -> None:
    Q = np.zeros((N, 2))

    def finish(code: int, k: int, wall: float) -> LoopRun:
        return LoopRun({"q": Q}, code, k, wall)

    run = run_form(LoopForm(step, (A, Q, -1), finish), np.array([1.0, -0.5]), DT, N, integrator)
    assert (run.code, run.step) == (0, N)
    np.testing.assert_allclose(Q, _reference(integrator == "rk4"), rtol=0, atol=1e-13)


def test_both_steps_give_the_same_bits_and_the_failing_step() -> None:
    runs = []
    for step in (_linear, _python):
        Q = np.zeros((N, 2))
        code = loop_for(step)((A, Q, 17), np.array([1.0, -0.5]), DT, 0, N, True)
        runs.append((code, Q))
    assert runs[0][0] == runs[1][0] == (7, 17)
    assert np.array_equal(runs[0][1], runs[1][1]) and runs[0][1][18:].max() == 0.0
    assert loop_for(_linear) is loop_for(_linear)  # compiled once per step


@njit(cache=False)
def _fresh(args: Any, t: float, q: Any, qdot: Any, k: int, record: bool) -> int:
    """A step no earlier run compiled (no on-disk cache): its loop compiles at the first run."""
    qdot[0] = -q[0]
    return 0


def test_the_timed_call_starts_after_the_loop_is_compiled(monkeypatch: Any) -> None:
    """A run's wall time (the cases' compute time per step) never includes numba compiling the
    loop on a cold cache: when the clock starts, the loop already has its machine code."""
    import cgactl.control.compiled.integrate as integrate

    loop = loop_for(_fresh)
    assert loop.signatures == []  # nothing compiled yet
    seen: list[int] = []
    clock = integrate.time.perf_counter

    def perf_counter() -> float:
        seen.append(len(loop.signatures))
        return clock()

    monkeypatch.setattr(integrate.time, "perf_counter", perf_counter)
    run = run_form(LoopForm(_fresh, (), lambda c, k, w: LoopRun({}, c, k, w)), np.ones(1), DT, 5,
                   "zoh")  # fmt: skip
    assert (run.code, run.step) == (0, 5) and seen[0] == 1
