"""The Euclidean twin of :class:`~cgactl.control.tasks.AbovePlane`: the tool point's height
over the plane, as :mod:`.point_on_plane` (the inequality h ≥ 0 is the controller's)."""

from __future__ import annotations

from cgactl.baselines.twins.parts import pack_plane
from cgactl.baselines.twins.point_on_plane import plane_twin
from cgactl.baselines.twins.record import EuclideanTwin, shipped
from cgactl.control.tasks import AbovePlane

TWIN = shipped(EuclideanTwin(AbovePlane, 14.0, plane_twin, pack_plane))
