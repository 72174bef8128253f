"""cgactl: robot kinematics and pose control in Conformal Geometric Algebra G(4,1).

Conventions (docs/conventions.md): e1..e4 square to +1 and e5 to -1, ``einf = e4 + e5``,
``e0 = (e5 - e4)/2`` (einf·e0 = -1), ``|`` is the Hestenes inner product, motors
``M = exp(-q L/2)`` rotate right-handed about their line, and points are ``up(x)``.

``import cgactl`` needs numpy and numba only; Pinocchio is imported by
``SerialChain.from_pinocchio`` when called.
"""

import cgactl.numba_cache  # noqa: F401  # first: files the kernels before any is decorated
from cgactl.chain.model_chain import ModelChain
from cgactl.chain.result import ChainKinematics
from cgactl.chain.serial_chain import SerialChain
from cgactl.conformal import E, I, Ie, down, e0, e1, e2, e3, e4, e5, einf, up
from cgactl.entities import (
    circle_center_radius_normal,
    circle_from_spheres,
    circle_through,
    ipns_to_opns,
    lies_on,
    line,
    line_from_plucker,
    line_plucker,
    line_through,
    normalize_point,
    opns_to_ipns,
    plane,
    plane_normal_distance,
    plane_through,
    point,
    point_circle_distance,
    point_line_distance,
    point_pair,
    point_pair_points,
    point_plane_distance,
    point_sphere_distance,
    sphere,
    sphere_center_radius,
    sphere_through,
)
from cgactl.errors import CgaError
from cgactl.motors import (
    apply,
    compose,
    motor_exp,
    motor_from_line,
    motor_from_matrix,
    motor_log,
    motor_to_matrix,
    rotor,
    screw_motor,
    translator,
)
from cgactl.multivector import Multivector
from cgactl.reflection import reflect

__all__ = [
    "CgaError",
    "ChainKinematics",
    "E",
    "I",
    "Ie",
    "ModelChain",
    "Multivector",
    "SerialChain",
    "apply",
    "circle_center_radius_normal",
    "circle_from_spheres",
    "circle_through",
    "compose",
    "down",
    "e0",
    "e1",
    "e2",
    "e3",
    "e4",
    "e5",
    "einf",
    "ipns_to_opns",
    "lies_on",
    "line",
    "line_from_plucker",
    "line_plucker",
    "line_through",
    "motor_exp",
    "motor_from_line",
    "motor_from_matrix",
    "motor_log",
    "motor_to_matrix",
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
    "reflect",
    "rotor",
    "screw_motor",
    "sphere",
    "sphere_center_radius",
    "sphere_through",
    "translator",
    "up",
]
__version__ = "0.1.0"
