"""The Euclidean twin of :class:`~cgactl.control.tasks.PostureTask`: q − q_ref [rad], I, 0."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.record import W_Q, EuclideanTwin, shipped
from cgactl.control.tasks import PostureTask

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def posture_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    dof = q.shape[0]
    for k in range(dof):
        res[k] = q[k] - row[W_Q + k]
        ff[k] = 0.0
        for j in range(dof):
            jac[k, j] = 1.0 if k == j else 0.0
            ind[k, j] = jac[k, j]


def pack_posture(task: Any, row: FloatArray, dof: int) -> str | None:
    """q_ref [rad], one per joint of the chain."""
    if task.q_ref.shape != (dof,):
        return f"task {task.name!r}: q_ref has {task.dim} joints, the chain {dof}"
    row[W_Q : W_Q + dof] = task.q_ref
    return None


TWIN = shipped(EuclideanTwin(PostureTask, 4.0, posture_twin, pack_posture))
