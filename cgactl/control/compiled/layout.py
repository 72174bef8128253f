"""Array layouts shared by the compiled step and loop: the law's numbers, the reference sample,
the diagnostics, the work arrays and the return codes (one place for every index)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

# ---- return codes of the compiled step / loop
OK = 0
FAIL_Q = 1  # the joint state is NaN/inf
FAIL_KIN = 2  # the kinematics produced NaN/inf
FAIL_QDOT = 3  # q̇ is NaN/inf
FAIL_REF = 4  # the reference sample is NaN/inf
FAIL_LINALG = 5  # the Jacobi SVD did not converge
FAIL_TASK = 6  # a task could not be evaluated (degenerate geometry)
FAILURES = {
    FAIL_Q: "the joint state is NaN/inf",
    FAIL_KIN: "the kinematics produced NaN/inf",
    FAIL_QDOT: "q̇ is NaN/inf",
    FAIL_REF: "the reference sample is NaN/inf",
    FAIL_LINALG: "the singular value decomposition did not converge",
    FAIL_TASK: "a task could not be evaluated",
}

# ---- the law (TaskLaw) as numbers
L_MODE = 0  # orientation mode: 0 direction, 1 line
L_COMB = 1  # combination code (below)
L_PINV = 2  # 0 plain, 1 adaptive DLS
L_ALPHA0 = 3
L_HS = 4
L_SCHED = 5  # 0 linear, 1 squared
L_RTOL = 6
L_HMEAS = 7  # h on 0: J_x, 1: the independent task rows
L_K1 = 8  # (3,)
L_K2 = 11  # (3,) or (6,)
LAW_SIZE = 17
STACKED, PRIORITY, POSITION, ORIENTATION = 0.0, 1.0, 2.0, 3.0
COMBINATION_CODES = {
    "stacked": STACKED, "priority": PRIORITY, "position": POSITION, "orientation": ORIENTATION,
}  # fmt: skip

# ---- one reference sample: position, velocity, direction, direction rate
R_POS, R_VEL, R_DIR, R_RATE = 0, 3, 6, 9
REF_SIZE = 12

# ---- diagnostics of one step
D_VP, D_VO, D_ALPHA, D_H, D_MANIP, D_SMIN, D_COND = range(7)
DIAG_SIZE = 7
DIAG_NAMES = ("V_p", "V_o", "alpha", "h", "manipulability", "sigma_min", "condition")

# ---- work arrays: indices into the matrix tuple and the vector tuple of :func:`workspace`
M_JL, M_JXW, M_J, M_JIND, M_N, M_JSEC, M_P, M_P2, M_W, M_V, M_G, M_POSE, M_WARM = range(13)
V_PL, V_V, V_S, V_E, V_RATE, V_TMP, V_B, V_SIG = range(8)


def workspace(dof: int) -> tuple[tuple[FloatArray, ...], tuple[FloatArray, ...]]:
    """The work arrays of one compiled step for a chain of ``dof`` joints (zeroed)."""
    big = max(dof, 9)
    mats = (
        np.zeros((6, dof)),  # J_L
        np.zeros((6, dof)),  # [J_x; J_w]
        np.zeros((9, dof)),  # the task rows [J_x; J_o]
        np.zeros((6, dof)),  # the independent task rows
        np.zeros((dof, dof)),  # the null-space projector
        np.zeros((6, dof)),  # rows handed to the pseudo-inverse
        np.zeros((dof, 9)),  # pseudo-inverse
        np.zeros((dof, 9)),  # second-level pseudo-inverse
        np.zeros((big, big)),  # Jacobi columns
        np.zeros((big, big)),  # Jacobi rotations
        np.zeros((6, 6)),  # M Mᵀ
        np.zeros((4, 4)),  # pose
        np.eye(big),  # the last rotations of the main inverse (its next Jacobi starts there)
    )
    vecs = (
        np.zeros(9),  # point and line (x', n, m)
        np.zeros(9),  # task velocity
        np.zeros(big),  # singular values
        np.zeros(9),  # e_p, e_o
        np.zeros(6),  # orientation reference rate
        np.zeros(big),  # scratch
        np.zeros(6),  # tangent basis b1, b2
        np.zeros(big),  # singular values of the independent task rows
    )
    return mats, vecs
