"""``inside_sphere`` inequality (QP methods): the tool point stays inside a sphere (a workspace
bound).

Constraint value (1 row, [m]): ``ρ − sqrt(ρ² − 2 X'·s)`` = ρ − |x' − c| ≥ 0 (minus the
:class:`PointOnSphere` residual), kept with the velocity damper ``ḣ ≥ −γ h``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.task_parts as tp
from cgactl.control.tasks.base import TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.outside_sphere import OutsideSphere
from cgactl.control.tasks.point_on_sphere import pack_sphere, sphere_distance
from cgactl.control.tasks.schema import CENTRE, RADIUS, TaskKind, shipped_kind, target_args

FloatArray = NDArray[np.float64]
Arrays = tuple[FloatArray, ...]


class InsideSphere(OutsideSphere):
    """Tool point inside a sphere (see the module docstring; the arguments of
    :class:`OutsideSphere`)."""

    type: ClassVar[str] = "inside_sphere"

    def evaluate(self, state: TaskInput) -> TaskValue:
        e, J, rate, _, _ = super().evaluate(state)
        return TaskValue(-e, -J, -rate, -J)


@njit(cache=True)
def inside_sphere_kernel(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: Arrays, work: Arrays,
    out: Arrays,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The compiled inside_sphere: ρ − |x' − c|."""
    XS = kin[tp.KIN_XS]
    now, rate = work[tp.WORK_NOW], work[tp.WORK_RATE]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    return sphere_distance(row, q, t, XS, now, rate, res, jac, ff, ind, -1.0)


KERNEL = shipped(TaskKernel(InsideSphere, 13.0, inside_sphere_kernel, pack_sphere,
                            reads_point=True))  # fmt: skip


def _build(v: Mapping[str, Any]) -> InsideSphere:
    return InsideSphere(centre=v["centre"], radius=v["radius"], **target_args(v, inequality=True))


STUDY = shipped_kind(TaskKind(
    "inside_sphere", "tool point inside a sphere: ρ − |x' − c| ≥ 0 [length] (QP only)",
    (CENTRE, RADIUS), _build, entity="sphere", inequality=True, reach="ball",
))  # fmt: skip
