"""Array layouts shared by the compiled steps and loops: the return codes, the reference
sample and the diagnostics (the task-list engine's own layout is :mod:`.task_layout`)."""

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

# ---- one reference sample: position, velocity, direction, direction rate
R_POS, R_VEL, R_DIR, R_RATE = 0, 3, 6, 9
REF_SIZE = 12

# ---- diagnostics of one step
D_VP, D_VO, D_ALPHA, D_H, D_MANIP, D_SMIN, D_COND = range(7)
DIAG_SIZE = 7
DIAG_NAMES = ("V_p", "V_o", "alpha", "h", "manipulability", "sigma_min", "condition")
