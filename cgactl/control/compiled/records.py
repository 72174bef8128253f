"""The per-sample records of the compiled tracking loops (the task-list engine's loop,
:mod:`.task_loop`, and the task QP's fast path) read as ``SimulationResult`` fields.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay

FloatArray = NDArray[np.float64]


def result_arrays(recs: tuple[FloatArray, ...], compute_time: FloatArray) -> dict[str, FloatArray]:
    """The records Q, QD ``(n, dof)``, POSE ``(n, 4, 4)``, PL ``(n, 9)``, REF ``(n, REF_SIZE)``,
    E ``(n, 3 + n_o)`` and DIAG ``(n, DIAG_SIZE)`` of n samples as ``SimulationResult`` fields,
    with the per-step ``compute_time`` [s]."""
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
