"""The whole closed loop of :func:`cgactl.control.simulate` in one compiled call (numba).

Zero-order hold: ``q_{k+1} = q_k + dt·q̇_k``; RK4: the classical stages on the law without
diagnostics, the reference sampled at t_k, t_k + dt/2 and t_k + dt — the same arithmetic as
the Python loop, operation for operation. Every step is recorded (the metrics use them all).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.control.compiled import layout as lay
from cgactl.control.compiled.form import ControllerForm
from cgactl.control.compiled.reference import sample
from cgactl.control.compiled.step import law_step

FloatArray = NDArray[np.float64]


@njit(cache=True)
def _rate(
    chain: FloatArray, law: FloatArray, params: FloatArray, t: float, q: FloatArray,
    ref: FloatArray, mats: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...],
    out: FloatArray, diag: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    code = sample(params, t, ref)
    if code != lay.OK:
        return code
    return law_step(chain, law, q, ref, mats, vecs, out, diag, False)


@njit(cache=True)
def run_loop(
    chain: FloatArray, law: FloatArray, params: FloatArray, q0: FloatArray, dt: float,
    rk4: bool, mats: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...], Q: FloatArray,
    QD: FloatArray, POSE: FloatArray, PL: FloatArray, REF: FloatArray, E: FloatArray,
    DIAG: FloatArray,
) -> tuple[int, int]:  # fmt: skip  # pragma: no cover - compiled
    """Run ``Q.shape[0]`` samples from q0, writing each sample's state, command, pose, point
    and line, reference, errors and diagnostics. Returns (OK, n) or (FAIL_*, failing step)."""
    n, dof = Q.shape
    n_e = E.shape[1]
    q = q0.copy()
    stage = np.empty(dof)
    s2 = np.empty(dof)
    s3 = np.empty(dof)
    s4 = np.empty(dof)
    ref = np.empty(lay.REF_SIZE)
    scratch = np.empty(lay.DIAG_SIZE)
    for k in range(n):
        t = k * dt
        Q[k] = q  # first, so that a failing step leaves its state for the replay
        code = sample(params, t, REF[k])
        if code != lay.OK:
            return code, k
        code = law_step(chain, law, q, REF[k], mats, vecs, QD[k], DIAG[k], True)
        if code != lay.OK:
            return code, k
        POSE[k] = mats[lay.M_POSE]
        PL[k] = vecs[lay.V_PL]
        for i in range(n_e):
            E[k, i] = vecs[lay.V_E][i]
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
        code = _rate(chain, law, params, half, stage, ref, mats, vecs, s2, scratch)
        if code != lay.OK:
            return code, k
        for j in range(dof):
            stage[j] = q[j] + 0.5 * dt * s2[j]
        code = _rate(chain, law, params, half, stage, ref, mats, vecs, s3, scratch)
        if code != lay.OK:
            return code, k
        for j in range(dof):
            stage[j] = q[j] + dt * s3[j]
        code = _rate(chain, law, params, t + dt, stage, ref, mats, vecs, s4, scratch)
        if code != lay.OK:
            return code, k
        for j in range(dof):
            q[j] = q[j] + (dt / 6.0) * (s1[j] + 2.0 * s2[j] + 2.0 * s3[j] + s4[j])
    return lay.OK, n


@dataclass(frozen=True)
class LoopRun:
    """A compiled run: the recorded arrays (``SimulationResult`` field → array), the return
    code and failing step (``code`` OK, ``step`` = samples, on success), the loop's wall
    time [s], for a task list every task's residuals (name → ``(n, dim)``), and the ``path``
    it took (``SimulationResult.path``)."""

    arrays: dict[str, FloatArray]
    code: int
    step: int
    wall_time: float
    residuals: Mapping[str, FloatArray] = field(default_factory=dict)
    path: str = "compiled"


def records(n: int, dof: int, n_o: int) -> tuple[FloatArray, ...]:
    """The per-sample records of n samples: Q, QD ``(n, dof)``, POSE ``(n, 4, 4)``, PL
    ``(n, 9)``, REF ``(n, REF_SIZE)``, E ``(n, 3 + n_o)`` and DIAG ``(n, DIAG_SIZE)``."""
    return (
        np.empty((n, dof)), np.empty((n, dof)), np.empty((n, 4, 4)), np.empty((n, 9)),
        np.empty((n, lay.REF_SIZE)), np.empty((n, 3 + n_o)), np.empty((n, lay.DIAG_SIZE)),
    )  # fmt: skip


def result_arrays(recs: tuple[FloatArray, ...], compute_time: FloatArray) -> dict[str, FloatArray]:
    """The :func:`records` as ``SimulationResult`` fields, with the per-step ``compute_time``."""
    Q, QD, POSE, PL, REF, E, DIAG = recs
    arrays = {
        "q": Q, "qdot": QD, "pose": POSE,
        "position": np.ascontiguousarray(PL[:, :3]),
        "direction": np.ascontiguousarray(PL[:, 3:6]),
        "ref_position": np.ascontiguousarray(REF[:, lay.R_POS : lay.R_POS + 3]),
        "ref_velocity": np.ascontiguousarray(REF[:, lay.R_VEL : lay.R_VEL + 3]),
        "ref_direction": np.ascontiguousarray(REF[:, lay.R_DIR : lay.R_DIR + 3]),
        "e_p": np.ascontiguousarray(E[:, :3]),
        "e_o": np.ascontiguousarray(E[:, 3:]),
        "compute_time": compute_time,
    }  # fmt: skip
    for i, name in enumerate(lay.DIAG_NAMES):
        arrays[name] = np.ascontiguousarray(DIAG[:, i])
    return arrays


def run(form: ControllerForm, params: FloatArray, q0: FloatArray, dt: float, n: int,
        integrator: str) -> LoopRun:  # fmt: skip
    """Allocate the records of n samples and run the compiled loop over them."""
    mats, vecs = lay.workspace(form.dof)
    recs = records(n, form.dof, form.n_o)
    start = time.perf_counter()
    code, step = run_loop(
        form.chain, form.law, params, np.ascontiguousarray(q0, dtype=np.float64), float(dt),
        integrator == "rk4", mats, vecs, *recs,
    )  # fmt: skip
    wall = time.perf_counter() - start
    arrays = result_arrays(recs, np.full(n, wall / max(n, 1)))
    return LoopRun(arrays, int(code), int(step), wall)
