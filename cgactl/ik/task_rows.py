"""The tasks of an IK-to-primitives solve packed for the compiled iteration: each task's row of
:mod:`cgactl.control.compiled.task_layout` (the task list's own packing), the chain's tool point
and line in the tip frame, and the checks that the list can be solved as IK."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.serial_chain import SerialChain
from cgactl.conformal import up_coefficients
from cgactl.control.compiled import task_layout as tl
from cgactl.control.compiled.task_form import task_row
from cgactl.control.tasks import EQUALITY
from cgactl.entities.line import plucker_to_blades
from cgactl.errors import InvalidInputError

FloatArray = NDArray[np.float64]


def pack_tasks(chain: SerialChain, tasks: Sequence[Any]) -> tuple[FloatArray, FloatArray, int]:
    """``(rows (n_tasks, size), homes (2, 32), residual rows m)`` of ``tasks`` on ``chain``.

    InvalidInputError for an empty list, an inequality, a task that follows the study's
    reference (IK needs a fixed target) or a task with no compiled form (a plugin's task)."""
    if isinstance(tasks, (str, bytes)) or not isinstance(tasks, Sequence) or not tasks:
        raise InvalidInputError("tasks must be a non-empty sequence of cgactl.control.tasks")
    dof = int(chain.dof)
    max_dim = max(max(int(getattr(t, "dim", 0)) for t in tasks), dof)
    rows = []
    for task in tasks:
        name = getattr(task, "name", type(task).__name__)
        if getattr(task, "kind", None) != EQUALITY:
            raise InvalidInputError(f"task {name!r}: IK solves equality tasks only")
        row = task_row(task, tl.row_size(max_dim), dof, False)
        if isinstance(row, str):
            raise InvalidInputError(row)
        if row[tl.T_FOLLOW] == 1.0:
            raise InvalidInputError(
                f"task {name!r} follows the study's reference; give it a fixed target for IK"
            )
        rows.append(row)
    homes = np.stack([
        up_coefficients(np.asarray(chain.ee_point, dtype=np.float64)),
        np.asarray(plucker_to_blades(chain.ee_line), dtype=np.float64),
    ])  # fmt: skip
    table = np.ascontiguousarray(np.array(rows))
    return table, np.ascontiguousarray(homes), int(table[:, tl.T_DIM].sum())
