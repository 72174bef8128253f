"""The Euclidean twin of :class:`~cgactl.control.tasks.OutsideSphere`: the distance to the
sphere, as :mod:`.point_on_sphere` (the inequality d ≥ 0 is the controller's)."""

from __future__ import annotations

from cgactl.baselines.twins.parts import pack_sphere
from cgactl.baselines.twins.point_on_sphere import sphere_twin
from cgactl.baselines.twins.record import EuclideanTwin, shipped
from cgactl.control.tasks import OutsideSphere

TWIN = shipped(EuclideanTwin(OutsideSphere, 12.0, sphere_twin, pack_sphere))
