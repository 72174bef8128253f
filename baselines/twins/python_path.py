"""The ``pinocchio`` method's Python path: one task's Euclidean twin at a
:class:`~cgactl.control.tasks.TaskInput`, by calling the twin's kernel (the one the compiled
step calls) on the provider's kinematics packed as the kernel reads them."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
from cgactl.baselines.twins.dispatch import twin_row
from cgactl.baselines.twins.record import EUCLIDEAN_TWINS, W_FOLLOW, EuclideanTwin
from cgactl.control.compiled.reference import load_sample
from cgactl.control.tasks import TaskInput, TaskValue
from cgactl.errors import InvalidInputError

FloatArray = NDArray[np.float64]


def packed_kinematics(kin: Any, dof: int) -> FloatArray:
    """pose 16 | tool point 3 [m] | tool line 6 | [J_x; J_w] 6·dof | J_L 6·dof."""
    return np.concatenate([
        np.asarray(kin.pose, dtype=np.float64).ravel(), kin.position, kin.line,
        np.asarray(kin.J_x).ravel(), np.asarray(kin.J_w).ravel(), np.asarray(kin.J_L).ravel(),
    ])  # fmt: skip


def evaluate_twin(task: Any, state: TaskInput) -> TaskValue:
    """The twin of ``task.type`` at ``state`` (UnknownNameError lists the registered types)."""
    entry = EUCLIDEAN_TWINS.get(task.type)
    if not isinstance(entry, EuclideanTwin):
        return entry(task, state)  # a plugin's twin without a kernel
    q = np.ascontiguousarray(state.q, dtype=np.float64)
    dof = q.shape[0]
    row = twin_row(task, entry, dof)
    if isinstance(row, str):
        raise InvalidInputError(row)
    ref = np.zeros(lay.REF_SIZE)
    if row[W_FOLLOW] == 1.0:
        sample = state.reference(task.name)
        load_sample(sample, ref)
    dim = int(task.dim)
    rank = int(task.independent_rows) or dim  # an inequality's rows: its Jacobian
    m = max(dim, rank)
    res, ff = np.zeros(m), np.zeros(m)
    jac, ind, bas = np.zeros((m, dof)), np.zeros((m, dof)), np.zeros((2, m))
    entry.evaluate(row, q, float(state.t), ref, packed_kinematics(state.kin, dof),
                   res, jac, ff, ind, bas)  # fmt: skip
    if entry.fails is not None and not np.all(np.isfinite(res[:dim])):
        raise entry.fails(task)
    basis = bas[:rank, :dim].copy() if entry.basis else None
    return TaskValue(res[:dim].copy(), jac[:dim].copy(), ff[:dim].copy(), ind[:rank].copy(), basis)
