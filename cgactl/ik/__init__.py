"""Inverse kinematics on CGA kinematics: :class:`CgaIK` (damped least squares with joint limits
and restarts, compiled), :class:`IKResult`, and the pose-error metric every IK method is
judged by (:func:`pose_error`).

- :mod:`cgactl.ik.kernels`: the compiled iteration, pose error and rotation logarithm;
- :mod:`cgactl.ik.solver`: the Python front end.
"""

from cgactl.ik.solver import (
    DEFAULT_TOLERANCE,
    CgaIK,
    IKResult,
    pose_error,
    pose_error_kernel,
    wrap_angles,
)

__all__ = [
    "DEFAULT_TOLERANCE",
    "CgaIK",
    "IKResult",
    "pose_error",
    "pose_error_kernel",
    "wrap_angles",
]
