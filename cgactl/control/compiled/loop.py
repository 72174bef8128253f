"""The whole closed loop of a tracking controller over a chain in one compiled call (numba):
:func:`pose_step` in the loop of :mod:`.integrate`. Every step is recorded (the metrics use
them all); :func:`records` and :func:`result_arrays` are the records the tracking loops share.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
from cgactl.control.compiled.form import ControllerForm
from cgactl.control.compiled.integrate import LoopForm, LoopRun, stamped
from cgactl.control.compiled.reference import sample
from cgactl.control.compiled.step import law_step

FloatArray = NDArray[np.float64]


@stamped
def pose_step(stamp: str) -> Any:
    """The step as a closure over the sources' stamp (:func:`.integrate.stamped`)."""

    def pose_step(
        args: tuple[Any, ...], t: float, q: FloatArray, qdot: FloatArray, k: int, record: bool
    ) -> int:  # pragma: no cover - compiled
        """The step of :mod:`.integrate` for the tracking law over a chain: ``args`` (chain, law,
        params, mats, vecs, ref, scratch, Q, QD, POSE, PL, REF, E, DIAG); ``record`` writes sample
        k's state, command, pose, point and line, reference, errors and diagnostics."""
        _ = stamp  # numba's cache key (integrate.stamped)
        chain, law, params, mats, vecs, ref, scratch, Q, QD, POSE, PL, REF, E, DIAG = args
        if not record:
            code = sample(params, t, ref)
            if code != lay.OK:
                return code
            return law_step(chain, law, q, ref, mats, vecs, qdot, scratch, False)
        Q[k] = q
        code = sample(params, t, REF[k])
        if code != lay.OK:
            return code
        code = law_step(chain, law, q, REF[k], mats, vecs, QD[k], DIAG[k], True)
        if code != lay.OK:
            return code
        POSE[k] = mats[lay.M_POSE]
        PL[k] = vecs[lay.V_PL]
        for i in range(E.shape[1]):
            E[k, i] = vecs[lay.V_E][i]
        qdot[:] = QD[k]
        return lay.OK

    return pose_step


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


def loop_form(form: ControllerForm, params: FloatArray, n: int) -> LoopForm:
    """The loop form of n samples: :func:`pose_step`, its workspace and records."""
    mats, vecs = lay.workspace(form.dof)
    recs = records(n, form.dof, form.n_o)
    args = (form.chain, form.law, params, mats, vecs, np.empty(lay.REF_SIZE),
            np.empty(lay.DIAG_SIZE), *recs)  # fmt: skip

    def finish(code: int, step: int, wall: float) -> LoopRun:
        return LoopRun(result_arrays(recs, np.full(n, wall / max(n, 1))), code, step, wall)

    return LoopForm(pose_step, args, finish)


def split_records(rec: FloatArray, dof: int, n_o: int) -> tuple[FloatArray, ...]:
    """One record array (a row per sample: q, q̇, pose, point and line, reference, errors,
    diagnostics) as the :func:`records` tuple (contiguous copies)."""
    n = rec.shape[0]
    cuts = np.cumsum([0, dof, dof, 16, 9, lay.REF_SIZE, 3 + n_o, lay.DIAG_SIZE])
    parts = [np.ascontiguousarray(rec[:, a:b]) for a, b in itertools.pairwise(cuts)]
    parts[2] = parts[2].reshape(n, 4, 4)
    return tuple(parts)
