"""The compiled form of a task type, held in the task's own file: its kernel, type code and
packer (one record per type), and the registry the compiled engine builds its dispatch from.

A record is found in the registry by its class's ``type`` and names that class, so a subclass
(whose ``evaluate`` may differ) is not taken for it; a class without a record gives the reason
in its ``no_kernel``. The engine (:mod:`cgactl.control.compiled.task_eval`) calls the kernel of
every registered record from one generated dispatch, so a plugin's task registered in the
entry-point group ``cgactl.task_kernels`` runs compiled like a shipped one:

    [project.entry-points."cgactl.task_kernels"]
    height = "my_package.height_task:KERNEL"

The kernel's contract (an ``njit`` function; ``row`` is the task's packed row of
:mod:`cgactl.control.compiled.task_layout`)::

    kernel(row, q, t, ref, kin, work, out) -> int

reads q [rad], t [s], the reference sample ``ref`` (:mod:`cgactl.control.compiled.layout`)
and ``kin = (pl, JL, Jxw, pose, XS, LS)``: the point and line ``pl`` (x' [m], n, m), J_L,
[J_x; J_w], the pose, the carried tool point ``XS = [X' | dX'/dq]`` and line
``LS = [L' | dL'/dq]`` (32, dof + 1); ``work = (now, rate, now2, rate2, B)`` is scratch (four
(32,) and one (6,)); it writes into ``out = (res, jac, ff, ind, bas)``: the residual
``res[:dim]``, Jacobian ``jac[:dim]``, feed-forward ``ff[:dim]``, independent rows
``ind[:nind]`` and (``basis``) the basis ``bas`` of the rows it is solved on. It returns
``layout.OK``, or ``layout.FAIL_TASK`` (the step is then replayed in Python, which raises the
task's specific error). The positions in the tuples are
``cgactl.control.compiled.task_parts.KIN_*``, ``WORK_*`` and ``OUT_*``, and that module's
pieces (product columns, a moving entity at t, Plücker readings) are shared by every kernel.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import InvalidInputError
from cgactl.registry import Registry

FloatArray = NDArray[np.float64]
#: The type codes of the shipped kernels are below this; a plugin's are assigned from it on.
PLUGIN_CODES = 100.0


@dataclass(frozen=True)
class TaskKernel:
    """The compiled form of one task type.

    Attributes:
        task_class: the class it evaluates (exactly this class; a subclass has none).
        code: the type code written in the row's ``T_CODE`` (shipped types: below
            :data:`PLUGIN_CODES`; a plugin's 0: the registry assigns one).
        evaluate: the ``njit`` kernel (the contract in this module's docstring).
        pack: ``(task, row, dof) -> None | str``: writes the task's target into the row's
            ``T_*`` slots (the header is written by the engine), or says why it cannot.
        reads_point: the kernel reads the carried tool point ``XS``.
        reads_line: the kernel reads the carried tool line ``LS``.
        basis: the task is solved on its independent rows in the basis the kernel writes to
            ``bas`` (the look-at task), not on its Jacobian.
        same_rows: its Jacobian is its independent rows, or ``basis`` puts it there (a first
            level of only such tasks gives the diagnostics' singular values from its own SVD).
    """

    task_class: type[Any]
    code: float
    evaluate: Any
    pack: Callable[[Any, FloatArray, int], str | None]
    reads_point: bool = False
    reads_line: bool = False
    basis: bool = False
    same_rows: bool = False

    @property
    def type(self) -> str:
        """The task type (the class's ``type``)."""
        return str(self.task_class.type)


def _check(kernel: TaskKernel) -> None:
    if not isinstance(kernel, TaskKernel):
        raise InvalidInputError(f"a task kernel entry must be a TaskKernel, got {kernel!r}")
    if not hasattr(kernel.evaluate, "py_func"):
        raise InvalidInputError(f"task kernel {kernel.type!r}: evaluate must be an njit function")


#: Every task type with a kernel, by its ``type``: the shipped ones (registered by their
#: files) and plugins of the entry-point group ``cgactl.task_kernels``.
TASK_KERNELS: Registry[TaskKernel] = Registry("task kernel", "cgactl.task_kernels", _check)


def shipped(kernel: TaskKernel) -> TaskKernel:
    """Register a shipped task's record under its type; returns it."""
    return TASK_KERNELS.register(kernel.type, kernel)


def kernel_of(task: Any) -> TaskKernel | str:
    """The registered record of ``task``'s type, or why it has none."""
    cls = type(task)
    name = getattr(task, "name", cls.__name__)
    own = getattr(cls, "type", None)
    if isinstance(own, str) and own in TASK_KERNELS:
        record = TASK_KERNELS.get(own)
        if record.task_class is cls:
            return record
    why = getattr(cls, "no_kernel", "")
    detail = f": {why}" if why else ""
    return f"task {name!r} ({cls.__name__}) has no compiled form{detail}"
