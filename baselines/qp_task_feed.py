"""The task QP fast path's tasks over a provider numba cannot call (Pinocchio): its ``task_feed``.

The provider's ``task_feed`` hook (:mod:`cgactl.control.compiled.task_feed`; Pinocchio's fills
its kinematics and runs the compiled Euclidean twins of :mod:`baselines.twins`) writes
the kinematics and every task's value into the flat buffers behind the work arrays
(:meth:`cgactl.control.compiled.task_form.StackForm.workspace`); the rows of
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
from cgactl.control.compiled import task_layout as tl
from cgactl.control.compiled.task_form import StackForm

FloatArray = NDArray[np.float64]
Fill = Callable[[FloatArray, float], None]


class FedTasks:
    """The tasks of a TaskQPController over a ``task_feed`` provider for
    :class:`~baselines.qp_task_fast.TaskQPFastPath` (made by :func:`fed_tasks`): the work
    arrays of the step (with ``qdot`` and ``diag``, views of one buffer ``work``) and of the
    predicted state, :meth:`begin`, :meth:`predict` and the
    step's :meth:`kinematics`."""

    def __init__(self, form: StackForm, inequalities: int, ref: FloatArray) -> None:
        self.form = form
        self.ref = ref
        ws = form.workspace((form.dof, tl.DIAG_SIZE))
        self.work, self.mats, self.cubes, self.vecs = ws.work, ws.mats, ws.cubes, ws.vecs
        self.qdot, self.diag = ws.extras
        self.packed, self.values = ws.kinematics, ws.values
        ahead = form.workspace(n_tasks=inequalities)
        self.ahead = ahead.mats, ahead.cubes, ahead.vecs
        self.packed_ahead, self.values_ahead = ahead.kinematics, ahead.values
        self.index = np.arange(inequalities, dtype=np.int64)  # the inequalities' value rows
        self.q_next, self.move = np.zeros(form.dof), np.zeros(form.dof)
        self.fill: Fill = _unset
        self.fill_ahead: Fill = _unset

    def bind(self, b: kern.LevelBuffers) -> None:
        """Take b's arrays for every later call (the rows' arguments are built here, once)."""
        f = self.form
        self.b = b
        self._rows: tuple[Any, ...] = (f.rows, f.order, b.ineq, b.rates, b.box)
        self._rowed: tuple[Any, ...] = (
            self.mats, self.cubes, self.vecs, b.lb, b.ub, b.Gi, b.gi, b.floor, f.stack,
            f.measured, b.ref, self.diag, b.lev, b.held, b.eps, b.qdot, b.P, b.p, b.Px, b.lo,
            b.hi, b.Ax, b.Gk,
        )  # fmt: skip

    def begin(self, q: FloatArray, t: float) -> int:
        """The provider's feed at (q, t, the bound buffers' ``ref``), then the rows and the
        first level's QP into their arrays and the diagnostics into ``diag``."""
        self.fill(q, t)
        rows: Any = kern.rows_and_diagnostics  # a numba dispatcher: its arguments above
        return int(rows(*self._rows, q, *self._rowed))

    def predict(self, q: FloatArray, dt: float, t_next: float) -> int:
        """The inequalities fed at ``q + dt b.qdot`` and ``t_next``, then the exact step's
        check (:func:`~baselines.qp_task_rows.ahead_rows`)."""
        b = self.b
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
