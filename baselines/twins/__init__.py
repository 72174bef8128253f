"""The Euclidean twin of every task type, on Pinocchio's kinematics: the ``pinocchio``
method's own implementation of the tasks (distances and cross products, no cgactl algebra).

One file per type holds its record (:class:`~.record.EuclideanTwin`): the ``njit`` kernel,
written once, its type code and its packer. The compiled task-list step calls the kernels
through one generated dispatch (:mod:`.dispatch`); the Python path calls the same kernel for
one task (:func:`evaluate_twin`). Kernels read the tool point x, the tool line (n, m), J_x and
J_w = ω (Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobian moved to the tool point).
"""

from __future__ import annotations

from cgactl.baselines.twins import (  # noqa: F401  # each file registers its twin
    above_plane,
    axis_in_plane,
    axis_on_line,
    axis_tangent_to_sphere,
    axis_through_point,
    direction,
    inside_sphere,
    line,
    outside_sphere,
    point_on_circle,
    point_on_line,
    point_on_plane,
    point_on_sphere,
    pose,
    position,
    posture,
)  # fmt: skip
from cgactl.baselines.twins.dispatch import compiled_twins, twin_of, twin_rows
from cgactl.baselines.twins.python_path import evaluate_twin
from cgactl.baselines.twins.record import EUCLIDEAN_TWINS, EuclideanTwin, PythonTwin

__all__ = ["EUCLIDEAN_TWINS", "EuclideanTwin", "PythonTwin", "compiled_twins", "evaluate_twin",
           "twin_of", "twin_rows"]  # fmt: skip
