"""The per-sample records the compiled tracking loops share (the task-list engine's loop,
:mod:`.task_loop`, and the task QP's fast path): their arrays and their reading as
``SimulationResult`` fields.
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay

FloatArray = NDArray[np.float64]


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


def split_records(rec: FloatArray, dof: int, n_o: int) -> tuple[FloatArray, ...]:
    """One record array (a row per sample: q, q̇, pose, point and line, reference, errors,
    diagnostics) as the :func:`records` tuple (contiguous copies)."""
    n = rec.shape[0]
    cuts = np.cumsum([0, dof, dof, 16, 9, lay.REF_SIZE, 3 + n_o, lay.DIAG_SIZE])
    parts = [np.ascontiguousarray(rec[:, a:b]) for a, b in itertools.pairwise(cuts)]
    parts[2] = parts[2].reshape(n, 4, 4)
    return tuple(parts)
