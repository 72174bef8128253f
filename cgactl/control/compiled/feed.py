"""The compiled step over a kinematics provider numba cannot call (a Python library such as
Pinocchio): the loop stays in Python, and each step is the provider's own calls writing the
tool kinematics into a preallocated buffer, then one compiled call for everything else (the
reference sample, the law of :func:`.step.law_on_kinematics` with its diagnostics, the record of
the sample and the integrator's update). ``SimulationResult.path`` is then ``"compiled-step"``.

The hook, on the provider: ``kinematics_feed(buffer)`` returns a callable ``fill(q)`` that
writes the provider's ``kinematics(q)`` at chain coordinates q ``(dof,)`` [rad or m] into the
float64 ``buffer`` of ``cgactl.chain.kernels.packed_size(dof)`` entries, in the layout of
:class:`~cgactl.chain.result.PackedKinematics` (pose 16 | position 3 | line 6 | [J_x; J_w] 6·dof
| J_L 6·dof, row-major), or returns None when it cannot (then the Python loop runs).

The step's arrays live in one flat buffer (law, reference parameters, state, workspace) and one
record array, and :func:`feed_step` makes their views inside the compiled code
(:mod:`.views`).
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.chain.kernels import packed_size
from cgactl.chain.serial_chain import SerialChain
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled import views
from cgactl.control.compiled.form import law_params
from cgactl.control.compiled.loop import LoopRun, result_arrays
from cgactl.control.compiled.reference import PARAMS_SIZE, sample
from cgactl.control.compiled.step import law_on_kinematics
from cgactl.control.controller import TrackingController
from cgactl.errors import CgaError, SimulationError

FloatArray = NDArray[np.float64]
PATH = "compiled-step"


@dataclass(frozen=True)
class FeedForm:
    """A controller whose law compiles over a provider with a ``kinematics_feed`` hook: the
    law's numbers (layout ``L_*``), the orientation error size (3 or 6), the dof and the
    provider."""

    law: FloatArray
    n_o: int
    dof: int
    provider: Any


def feed_form(controller: Any) -> FeedForm | None:
    """The feed form of ``controller``, or None (a ``SerialChain`` has the compiled loop)."""
    if type(controller) is not TrackingController:
        return None
    kin = controller.kinematics
    if type(kin) is SerialChain or not callable(getattr(kin, "kinematics_feed", None)):
        return None
    law = law_params(controller.law)
    if law is None:
        return None
    n_o = 6 if controller.law.orientation_mode == "line" else 3
    return FeedForm(law, n_o, int(kin.dof), kin)


# ---- the flat buffer: law | reference params | q | qs | S (4×dof) | ref | kinematics | rest
FIXED = views.AFTER_WORKSPACE  # first view-table row of the fixed parts


def _layout(dof: int, n_o: int) -> tuple[FloatArray, NDArray[np.int64], int, int]:
    """The flat buffer of one run (initial values: the workspace's) and its view table: one
    row (offset, rows, cols) per workspace matrix (M_*), then per vector (V_*) (cols 0),
    then, from row ``FIXED``, law, params, q, qs, S and ref. The kinematics the provider
    fills (pose, point and line, [J_x; J_w], J_L) are the workspace's own M_POSE, V_PL, M_JXW
    and M_JL, laid out as one packed buffer. Returns (buffer, table, offset of the packed
    kinematics, record width)."""
    mats, vecs = lay.workspace(dof)
    fixed = [(lay.LAW_SIZE, 0), (PARAMS_SIZE, 0), (dof, 0), (dof, 0), (4, dof),
             (lay.REF_SIZE, 0)]  # fmt: skip
    kin = sum(r * max(c, 1) for r, c in fixed)
    placed = {lay.M_POSE: kin, lay.M_JXW: kin + 25, lay.M_JL: kin + 25 + 6 * dof}
    offset = kin + packed_size(dof)
    rows: list[tuple[int, int, int]] = []
    for i, m in enumerate(mats):
        if i not in placed:
            placed[i], offset = offset, offset + m.size
        rows.append((placed[i], m.shape[0], m.shape[1]))
    for i, v in enumerate(vecs):
        start = kin + 16 if i == lay.V_PL else offset
        if i != lay.V_PL:
            offset += v.size
        rows.append((start, v.shape[0], 0))
    at = 0
    for r, c in fixed:
        rows.append((at, r, c))
        at += r * max(c, 1)
    buffer = np.zeros(offset)
    for row, arr in zip(rows, (*mats, *vecs), strict=False):
        buffer[row[0] : row[0] + arr.size] = arr.ravel()
    width = 2 * dof + 16 + 9 + lay.REF_SIZE + 3 + n_o + lay.DIAG_SIZE
    return buffer, np.array(rows, dtype=np.int64), kin, width


@njit(cache=True)
def feed_step(
    work: FloatArray, table: NDArray[np.int64], rec: FloatArray, k: int, stage: int, dt: float,
    rk4: bool,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """One evaluation of the law on the kinematics the provider wrote into ``work``.

    ``stage`` 0: sample k at its state q (kinematics at q): record it in ``rec[k]`` (q, q̇,
    pose, point and line, reference at t_k, errors, diagnostics) and, unless it is the last
    sample, advance q by dt·q̇ (zoh) or write the first RK4 stage point into qs. ``stage``
    1-3 (RK4, kinematics at qs): the stage rate into S[stage] and the next stage point into
    qs, or after stage 3 the RK4 update of q. The arithmetic is that of
    :func:`.loop.run_loop`. Returns layout.OK or a FAIL_* code."""
    mats, vecs = views.workspace(work, table)
    base = FIXED
    law, params = views.vector(work, table, base), views.vector(work, table, base + 1)
    q, qs = views.vector(work, table, base + 2), views.vector(work, table, base + 3)
    S = views.matrix(work, table, base + 4)
    n = rec.shape[0]
    dof = q.shape[0]
    t = k * dt
    if stage == 0:
        row = rec[k]
        n_e = 3 + (6 if law[lay.L_MODE] == 1.0 else 3)
        o_qd, o_pose = dof, 2 * dof
        o_ref = o_pose + 25
        o_e = o_ref + lay.REF_SIZE
        o_diag = o_e + n_e
        for j in range(dof):
            row[j] = q[j]
            if not math.isfinite(q[j]):
                return lay.FAIL_Q
        ref = row[o_ref : o_ref + lay.REF_SIZE]
        code = sample(params, t, ref)
        if code != lay.OK:
            return code
        qdot = row[o_qd : o_qd + dof]
        code = law_on_kinematics(
            law, ref, mats, vecs, qdot, row[o_diag : o_diag + lay.DIAG_SIZE], True
        )
        if code != lay.OK:
            return code
        pose, pl, e = mats[lay.M_POSE], vecs[lay.V_PL], vecs[lay.V_E]
        for a in range(4):
            for b in range(4):
                row[o_pose + 4 * a + b] = pose[a, b]
        for i in range(9):
            row[o_pose + 16 + i] = pl[i]
        for i in range(n_e):
            row[o_e + i] = e[i]
        if k == n - 1:
            return lay.OK
        for j in range(dof):
            S[0, j] = qdot[j]
            if rk4:
                qs[j] = q[j] + 0.5 * dt * qdot[j]
            else:
                q[j] = q[j] + dt * qdot[j]
        return lay.OK
    for j in range(dof):
        if not math.isfinite(qs[j]):
            return lay.FAIL_Q
    ref = views.vector(work, table, base + 5)
    code = sample(params, t + (dt if stage == 3 else 0.5 * dt), ref)
    if code != lay.OK:
        return code
    code = law_on_kinematics(law, ref, mats, vecs, S[stage], vecs[lay.V_TMP], False)
    if code != lay.OK:
        return code
    s1, s2, s3, s4 = S[0], S[1], S[2], S[3]
    for j in range(dof):
        if stage == 1:
            qs[j] = q[j] + 0.5 * dt * s2[j]
        elif stage == 2:
            qs[j] = q[j] + dt * s3[j]
        else:
            q[j] = q[j] + (dt / 6.0) * (s1[j] + 2.0 * s2[j] + 2.0 * s3[j] + s4[j])
    return lay.OK


def _split(rec: FloatArray, dof: int, n_o: int) -> tuple[FloatArray, ...]:
    """The record array as the :func:`.loop.records` tuple (contiguous copies)."""
    n = rec.shape[0]
    cuts = np.cumsum([0, dof, dof, 16, 9, lay.REF_SIZE, 3 + n_o, lay.DIAG_SIZE])
    parts = [np.ascontiguousarray(rec[:, a:b]) for a, b in itertools.pairwise(cuts)]
    parts[2] = parts[2].reshape(n, 4, 4)
    return tuple(parts)


def run(form: FeedForm, params: FloatArray, q0: FloatArray, dt: float, n: int,
        integrator: str) -> LoopRun | None:  # fmt: skip
    """Run n samples with the provider's fill and :func:`feed_step` per step, or None when
    the provider declines (its ``kinematics_feed`` returns None).

    ``compute_time`` is each step's wall time (the fills and compiled calls, RK4 stages
    included).

    Raises:
        SimulationError: the provider's fill raised a CgaError (names the step).
    """
    dof = form.dof
    work, table, kin, width = _layout(dof, form.n_o)
    fill = form.provider.kinematics_feed(work[kin : kin + packed_size(dof)])
    if fill is None:
        return None
    fixed = table[FIXED:]
    work[fixed[0, 0] : fixed[0, 0] + lay.LAW_SIZE] = form.law
    work[fixed[1, 0] : fixed[1, 0] + PARAMS_SIZE] = params
    q = work[fixed[2, 0] : fixed[2, 0] + dof]
    qs = work[fixed[3, 0] : fixed[3, 0] + dof]
    q[:] = q0
    rec = np.zeros((n, width))
    times = np.zeros(n)
    rk4 = integrator == "rk4"
    dt = float(dt)
    clock = time.perf_counter
    start = clock()
    code, k = lay.OK, 0
    for k in range(n):
        tic = clock()
        try:
            fill(q)
            code = feed_step(work, table, rec, k, 0, dt, rk4)
            if rk4 and code == lay.OK and k < n - 1:
                for stage in (1, 2, 3):
                    fill(qs)
                    code = feed_step(work, table, rec, k, stage, dt, rk4)
                    if code != lay.OK:
                        break
        except CgaError as exc:
            raise SimulationError(k, k * dt, str(exc)) from exc
        times[k] = clock() - tic
        if code != lay.OK:
            break
    wall = clock() - start
    step = n if code == lay.OK else k
    arrays = result_arrays(_split(rec, dof, form.n_o), times)
    return LoopRun(arrays, int(code), step, wall, path=PATH)
