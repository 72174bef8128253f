"""The task QP fast path's tasks over a provider numba cannot call (Pinocchio): its ``task_feed``.

The provider's ``task_feed`` hook (:mod:`cgactl.control.compiled.task_feed`; Pinocchio's fills
its kinematics and runs the compiled Euclidean twins of :mod:`baselines.compiled_twins`) writes
the kinematics and every task's value into the flat buffers behind the work arrays
(:func:`cgactl.control.compiled.task_layout.fed_workspace`); the rows of
:mod:`baselines.qp_task_rows` follow in one numba call. The exact step's check at the
predicted state ``q + dt q̇`` is a second feed of the inequalities alone (as the Python path
evaluates them) into separate buffers, then :func:`~baselines.qp_task_rows.ahead_rows`.
:class:`FedTasks` is what :class:`baselines.qp_task_fast.TaskQPFastPath` calls.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines import qp_task_rows as kern
from cgactl.chain.result import PackedKinematics
from cgactl.control.compiled import layout as lay
from cgactl.control.compiled.task_form import StackForm

if TYPE_CHECKING:
    from cgactl.baselines.qp_task_fast import TaskQPFastPath

FloatArray = NDArray[np.float64]
Fill = Callable[[FloatArray, float], None]
_new = object.__new__


class FedTasks:
    """The tasks of a TaskQPController over a ``task_feed`` provider for
    :class:`~baselines.qp_task_fast.TaskQPFastPath` (made by :func:`fed_tasks`): the work
    arrays of the step and of the predicted state, :meth:`begin`, :meth:`predict` and the
    step's :meth:`kinematics`."""

    def __init__(self, form: StackForm, inequalities: int) -> None:
        self.form = form
        self.ref = np.zeros(lay.REF_SIZE)
        self.mats, self.cubes, self.vecs, self.packed, self.values = form.fed_workspace()
        mats, cubes, vecs, self.packed_ahead, self.values_ahead = form.fed_workspace(inequalities)
        self.ahead = mats, cubes, vecs
        self.index = np.arange(inequalities, dtype=np.int64)  # the inequalities' value rows
        self.q_next, self.move = np.zeros(form.dof), np.zeros(form.dof)
        self.fill: Fill = _unset
        self.fill_ahead: Fill = _unset

    def begin(self, fp: TaskQPFastPath, q: FloatArray, t: float) -> int:
        """The provider's feed at (q, t, ``self.ref``), then the rows into fp's buffers."""
        self.fill(q, t)
        f = self.form
        return int(kern.evaluated_rows(f.rows, f.order, fp.ineq, fp.rates, fp.box, q, self.mats,
                                       self.cubes, self.vecs, fp.lb, fp.ub, fp.Gi, fp.gi,
                                       fp.floor))  # fmt: skip

    def predict(self, fp: TaskQPFastPath, q: FloatArray, dt: float, t_next: float) -> int:
        """The inequalities fed at ``q + dt fp.qdot`` and ``t_next``, then the exact step's
        check (:func:`~baselines.qp_task_rows.ahead_rows`)."""
        np.multiply(dt, fp.qdot, out=self.move)
        np.add(q, self.move, out=self.q_next)
        self.fill_ahead(self.q_next, t_next)
        mats, cubes, vecs = self.ahead
        return int(kern.ahead_rows(self.index, fp.qdot, dt, fp.floor, mats, cubes, vecs, fp.Gi,
                                   fp.gi, fp.c))  # fmt: skip

    def kinematics(self) -> PackedKinematics:
        """The step's kinematics (a copy of the fed buffer)."""
        kin = _new(PackedKinematics)
        d = kin.__dict__
        d["_packed"] = self.packed.copy()
        d["_owner"] = None  # no SerialChain's buffer: ``kinematics(q, out=...)`` refuses it
        return kin


def _unset(q: FloatArray, t: float) -> None:  # pragma: no cover - replaced by fed_tasks
    raise RuntimeError("FedTasks used before fed_tasks set its feeds")


def fed_tasks(controller: Any, form: StackForm) -> FedTasks | str:
    """The fed tasks of a TaskQPController whose kinematics has a ``task_feed`` hook (``form``:
    its stack's chainless compiled form), or why it has none (the hook declined)."""
    provider = controller.kinematics
    if controller._hook is None:
        return f"{type(provider).__name__} has a task_feed hook but no evaluate_task hook"
    inequalities = [controller.law.tasks[i] for i in controller._inequalities]
    tasks = FedTasks(form, len(inequalities))
    fill = provider.task_feed(controller._all, form.max_dim, tasks.packed, tasks.values,
                              tasks.ref)  # fmt: skip
    if isinstance(fill, str):
        return f"{type(provider).__name__} declined to feed the tasks: {fill}"
    tasks.fill = fill
    if inequalities:
        ahead = provider.task_feed(inequalities, form.max_dim, tasks.packed_ahead,
                                   tasks.values_ahead, tasks.ref)  # fmt: skip
        if isinstance(ahead, str):
            return f"{type(provider).__name__} declined to feed the inequalities: {ahead}"
        tasks.fill_ahead = ahead
    return tasks
