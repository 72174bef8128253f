"""The task QP fast path's tasks over a provider numba cannot call (Pinocchio): its ``task_feed``.

The provider's ``task_feed`` hook (:mod:`cgactl.control.compiled.task_feed`; Pinocchio's fills
its kinematics and runs the compiled Euclidean twins of :mod:`baselines.twins`) writes
the kinematics and every task's value into the flat buffers behind the work arrays
(:func:`cgactl.control.compiled.task_layout.fed_workspace`); the rows of
:mod:`baselines.qp_task_rows` follow in one numba call. The exact step's check at the
predicted state ``q + dt q̇`` is a second feed of the inequalities alone (as the Python path
evaluates them) into separate buffers, then :func:`~baselines.qp_task_rows.ahead_rows`.
:class:`FedTasks` is what :class:`baselines.qp_task_fast.TaskQPFastPath` calls.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines import qp_task_rows as kern
from cgactl.chain.result import PackedKinematics
from cgactl.control.compiled.task_form import StackForm

FloatArray = NDArray[np.float64]
Fill = Callable[[FloatArray, float], None]


class FedTasks:
    """The tasks of a TaskQPController over a ``task_feed`` provider for
    :class:`~baselines.qp_task_fast.TaskQPFastPath` (made by :func:`fed_tasks`): the work
    arrays of the step and of the predicted state, :meth:`begin`, :meth:`predict` and the
    step's :meth:`kinematics`."""

    def __init__(self, form: StackForm, inequalities: int, ref: FloatArray) -> None:
        self.form = form
        self.ref = ref
        self.mats, self.cubes, self.vecs, self.packed, self.values = form.fed_workspace()
        mats, cubes, vecs, self.packed_ahead, self.values_ahead = form.fed_workspace(inequalities)
        self.ahead = mats, cubes, vecs
        self.index = np.arange(inequalities, dtype=np.int64)  # the inequalities' value rows
        self.q_next, self.move = np.zeros(form.dof), np.zeros(form.dof)
        self.fill: Fill = _unset
        self.fill_ahead: Fill = _unset

    def begin(self, b: kern.LevelBuffers, q: FloatArray, t: float) -> int:
        """The provider's feed at (q, t, ``b.ref``), then the rows into b's arrays."""
        self.fill(q, t)
        f = self.form
        return int(kern.evaluated_rows(f.rows, f.order, b.ineq, b.rates, b.box, q, self.mats,
                                       self.cubes, self.vecs, b.lb, b.ub, b.Gi, b.gi,
                                       b.floor))  # fmt: skip

    def predict(self, b: kern.LevelBuffers, q: FloatArray, dt: float, t_next: float) -> int:
        """The inequalities fed at ``q + dt b.qdot`` and ``t_next``, then the exact step's
        check (:func:`~baselines.qp_task_rows.ahead_rows`)."""
        np.multiply(dt, b.qdot, out=self.move)
        np.add(q, self.move, out=self.q_next)
        self.fill_ahead(self.q_next, t_next)
        mats, cubes, vecs = self.ahead
        return int(kern.ahead_rows(self.index, b.qdot, dt, b.floor, mats, cubes, vecs, b.Gi,
                                   b.gi, b.c))  # fmt: skip

    def kinematics(self) -> PackedKinematics:
        """The step's kinematics (a copy of the fed buffer; no SerialChain may overwrite it)."""
        return PackedKinematics.wrap(self.packed.copy())


def _unset(q: FloatArray, t: float) -> None:  # pragma: no cover - replaced by fed_tasks
    raise RuntimeError("FedTasks used before fed_tasks set its feeds")


def fed_tasks(
    provider: Any, tasks: Sequence[Any], inequalities: Sequence[Any], form: StackForm,
    ref: FloatArray,
) -> FedTasks | str:  # fmt: skip
    """The fed tasks over a provider with ``task_feed`` and ``evaluate_task`` hooks (``tasks``:
    the stack's tasks and monitors, ``inequalities`` its inequality tasks, ``form`` its
    chainless compiled form, ``ref`` the reference buffer the feeds read), or why there are
    none (a hook is missing or declined)."""
    name = type(provider).__name__
    if not callable(getattr(provider, "evaluate_task", None)):
        return f"{name} has a task_feed hook but no evaluate_task hook"
    fed = FedTasks(form, len(inequalities), ref)
    fill = provider.task_feed(list(tasks), form.max_dim, fed.packed, fed.values, ref)
    if isinstance(fill, str):
        return f"{name} declined to feed the tasks: {fill}"
    fed.fill = fill
    if inequalities:
        ahead = provider.task_feed(list(inequalities), form.max_dim, fed.packed_ahead,
                                   fed.values_ahead, ref)  # fmt: skip
        if isinstance(ahead, str):
            return f"{name} declined to feed the inequalities: {ahead}"
        fed.fill_ahead = ahead
    return fed
