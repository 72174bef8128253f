"""The Euclidean twin of :class:`~cgactl.control.tasks.PoseTask`: (x − x_ref, 2 sgn(w) v) of
the error quaternion q' q_ref⁻¹ = (w, v) (Pinocchio's quaternions), with the Jacobian
[J_x; sgn(w)(w I − [v]×) J_w]."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.parts import cross_cols, unpack
from cgactl.baselines.twins.position import pack_position, position_twin
from cgactl.baselines.twins.record import W_B, W_S, EuclideanTwin, shipped
from cgactl.control.tasks import PoseTask

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def quaternion(R: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """(x, y, z, w) of the rotation matrix R, Eigen's ``Quaternion(R)`` (as ``pin.Quaternion``)."""
    q = np.empty(4)
    t = R[0, 0] + R[1, 1] + R[2, 2]
    if t > 0.0:
        t = math.sqrt(t + 1.0)
        q[3] = 0.5 * t
        t = 0.5 / t
        q[0] = (R[2, 1] - R[1, 2]) * t
        q[1] = (R[0, 2] - R[2, 0]) * t
        q[2] = (R[1, 0] - R[0, 1]) * t
        return q
    i = 0
    if R[1, 1] > R[0, 0]:
        i = 1
    if R[2, 2] > R[i, i]:
        i = 2
    j = (i + 1) % 3
    k = (j + 1) % 3
    t = math.sqrt(R[i, i] - R[j, j] - R[k, k] + 1.0)
    q[i] = 0.5 * t
    t = 0.5 / t
    q[3] = (R[k, j] - R[j, k]) * t
    q[j] = (R[j, i] + R[i, j]) * t
    q[k] = (R[k, i] + R[i, k]) * t
    return q


@njit(cache=True, error_model="numpy")
def pose_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    position_twin(row, q, t, ref, kin, res, jac, ff, ind, bas)
    dof = q.shape[0]
    _, _, _, J_w = unpack(kin, dof)
    qa = quaternion(kin[:16].reshape(4, 4)[:3, :3].copy())
    qb = np.array([row[W_B], row[W_B + 1], row[W_B + 2], row[W_S]])
    qw = qa[3] * qb[3] - qa[0] * qb[0] - qa[1] * qb[1] - qa[2] * qb[2]
    qv = np.array([
        qa[3] * qb[0] + qa[0] * qb[3] + qa[1] * qb[2] - qa[2] * qb[1],
        qa[3] * qb[1] + qa[1] * qb[3] + qa[2] * qb[0] - qa[0] * qb[2],
        qa[3] * qb[2] + qa[2] * qb[3] + qa[0] * qb[1] - qa[1] * qb[0],
    ])  # fmt: skip
    flip = 1.0 if qw >= 0.0 else -1.0
    vw = np.empty((3, dof))
    cross_cols(qv, J_w, vw)
    J_o = flip * (qw * J_w - vw)
    res[3:6] = 2.0 * flip * qv
    ff[3:6] = 0.0
    jac[3:6, :dof] = J_o
    ind[3:6, :dof] = J_o


def pack_pose(task: Any, row: FloatArray, dof: int) -> None:
    """The position's target and Pinocchio's inverse of the target quaternion (x, y, z | w)."""
    import pinocchio as pin

    pack_position(task, row, dof)
    inverse = pin.Quaternion(task.rotation).inverse()
    row[W_B : W_B + 3] = inverse.x, inverse.y, inverse.z
    row[W_S] = inverse.w


TWIN = shipped(EuclideanTwin(PoseTask, 3.0, pose_twin, pack_pose))
