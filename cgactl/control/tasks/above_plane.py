"""``above_plane`` inequality (QP methods): the tool point stays in the half-space n·x ≥ d.

Constraint value (1 row, [m]): ``X'·π`` = n·x' − d ≥ 0 (as :class:`PointOnPlane`), kept with the
velocity damper ``ḣ ≥ −γ h``: the distance to the plane may shrink at most at the rate γ·h.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from numpy.typing import ArrayLike

from cgactl.control.tasks.base import InequalityBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.point_on_plane import (
    PlaneTarget,
    pack_plane,
    plane_kernel,
    point_plane_value,
)
from cgactl.control.tasks.schema import NORMAL, OFFSET, TaskKind, shipped_kind, target_args


class AbovePlane(InequalityBase):
    """Tool point on the side of a plane its normal points to (see the module docstring)."""

    type: ClassVar[str] = "above_plane"

    def __init__(
        self,
        plane: Any = None,
        *,
        normal: ArrayLike | None = None,
        offset: float | None = None,
        velocity: ArrayLike | None = None,
        rate: float = 1.0,
        name: str | None = None,
    ) -> None:
        super().__init__(name=name, rate=rate)
        self.target = PlaneTarget(plane, normal, offset, velocity, f"task {self.name!r}")

    def evaluate(self, state: TaskInput) -> TaskValue:
        return point_plane_value(state, self.target)


KERNEL = shipped(TaskKernel(AbovePlane, 14.0, plane_kernel, pack_plane, reads_point=True))


def _build(v: Mapping[str, Any]) -> AbovePlane:
    return AbovePlane(normal=v["normal"], offset=v["offset"], **target_args(v, inequality=True))


STUDY = shipped_kind(TaskKind(
    "above_plane", "tool point in the half-space n·x ≥ d: n·x' − d ≥ 0 [length] (QP only)",
    (NORMAL, OFFSET), _build, entity="plane", inequality=True,
))  # fmt: skip
