"""Inverse kinematics on CGA kinematics: :class:`CgaIK` (damped least squares with joint limits
and restarts, compiled), :class:`IKResult`, and the pose-error metric every IK method is
judged by (:func:`pose_error`).

- :mod:`cgactl.ik.kernels`: the compiled iteration, pose error and rotation logarithm;
- :mod:`cgactl.ik.task_kernels`: the same iteration on a task list's stacked residuals (IK to
  geometric primitives), :mod:`cgactl.ik.task_rows` its packing;
- :mod:`cgactl.ik.solver`: the Python front end (:class:`BatchResult` of ``solve_many``).
"""

from cgactl.ik.solver import (
    DEFAULT_TOLERANCE,
    TASK_TOLERANCE,
    BatchResult,
    CgaIK,
    IKResult,
    pose_error,
    pose_error_kernel,
    wrap_angles,
)

__all__ = [
    "DEFAULT_TOLERANCE",
    "TASK_TOLERANCE",
    "BatchResult",
    "CgaIK",
    "IKResult",
    "pose_error",
    "pose_error_kernel",
    "wrap_angles",
]
