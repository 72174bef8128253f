"""Geometric entities of the conformal model (paper section 3): constructors, parameter
extraction, IPNS ↔ OPNS conversion, distances and incidence.

Every constructor returns the IPNS form; ``ipns_to_opns`` gives the OPNS blade. Extraction
functions accept either form (they tell them apart by grade).
"""

from cgactl.entities.circle import circle_center_radius_normal, circle_from_spheres, circle_through
from cgactl.entities.distances import (
    lies_on,
    point_circle_distance,
    point_line_distance,
    point_plane_distance,
    point_sphere_distance,
)
from cgactl.entities.duality import ipns_to_opns, opns_to_ipns
from cgactl.entities.line import line, line_from_plucker, line_plucker, line_through
from cgactl.entities.plane import plane, plane_normal_distance, plane_through
from cgactl.entities.point import normalize_point, point
from cgactl.entities.point_pair import point_pair, point_pair_points
from cgactl.entities.sphere import sphere, sphere_center_radius, sphere_through

__all__ = [
    "circle_center_radius_normal",
    "circle_from_spheres",
    "circle_through",
    "ipns_to_opns",
    "lies_on",
    "line",
    "line_from_plucker",
    "line_plucker",
    "line_through",
    "normalize_point",
    "opns_to_ipns",
    "plane",
    "plane_normal_distance",
    "plane_through",
    "point",
    "point_circle_distance",
    "point_line_distance",
    "point_pair",
    "point_pair_points",
    "point_plane_distance",
    "point_sphere_distance",
    "sphere",
    "sphere_center_radius",
    "sphere_through",
]
