"""Array layouts of the compiled task list: one row of numbers per task, the stack's numbers,
the diagnostics and the work arrays (one place for every index).

A task row holds its type code, sizes and flags, its target (a point or direction, an entity's
32 coefficients and the generator ``v e∞`` of its translation at ``v`` [m/s]), its gains
[1/s] and, for a posture, q_ref; what each type reads is in its kernel, in the task's own
file (:mod:`cgactl.control.tasks.kernel`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

# ---- one task row
T_CODE = 0
T_DIM = 1  # residual rows
T_NIND = 2  # independent rows
T_FOLLOW = 3  # 1: the target is the reference sample
T_MOVING = 4  # 1: the target entity translates at T_VEL
T_SCALE = 5  # 1: the task's rows are scaled by T_ROOT = √weight in the solve
T_ROOT = 6
T_RADIUS = 7  # [m] sphere or circle radius
T_RADIUS_SQ = 8  # s² of the sphere entity (ρ² for weight 1)
T_PLAIN = 9  # 1: a position residual is x' − x_ref (a TaskLaw's error_path 'numpy'), else eq. 29
T_READS_POINT = 10  # 1: the kernel reads the carried tool point X' and dX'/dq
T_READS_LINE = 11  # 1: the kernel reads the carried tool line L' and dL'/dq
T_BASIS = 12  # 1: solved on its T_NIND independent rows in the basis its kernel writes
T_VEL = 13  # (3,) [m/s]
T_POINT = 16  # (3,) target point [m] or unit direction
T_ACROSS = 19  # (2, 3) row-major: a fixed basis across a target line
T_GEN = 25  # (32,) v e∞
T_ENT = 57  # (32,) the target entity at t = 0
T_ENT2 = 89  # (32,) a second entity (a circle's sphere) or the pose's reversed target rotor
T_GAIN = 121  # (dim,) gains; a posture's q_ref (dof,) follows at T_GAIN + dof


def row_size(max_dim: int) -> int:
    """Length of a task row when the largest task has ``max_dim`` residual rows."""
    return T_GAIN + 2 * max_dim


# ---- the stack's numbers
S_PINV = 0  # 0 plain, 1 adaptive DLS
S_ALPHA0 = 1
S_HS = 2
S_SCHED = 3  # 0 linear, 1 squared
S_RTOL = 4
S_HMEAS = 5  # h of 0: J_x, 1: the independent rows of the measured tasks
S_EXACT = 6  # 1: exact (Moore–Penrose) null-space projectors
S_EP = 7  # index of the task whose residual is e_p (-1: x' − x_ref)
S_EO = 8  # index of the task whose residual is e_o (-1: n' − n_ref)
S_POINT = 9  # 1: some task reads the carried tool point
S_LINE = 10  # 1: some task reads the carried tool line
S_REUSE = 11  # 1: the first level's rows are the measured independent rows (one SVD for both)
S_EVALUATE = 12  # 1: the step evaluates the tasks on fed kinematics (a TaskLaw's list)
S_COLD = 13  # 1: the first level's Jacobi starts from I (dependent rows: a TaskLaw's line)
STACK_SIZE = 14

# ---- diagnostics: layout.D_* then the null-space dimension
D_NULL = 7
DIAG_SIZE = 8

# ---- work arrays: indices into the 2-D, 3-D and 1-D tuples of :func:`workspace`
(M_POSE, M_JL, M_JXW, M_DX, M_DL, M_XS, M_LS, M_RES, M_FF, M_JA, M_JI, M_P, M_P2, M_N, M_JS,
 M_W, M_V, M_G, M_WARM, M_WARM_IND) = range(20)  # fmt: skip
C_JAC, C_IND, C_BAS = range(3)
V_PL, V_X, V_L, V_E1, V_R1, V_E2, V_R2, V_VA, V_TMP, V_S, V_SIG, V_E, V_B, V_Q, V_KEEP = range(15)


def workspace(
    dof: int, n_tasks: int, max_dim: int, rows: int, independent: int
) -> tuple[tuple[FloatArray, ...], tuple[FloatArray, ...], tuple[FloatArray, ...]]:
    """Zeroed work arrays of one compiled task-list step: ``rows`` solve rows over all levels,
    ``independent`` rows of the measured tasks."""
    big = max(dof, rows, independent, 9)
    mats = (
        np.zeros((4, 4)),  # pose
        np.zeros((6, dof)),  # J_L
        np.zeros((6, dof)),  # [J_x; J_w]
        np.zeros((32, dof)),  # dX'/dq
        np.zeros((32, dof)),  # dL'/dq
        np.zeros((32, dof + 1)),  # [X' | dX'/dq]
        np.zeros((32, dof + 1)),  # [L' | dL'/dq]
        np.zeros((n_tasks, max_dim)),  # residuals
        np.zeros((n_tasks, max_dim)),  # feed-forwards
        np.zeros((max(rows, 1), dof)),  # every level's rows
        np.zeros((max(independent, 1), dof)),  # the measured independent rows
        np.zeros((dof, big)),  # pseudo-inverse
        np.zeros((dof, big)),  # Moore–Penrose inverse of the exact projector
        np.zeros((dof, dof)),  # null-space projector
        np.zeros((big, dof)),  # one level's rows, projected
        np.zeros((big, big)),  # Jacobi columns
        np.zeros((big, big)),  # Jacobi rotations
        np.zeros((max(independent, 3), max(independent, 3))),  # M Mᵀ
        np.eye(big),  # the first level's last rotations (its next Jacobi starts there)
        np.eye(big),  # the same for the SVD of the measured independent rows
    )
    cubes = (
        np.zeros((n_tasks, max_dim, dof)),  # Jacobians
        np.zeros((n_tasks, max_dim, dof)),  # independent rows
        np.zeros((n_tasks, 2, max_dim)),  # bases of the tasks solved on their independent rows
    )
    vecs = (
        np.zeros(9),  # point and line (x', n, m)
        np.zeros(32),  # X'
        np.zeros(32),  # L'
        np.zeros(32),  # target entity at t
        np.zeros(32),  # its rate
        np.zeros(32),  # second entity at t
        np.zeros(32),  # its rate
        np.zeros(max(rows, 1)),  # every level's velocities
        np.zeros(big),  # scratch
        np.zeros(big),  # scratch (Jacobi)
        np.zeros(big),  # singular values
        np.zeros(6),  # e_p, e_o
        np.zeros(6),  # tangent basis b1, b2
        np.zeros(dof),  # scratch
        np.zeros(big),  # the first level's singular values (when the diagnostics need them)
    )
    return mats, cubes, vecs
