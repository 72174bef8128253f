"""``outside_sphere`` inequality (QP methods): the tool point keeps clear of a spherical obstacle.

Constraint value (1 row, [m]): the clearance ``sqrt(ρ² − 2 X'·s) − ρ`` = |x' − c| − ρ ≥ 0 (as
:class:`PointOnSphere`), kept with the velocity damper ``ḣ ≥ −γ h``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from numpy.typing import ArrayLike

from cgactl.control.tasks.base import InequalityBase, TaskInput, TaskValue
from cgactl.control.tasks.kernel import TaskKernel, shipped
from cgactl.control.tasks.point_on_sphere import (
    SphereTarget,
    pack_sphere,
    point_sphere_value,
    sphere_kernel,
)
from cgactl.control.tasks.schema import CENTRE, RADIUS, TaskKind, shipped_kind, target_args


class OutsideSphere(InequalityBase):
    """Tool point outside a sphere (see the module docstring)."""

    type: ClassVar[str] = "outside_sphere"

    def __init__(
        self,
        sphere: Any = None,
        *,
        centre: ArrayLike | None = None,
        radius: float | None = None,
        velocity: ArrayLike | None = None,
        rate: float = 1.0,
        name: str | None = None,
    ) -> None:
        super().__init__(name=name, rate=rate)
        self.target = SphereTarget(sphere, centre, radius, velocity, f"task {self.name!r}")

    def evaluate(self, state: TaskInput) -> TaskValue:
        return point_sphere_value(state, self.target)


KERNEL = shipped(TaskKernel(OutsideSphere, 12.0, sphere_kernel, pack_sphere, reads_point=True))


def _build(v: Mapping[str, Any]) -> OutsideSphere:
    return OutsideSphere(centre=v["centre"], radius=v["radius"], **target_args(v, inequality=True))


STUDY = shipped_kind(TaskKind(
    "outside_sphere",
    "tool point outside a spherical obstacle: |x' − c| − ρ ≥ 0 [length] (QP only)",
    (CENTRE, RADIUS), _build, entity="sphere", inequality=True,
))  # fmt: skip
