"""The Euclidean twin of a task type (the ``pinocchio`` method's implementation of it, no
cgactl algebra): one record per type, held in the twin's own file, and the registry of them.

A twin is one ``njit`` kernel, written once, which both of the ``pinocchio`` method's paths
call: the compiled task-list step through the generated dispatch
(:mod:`baselines.twins.dispatch`) and the Python path through
:func:`baselines.twins.python_path.evaluate_twin`. Its contract::

    kernel(row, q, t, ref, kin, res, jac, ff, ind, bas) -> None

reads the task's packed row (``W_*`` below), q [rad], t [s], the reference sample ``ref``
(:mod:`cgactl.control.compiled.layout` ``R_*``) and the provider's packed kinematics ``kin``
(pose 16 | tool point x 3 [m] | tool line (n, m) 6 | [J_x; J_w] 6·dof | J_L 6·dof), and writes
the residual ``res[:dim]``, Jacobian ``jac[:dim]``, feed-forward ``ff[:dim]``, independent rows
``ind[:independent_rows]`` and (``basis``) the basis ``bas`` of the rows the task is solved on.
Divisions follow numpy's rules: a degenerate configuration gives inf or NaN, which fails the
compiled step (the Python path then raises the record's ``fails`` error, or the controller's
non-finite error).

A plugin registers its twin in the entry-point group ``cgactl.euclidean_tasks``: a record
(type codes from :data:`PLUGIN_CODES` on) runs compiled, a plain function
``twin(task, state) -> TaskValue`` runs on the Python path only, and the compiled step says so.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.control.tasks import TaskInput, TaskValue
from cgactl.errors import CgaError, InvalidInputError
from cgactl.numba_cache import freeze_folder
from cgactl.registry import Registry

# Every twin file imports this one before its kernels: they call parts.py and each other's
# files, so numba files them under the digest of the whole folder.
freeze_folder(Path(__file__).parent)

FloatArray = NDArray[np.float64]

# ---- one twin row
W_CODE, W_FOLLOW = 0, 1  # the type code; 1: the target is the reference sample
W_VEL = 2  # (3,) [m/s] the target's velocity
W_A = 5  # (3,) point, centre, normal or direction
W_B = 8  # (3,) a line's moment, a circle's centre, a pose's inverse target (x, y, z)
W_S = 11  # offset or radius [m], a pose's inverse target w
W_Q = 12  # (dof,) a posture's q_ref [rad]
#: The type codes of the shipped twins are below this; a plugin's are this or more.
PLUGIN_CODES = 100.0


@dataclass(frozen=True)
class EuclideanTwin:
    """The Euclidean twin of one task type.

    Attributes:
        task_class: the class it evaluates (exactly this class on the compiled path).
        code: the type code written in the row's ``W_CODE``.
        evaluate: the ``njit`` kernel (the contract in this module's docstring).
        pack: ``(task, row, dof) -> None | str``: writes the task's target into the row's
            ``W_*`` slots after ``W_CODE``, or says why it cannot.
        basis: the kernel writes the basis of the rows the task is solved on.
        fails: the error of a non-finite residual on the Python path (a degenerate
            configuration the kernel marks with NaN), or None for the controller's own.
    """

    task_class: type[Any]
    code: float
    evaluate: Any
    pack: Callable[[Any, FloatArray, int], str | None]
    basis: bool = False
    fails: Callable[[Any], CgaError] | None = None

    @property
    def type(self) -> str:
        """The task type (the class's ``type``)."""
        return str(self.task_class.type)


#: A twin without a kernel: Python only.
PythonTwin = Callable[[Any, TaskInput], TaskValue]


def _check(entry: Any) -> None:
    if isinstance(entry, EuclideanTwin):
        if not hasattr(entry.evaluate, "py_func"):
            raise InvalidInputError(f"Euclidean twin {entry.type!r}: evaluate must be njit")
    elif not callable(entry):
        raise InvalidInputError(
            f"a Euclidean twin must be an EuclideanTwin or a function, got {entry!r}"
        )


#: Every task type's twin, by its ``type``: the shipped ones (registered by their files) and
#: plugins of the entry-point group ``cgactl.euclidean_tasks``.
EUCLIDEAN_TWINS: Registry[EuclideanTwin | PythonTwin] = Registry(
    "Euclidean task twin", "cgactl.euclidean_tasks", _check
)


def shipped(twin: EuclideanTwin) -> EuclideanTwin:
    """Register a shipped twin under its type; returns it."""
    EUCLIDEAN_TWINS.register(twin.type, twin)
    return twin
