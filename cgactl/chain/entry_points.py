"""The compiled entry points of the chain kernels :class:`~cgactl.chain.serial_chain.SerialChain`
calls, one per argument signature."""

from __future__ import annotations

import functools
from typing import Any

from cgactl.chain import kernels as ck
from cgactl.kernel_entry import entry_point


@functools.cache
def compiled_kernels() -> dict[str, Any]:
    """The kernels for the signatures below, called without numba's type dispatch (~100 ns
    saved per call; the callers guarantee the argument types). Compiled (or loaded from
    numba's cache) when the first chain is built, not at import."""
    return {
        "pose_one": entry_point(ck.pose_one, _SIG_POSE),
        "pose_batch": entry_point(ck.pose_batch, _SIG_POSE_N),
        "kin_batch": entry_point(ck.kinematics_batch, _SIG_KIN_N),
        "kin_packed": entry_point(ck.kinematics_packed, _SIG_PACKED),
        "lines_batch": entry_point(ck.joint_lines_batch, _SIG_LINES_N),
    }


_SIG_POSE = "int64(float64[::1], float64[:], float64[:, ::1])"
_SIG_POSE_N = "int64(float64[::1], float64[:, :], float64[:, :, ::1])"
_SIG_KIN_N = (
    "int64(float64[::1], float64[:, :], float64[:, :, ::1], float64[:, ::1], float64[:, :, ::1],"
    " float64[:, :, ::1])"
)
_SIG_PACKED = "int64(float64[::1], float64[:], float64[::1])"
_SIG_LINES_N = "int64(float64[::1], float64[:, :], float64[:, :, ::1])"
