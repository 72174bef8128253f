"""``posture`` task: the joints toward a reference configuration, for the lowest priority.

Residual (dof rows, dof independent, [rad or m]): q − q_ref; Jacobian the identity;
feed-forward 0. At the lowest priority level it spends the redundancy the tasks above leave (the
null-space dimension dof − rank, reported as ``nullspace_dim``) on staying near q_ref; its rows
are left out of h, σ_min and that rank.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.task_layout as tl
import cgactl.control.compiled.task_parts as tp
from cgactl.control.tasks.base import TaskBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.schema import TaskKind, TaskParam, equality_args, shipped_kind
from cgactl.errors import InvalidInputError, ShapeError
from cgactl.validation import real_array

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]


class PostureTask(TaskBase):
    """q → q_ref (see the module docstring)."""

    type: ClassVar[str] = "posture"

    def __init__(
        self,
        q_ref: ArrayLike,
        *,
        name: str | None = None,
        gain: ArrayLike = 1.0,
        weight: float = 1.0,
        priority: int = 0,
    ) -> None:
        target = np.array(real_array(q_ref, "posture q_ref"))
        if target.ndim != 1 or target.size == 0:
            raise ShapeError("posture q_ref", "(dof,) with dof >= 1", tuple(target.shape))
        self.dim = self.independent_rows = int(target.size)
        super().__init__(name=name, gain=gain, weight=weight, priority=priority)
        self.q_ref = target
        self._identity = np.eye(self.dim)
        self._zero = np.zeros(self.dim)

    def evaluate(self, state: TaskInput) -> TaskValue:
        if state.q.shape != self.q_ref.shape:
            raise InvalidInputError(
                f"task {self.name!r}: q_ref has {self.dim} joints, the chain {state.q.size}"
            )
        return TaskValue(state.q - self.q_ref, self._identity, self._zero, self._identity)


@njit(cache=True)
def posture_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled :class:`PostureTask`: q − q_ref, I, no feed-forward."""
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    dof = q.shape[0]
    for k in range(dof):
        res[k] = q[k] - row[tl.T_GAIN + dof + k]
        ff[k] = 0.0
        for j in range(dof):
            jac[k, j] = 1.0 if k == j else 0.0
            ind[k, j] = jac[k, j]
    return lay.OK


def pack_posture(task: PostureTask, row: FloatArray, dof: int) -> str | None:
    """q_ref [rad] after the gains, or why it does not fit the chain."""
    if task.q_ref.shape != (dof,):
        return f"task {task.name!r}: q_ref has {task.dim} joints, the chain {dof}"
    row[tl.T_GAIN + dof : tl.T_GAIN + 2 * dof] = task.q_ref
    return None


KERNEL = shipped(TaskKernel(PostureTask, 4.0, posture_kernel, pack_posture))


def _build(v: Mapping[str, Any]) -> PostureTask:
    return PostureTask(v["q"], **equality_args(v))


STUDY = shipped_kind(TaskKind(
    "posture", "joints toward q_ref: q − q_ref [rad], dof rows (for the lowest priority)",
    (TaskParam("q", "q", "nominal", "q_ref [rad]: a list or 'nominal'"),), _build, unit="rad",
))  # fmt: skip
