"""The compiled step over a kinematics provider numba cannot call (a Python library such as
Pinocchio): the loop stays in Python, and each step is the provider's own calls writing the
tool kinematics into a preallocated buffer, then one compiled call for everything else (the
reference sample, the law of :func:`.step.law_on_kinematics` with its diagnostics and the record
of the sample), in the loop of :mod:`.integrate`. ``SimulationResult.path`` is then
``"compiled-step"``.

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

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.views as views
from cgactl.chain.kernels import packed_size
from cgactl.chain.serial_chain import SerialChain
from cgactl.control.compiled.integrate import LoopForm, LoopRun
from cgactl.control.compiled.records import result_arrays, split_records
from cgactl.control.compiled.reference import PARAMS_SIZE, sample
from cgactl.control.compiled.step import law_on_kinematics
from cgactl.control.controller import TrackingController
from cgactl.control.dls import DampedPinv, PlainPinv
from cgactl.control.law import TaskLaw
from cgactl.errors import CgaError, SimulationError

FloatArray = NDArray[np.float64]
PATH = "compiled-step"


def law_params(law: TaskLaw) -> FloatArray | None:
    """The law as a ``(LAW_SIZE,)`` array, or None for a law the compiled step does not do."""
    if type(law) is not TaskLaw:
        return None
    pinv = law.pinv_solver
    out = np.zeros(lay.LAW_SIZE)
    out[lay.L_MODE] = 1.0 if law.orientation_mode == "line" else 0.0
    out[lay.L_COMB] = lay.COMBINATION_CODES[law.combination]
    if type(pinv) is DampedPinv:
        out[lay.L_PINV] = 1.0
        out[lay.L_ALPHA0] = float(pinv.alpha0)
        out[lay.L_HS] = float(pinv.h_s)
        out[lay.L_SCHED] = 0.0 if pinv.schedule == "linear" else 1.0
    elif type(pinv) is not PlainPinv:
        return None
    out[lay.L_RTOL] = float(pinv.rtol)
    out[lay.L_HMEAS] = 0.0 if law.h_measure == "position" else 1.0
    k1 = np.asarray(law.k1, dtype=np.float64)
    k2 = np.asarray(law.k2, dtype=np.float64)
    out[lay.L_K1 : lay.L_K1 + 3] = k1
    out[lay.L_K2 : lay.L_K2 + k2.size] = k2
    return out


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


# ---- the flat buffer: law | reference params | ref | kinematics | rest of the workspace
FIXED = views.AFTER_WORKSPACE  # first view-table row of the fixed parts


def _layout(dof: int, n_o: int) -> tuple[FloatArray, NDArray[np.int64], int, int]:
    """The flat buffer of one run (initial values: the workspace's) and its view table: one
    row (offset, rows, cols) per workspace matrix (M_*), then per vector (V_*) (cols 0),
    then, from row ``FIXED``, law, params and ref. The kinematics the provider fills (pose,
    point and line, [J_x; J_w], J_L) are the workspace's own M_POSE, V_PL, M_JXW and M_JL,
    laid out as one packed buffer. Returns (buffer, table, offset of the packed kinematics,
    record width)."""
    mats, vecs = lay.workspace(dof)
    fixed = [lay.LAW_SIZE, PARAMS_SIZE, lay.REF_SIZE]
    kin = sum(fixed)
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
    for r in fixed:
        rows.append((at, r, 0))
        at += r
    buffer = np.zeros(offset)
    for row, arr in zip(rows, (*mats, *vecs), strict=False):
        buffer[row[0] : row[0] + arr.size] = arr.ravel()
    width = 2 * dof + 16 + 9 + lay.REF_SIZE + 3 + n_o + lay.DIAG_SIZE
    return buffer, np.array(rows, dtype=np.int64), kin, width


@njit(cache=True)
def feed_step(
    work: FloatArray, table: NDArray[np.int64], rec: FloatArray, k: int, t: float,
    q: FloatArray, qdot: FloatArray, record: bool,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """q̇ at (t, q) into ``qdot``: the law on the kinematics the provider wrote into ``work``
    for q; with ``record`` also sample k into ``rec[k]`` (q, q̇, pose, point and line,
    reference at t_k, errors, diagnostics). Returns layout.OK or a FAIL_* code."""
    mats, vecs = views.workspace(work, table)
    law, params = views.vector(work, table, FIXED), views.vector(work, table, FIXED + 1)
    dof = q.shape[0]
    row = rec[k]
    if record:
        row[:dof] = q
    for j in range(dof):
        if not math.isfinite(q[j]):
            return lay.FAIL_Q
    if not record:
        ref = views.vector(work, table, FIXED + 2)
        code = sample(params, t, ref)
        if code != lay.OK:
            return code
        return law_on_kinematics(law, ref, mats, vecs, qdot, vecs[lay.V_TMP], False)
    n_e = 3 + (6 if law[lay.L_MODE] == 1.0 else 3)
    o_qd, o_pose = dof, 2 * dof
    o_ref = o_pose + 25
    o_e = o_ref + lay.REF_SIZE
    o_diag = o_e + n_e
    ref = row[o_ref : o_ref + lay.REF_SIZE]
    code = sample(params, t, ref)
    if code != lay.OK:
        return code
    code = law_on_kinematics(
        law, ref, mats, vecs, row[o_qd : o_qd + dof], row[o_diag : o_diag + lay.DIAG_SIZE], True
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
    qdot[:] = row[o_qd : o_qd + dof]
    return lay.OK


def loop_form(form: FeedForm, params: FloatArray, n: int, dt: float) -> LoopForm | None:
    """The loop form of n samples at the period dt [s]: the provider's fill and
    :func:`feed_step` per evaluation, or None when the provider declines (its
    ``kinematics_feed`` returns None). ``compute_time`` is each step's wall time (the fills
    and compiled calls, RK4 stages included).

    Its step raises SimulationError when the provider's fill raises a CgaError (names the
    step).
    """
    dof = form.dof
    work, table, kin, width = _layout(dof, form.n_o)
    fill = form.provider.kinematics_feed(work[kin : kin + packed_size(dof)])
    if fill is None:
        return None
    fixed = table[FIXED:]
    work[fixed[0, 0] : fixed[0, 0] + lay.LAW_SIZE] = form.law
    work[fixed[1, 0] : fixed[1, 0] + PARAMS_SIZE] = params
    rec = np.zeros((n, width))
    times = np.zeros(n)
    clock = time.perf_counter

    def step(_: Any, t: float, q: FloatArray, qdot: FloatArray, k: int, record: bool) -> int:
        tic = clock()
        try:
            fill(q)
        except CgaError as exc:
            raise SimulationError(k, k * dt, str(exc)) from exc
        code = int(feed_step(work, table, rec, k, t, q, qdot, record))
        times[k] += clock() - tic
        return code

    def finish(code: int, k: int, wall: float) -> LoopRun:
        arrays = result_arrays(split_records(rec, dof, form.n_o), times)
        return LoopRun(arrays, code, k, wall, path=PATH)

    return LoopForm(step, None, finish)
