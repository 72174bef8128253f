"""The pieces the Euclidean twins share: the packed kinematics read back, cross products by
columns, a basis across a direction, the tool line and its Plücker rows (numba), and the
packers of the target kinds (plane, sphere, line).

Distances and cross products on the tool point x [m], the tool line (n, m), J_x and
J_w = ω (Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobian moved to the tool point); no
cgactl algebra.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines.twins.record import W_A, W_B, W_S, W_VEL

FloatArray = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def unpack(kin: FloatArray, dof: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The tool point x, line (n, m), J_x and J_w (3, dof) of the packed kinematics (copies)."""
    Jxw = kin[25 : 25 + 6 * dof].reshape(6, dof)
    return kin[16:19].copy(), kin[19:25].copy(), Jxw[:3].copy(), Jxw[3:].copy()


@njit(cache=True, error_model="numpy")
def cross_cols(a: FloatArray, B: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """``out[:, j] = a × B[:, j]``."""
    for j in range(B.shape[1]):
        out[0, j] = a[1] * B[2, j] - a[2] * B[1, j]
        out[1, j] = a[2] * B[0, j] - a[0] * B[2, j]
        out[2, j] = a[0] * B[1, j] - a[1] * B[0, j]


@njit(cache=True, error_model="numpy")
def cross(a: FloatArray, b: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """a × b."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@njit(cache=True, error_model="numpy")
def dot(a: FloatArray, b: FloatArray) -> float:  # pragma: no cover - compiled
    """a · b of 3-vectors."""
    return float(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


@njit(cache=True, error_model="numpy")
def across(n: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """``(2, 3)`` orthonormal rows perpendicular to the unit vector n."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    d = dot(a, n)
    b1 = a - d * n
    b1 = b1 / math.sqrt(dot(b1, b1))
    B = np.empty((2, 3))
    B[0] = b1
    B[1] = cross(n, b1)
    return B


@njit(cache=True, error_model="numpy")
def rows_times(B: FloatArray, J: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """``out[:rows(B)] = B @ J``."""
    for a in range(B.shape[0]):
        for j in range(J.shape[1]):
            acc = 0.0
            for k in range(B.shape[1]):
                acc += B[a, k] * J[k, j]
            out[a, j] = acc


@njit(cache=True, error_model="numpy")
def row_times(n: FloatArray, J: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """``out = n @ J`` for a 3-vector n and J (3, dof)."""
    for j in range(J.shape[1]):
        out[j] = n[0] * J[0, j] + n[1] * J[1, j] + n[2] * J[2, j]


@njit(cache=True, error_model="numpy")
def direction_rates(n: FloatArray, J_w: FloatArray) -> FloatArray:  # pragma: no cover
    """d n / d q = ω × n = −n × J_w (3, dof)."""
    J_n = np.empty((3, J_w.shape[1]))
    cross_cols(n, J_w, J_n)
    return -J_n


@njit(cache=True, error_model="numpy")
def tool_line(
    x: FloatArray, line: FloatArray, J_x: FloatArray, J_w: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:  # pragma: no cover - compiled
    """The tool direction n, its point c = n × m closest to the origin, J_n = ω × n and the
    point's velocity rows J_c = J_x − (c − x) × ω."""
    dof = J_x.shape[1]
    n, m = line[:3].copy(), line[3:6].copy()
    c = cross(n, m)
    arm = np.empty((3, dof))
    cross_cols(c - x, J_w, arm)
    return n, c, direction_rates(n, J_w), J_x - arm


@njit(cache=True, error_model="numpy")
def axis_to_point(
    point: FloatArray, kin: FloatArray, dof: int
) -> tuple[FloatArray, FloatArray, FloatArray]:  # pragma: no cover - compiled
    """The tool axis n, the arm p − c from its point c to ``point`` [m] and the Jacobian of
    n × (p − c) at fixed p: −(p − c) × J_n − n × J_c (3, dof)."""
    x, line, J_x, J_w = unpack(kin, dof)
    n, c, J_n, J_c = tool_line(x, line, J_x, J_w)
    arm = point - c
    a = np.empty((3, dof))
    b = np.empty((3, dof))
    cross_cols(arm, J_n, a)
    cross_cols(n, J_c, b)
    return n, arm, -a - b


@njit(cache=True, error_model="numpy")
def line_rows(
    n: FloatArray, c: FloatArray, J_n: FloatArray, J_c: FloatArray, jac: FloatArray,
    ind: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """The Plücker rows of the line (n, c × n), (J_n, −n × J_c + c × J_n), into jac[:6] and
    its 4 independent rows (B J_n, B (J_c − n (n·J_c))) into ind[:4]."""
    dof = J_n.shape[1]
    a = np.empty((3, dof))
    b = np.empty((3, dof))
    cross_cols(n, J_c, a)
    cross_cols(c, J_n, b)
    jac[:3, :dof] = J_n
    jac[3:6, :dof] = -a + b
    along = np.empty(dof)
    row_times(n, J_c, along)
    closest = np.empty((3, dof))
    for i in range(3):
        for j in range(dof):
            closest[i, j] = J_c[i, j] - n[i] * along[j]
    B = across(n)
    rows_times(B, J_n, ind[:2])
    rows_times(B, closest, ind[2:4])


@njit(cache=True, error_model="numpy")
def plane_height(
    row: FloatArray, t: float, x: FloatArray, J_x: FloatArray, J: FloatArray
) -> tuple[float, float]:  # pragma: no cover - compiled
    """n·x − d(t) [m] of the row's plane (normal W_A, offset W_S, velocity W_VEL), its rate
    n·v [m/s], and nᵀ J_x into J."""
    normal, vel = row[W_A : W_A + 3], row[W_VEL : W_VEL + 3]
    row_times(normal, J_x, J)
    return dot(normal, x) - (row[W_S] + t * dot(normal, vel)), dot(normal, vel)


@njit(cache=True, error_model="numpy")
def sphere_distance(
    row: FloatArray, t: float, x: FloatArray, J_x: FloatArray, J: FloatArray
) -> tuple[float, float]:  # pragma: no cover - compiled
    """|x − c(t)| − ρ [m] of the row's sphere (centre W_A, radius W_S, velocity W_VEL), its
    rate (x − c)·v / |x − c| [m/s], and (x − c)ᵀ J_x / |x − c| into J."""
    vel = row[W_VEL : W_VEL + 3].copy()
    offset = x - (row[W_A : W_A + 3] + t * vel)
    r = math.sqrt(dot(offset, offset))
    row_times(offset, J_x, J)
    for j in range(J.shape[0]):
        J[j] = J[j] / r
    return r - row[W_S], dot(offset, vel) / r


# ------------------------------------------------------------------ packers (Python)
def pack_plane(task: Any, row: FloatArray, dof: int) -> None:
    """A plane target's normal, offset [m] and velocity [m/s]."""
    target = task.target
    row[W_A : W_A + 3], row[W_S], row[W_VEL : W_VEL + 3] = (
        target.normal, target.offset, target.velocity)  # fmt: skip


def pack_sphere(task: Any, row: FloatArray, dof: int) -> None:
    """A sphere target's centre [m], radius [m] and velocity [m/s]."""
    target = task.target
    row[W_A : W_A + 3], row[W_S], row[W_VEL : W_VEL + 3] = (
        target.centre, target.radius, target.velocity)  # fmt: skip


def pack_line(task: Any, row: FloatArray, dof: int) -> None:
    """A line target's direction, moment and velocity [m/s]."""
    target = task.target
    row[W_A : W_A + 3], row[W_B : W_B + 3], row[W_VEL : W_VEL + 3] = (
        target.direction, target.moment, target.velocity)  # fmt: skip
