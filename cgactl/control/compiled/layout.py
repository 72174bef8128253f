"""Array layouts shared by the compiled steps and loops: the return codes, the reference
sample, the diagnostics and a ``TaskLaw``'s numbers (the QP controller's fast path,
``baselines.law_rows``; the task-list engine's own layout is :mod:`.task_layout`)."""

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
