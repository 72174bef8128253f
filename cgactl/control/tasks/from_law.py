"""The task list of a :class:`~cgactl.control.TaskLaw`, what :meth:`TaskLaw.tasks` returns."""

from __future__ import annotations

from typing import Any

import numpy as np

from cgactl.control.law import TASK_LIST, TaskLaw
from cgactl.control.tasks.direction import DirectionTask
from cgactl.control.tasks.line import LineTask
from cgactl.control.tasks.position import PositionTask


def law_tasks(law: TaskLaw) -> list[Any]:
    """``PositionTask`` with k1, ``DirectionTask`` or ``LineTask`` with k2 following the
    reference (in the ``"priority"`` combination the orientation at priority 1), as chosen by
    the law's combination."""
    position = PositionTask(name="position", gain=np.asarray(law.k1))
    second = 1 if law.combination == "priority" else 0
    orientation: Any = (
        DirectionTask(name="orientation", gain=np.asarray(law.k2), priority=second)
        if law.orientation_mode == "direction"
        else LineTask(name="orientation", gain=np.asarray(law.k2), priority=second)
    )
    chosen = {"position": [position], "orientation": [orientation]}
    return chosen.get(law.combination, [position, orientation])


TASK_LIST.append(law_tasks)  # the hook of cgactl.control.law
