"""The Euclidean twins of :mod:`baselines.euclidean_tasks` in compiled code (numba): the
``pinocchio`` method's tasks for cgactl's compiled task-list step over a kinematics feed
(:mod:`cgactl.control.compiled.task_feed`).

The same formulas as the Python twins, operation for operation (distances and cross products
on the tool point x, the tool line (n, m), J_x, J_w = ω and J_L; no cgactl algebra). Each task
packs into one row of numbers (:func:`twin_rows`: its twin code, whether it follows the
reference, its velocity [m/s], two 3-vectors and a scalar of its target, a posture's q_ref);
:func:`evaluate_twins` writes every row's residual, Jacobian, feed-forward, independent rows
and (axis_through_point) basis into the value arrays of the step. Divisions follow numpy's
rules (a zero distance gives inf/NaN as the Python twin does), so the step fails where the
Python loop fails and the replay raises the specific error.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.baselines import euclidean_tasks as et
from cgactl.control import tasks as ct
from cgactl.control.compiled import layout as lay
from cgactl.control.tasks.axis_tangent_to_sphere import THROUGH_CENTRE_TOL

FloatArray = NDArray[np.float64]

# ---- one twin row
W_CODE, W_FOLLOW = 0, 1
W_VEL = 2  # (3,) [m/s]
W_A = 5  # (3,) point, centre, normal or direction
W_B = 8  # (3,) a line's moment or a circle's centre
W_S = 11  # offset or radius [m]
W_Q = 12  # (dof,) a posture's q_ref

#: type → (the shipped task class, its Python twin, the twin code)
TWINS: dict[str, tuple[Any, Any, int]] = {
    "position": (ct.PositionTask, et.position, 0),
    "direction": (ct.DirectionTask, et.direction, 1),
    "line": (ct.LineTask, et.line, 2),
    "pose": (ct.PoseTask, et.pose, 3),
    "posture": (ct.PostureTask, et.posture, 4),
    "point_on_plane": (ct.PointOnPlane, et.point_on_plane, 5),
    "point_on_sphere": (ct.PointOnSphere, et.point_on_sphere, 6),
    "point_on_line": (ct.PointOnLine, et.point_on_line, 7),
    "point_on_circle": (ct.PointOnCircle, et.point_on_circle, 8),
    "axis_through_point": (ct.AxisThroughPoint, et.axis_through_point, 9),
    "axis_on_line": (ct.AxisOnLine, et.axis_on_line, 10),
    "axis_in_plane": (ct.AxisInPlane, et.axis_in_plane, 11),
    "outside_sphere": (ct.OutsideSphere, et.outside_sphere, 12),
    "inside_sphere": (ct.InsideSphere, et.inside_sphere, 13),
    "above_plane": (ct.AbovePlane, et.above_plane, 14),
    "axis_tangent_to_sphere": (ct.AxisTangentToSphere, et.axis_tangent_to_sphere, 15),
}
PLANES, SPHERES, LINES = (5, 11, 14), (6, 12, 13, 15), (7, 10)


def _row(task: Any, dof: int) -> FloatArray | str:
    """The twin row of one task, or why it has none."""
    kind = TWINS.get(getattr(task, "type", ""))
    name = getattr(task, "name", "?")
    if kind is None or type(task) is not kind[0]:
        return f"task {name!r} ({type(task).__name__}) has no compiled twin"
    if task.type not in et.EUCLIDEAN_TWINS or et.EUCLIDEAN_TWINS.get(task.type) is not kind[1]:
        return f"the twin of {task.type!r} is not the shipped one"
    code = kind[2]
    row = np.zeros(W_Q + dof)
    row[W_CODE] = code
    if code in (0, 3):
        row[W_FOLLOW] = 1.0 if task.point is None else 0.0
        if task.point is not None:
            row[W_A : W_A + 3] = task.point
        row[W_VEL : W_VEL + 3] = task.velocity
        if code == 3:  # Pinocchio's inverse of the target quaternion (x, y, z | w)
            import pinocchio as pin

            inverse = pin.Quaternion(task.rotation).inverse()
            row[W_B : W_B + 3] = inverse.x, inverse.y, inverse.z
            row[W_S] = inverse.w
    elif code == 1:
        row[W_FOLLOW] = 1.0 if task.direction is None else 0.0
        if task.direction is not None:
            row[W_A : W_A + 3] = task.direction
    elif code == 2:
        row[W_FOLLOW] = 1.0
    elif code == 4:
        if task.q_ref.shape != (dof,):
            return f"task {name!r}: q_ref has {task.dim} joints, the chain {dof}"
        row[W_Q : W_Q + dof] = task.q_ref
    elif code == 8:
        row[W_A : W_A + 3], row[W_B : W_B + 3] = task.normal, task.centre
        row[W_S], row[W_VEL : W_VEL + 3] = task.radius, task.velocity
    elif code == 9:
        row[W_A : W_A + 3], row[W_VEL : W_VEL + 3] = task.point, task.velocity
    else:
        target = task.target
        row[W_VEL : W_VEL + 3] = target.velocity
        if code in PLANES:
            row[W_A : W_A + 3], row[W_S] = target.normal, target.offset
        elif code in SPHERES:
            row[W_A : W_A + 3], row[W_S] = target.centre, target.radius
        else:
            row[W_A : W_A + 3], row[W_B : W_B + 3] = target.direction, target.moment
    return row


def twin_rows(tasks: Any, dof: int) -> FloatArray | str:
    """``(n_tasks, W_Q + dof)`` rows of ``tasks`` (tasks then monitors), or why one has none."""
    rows = []
    for task in tasks:
        row = _row(task, dof)
        if isinstance(row, str):
            return row
        rows.append(row)
    return np.ascontiguousarray(np.array(rows, dtype=np.float64))


# ------------------------------------------------------------------ the twins' arithmetic
@njit(cache=True, error_model="numpy")
def _cross_cols(a: FloatArray, B: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """``out[:, j] = a × B[:, j]`` (euclidean_tasks._cross_columns)."""
    for j in range(B.shape[1]):
        out[0, j] = a[1] * B[2, j] - a[2] * B[1, j]
        out[1, j] = a[2] * B[0, j] - a[0] * B[2, j]
        out[2, j] = a[0] * B[1, j] - a[1] * B[0, j]


@njit(cache=True, error_model="numpy")
def _cross(a: FloatArray, b: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@njit(cache=True, error_model="numpy")
def _dot(a: FloatArray, b: FloatArray) -> float:  # pragma: no cover - compiled
    return float(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


@njit(cache=True, error_model="numpy")
def _across(n: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """``(2, 3)`` orthonormal rows perpendicular to the unit vector n (euclidean_tasks._across)."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    d = _dot(a, n)
    b1 = a - d * n
    b1 = b1 / math.sqrt(_dot(b1, b1))
    B = np.empty((2, 3))
    B[0] = b1
    B[1] = _cross(n, b1)
    return B


@njit(cache=True, error_model="numpy")
def _rows_times(B: FloatArray, J: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """``out[:rows(B)] = B @ J``."""
    for a in range(B.shape[0]):
        for j in range(J.shape[1]):
            acc = 0.0
            for k in range(B.shape[1]):
                acc += B[a, k] * J[k, j]
            out[a, j] = acc


@njit(cache=True, error_model="numpy")
def _row_times(n: FloatArray, J: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """``out = n @ J`` for a 3-vector n and J (3, dof)."""
    for j in range(J.shape[1]):
        out[j] = n[0] * J[0, j] + n[1] * J[1, j] + n[2] * J[2, j]


@njit(cache=True, error_model="numpy")
def _quaternion(R: FloatArray) -> FloatArray:  # pragma: no cover - compiled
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
def _tool_line(
    x: FloatArray, line: FloatArray, J_x: FloatArray, J_w: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:  # pragma: no cover - compiled
    """n, c = n × m, J_n = ω × n and J_c = J_x − (c − x) × ω (euclidean_tasks._tool_line)."""
    dof = J_x.shape[1]
    n, m = line[:3].copy(), line[3:6].copy()
    c = _cross(n, m)
    J_n = np.empty((3, dof))
    _cross_cols(n, J_w, J_n)
    J_n = -J_n
    arm = np.empty((3, dof))
    _cross_cols(c - x, J_w, arm)
    return n, c, J_n, J_x - arm


@njit(cache=True, error_model="numpy")
def _line_parts(
    n: FloatArray, c: FloatArray, J_n: FloatArray, J_c: FloatArray, jac: FloatArray,
    ind: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """The Plücker rows (J_n, −n × J_c + c × J_n) into jac[:6] and the 4 independent rows
    (B J_n, B (J_c − n (n·J_c))) into ind[:4] (euclidean_tasks._line_rows, _line_independent)."""
    dof = J_n.shape[1]
    a = np.empty((3, dof))
    b = np.empty((3, dof))
    _cross_cols(n, J_c, a)
    _cross_cols(c, J_n, b)
    jac[:3, :dof] = J_n
    jac[3:6, :dof] = -a + b
    along = np.empty(dof)
    _row_times(n, J_c, along)
    closest = np.empty((3, dof))
    for i in range(3):
        for j in range(dof):
            closest[i, j] = J_c[i, j] - n[i] * along[j]
    B = _across(n)
    _rows_times(B, J_n, ind[:2])
    _rows_times(B, closest, ind[2:4])


@njit(cache=True, error_model="numpy")
def evaluate_twin(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    res: FloatArray, jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """One twin at the packed kinematics ``kin`` (pose 16 | x 3 | (n, m) 6 | [J_x; J_w] 6·dof
    | J_L 6·dof), time t [s] and reference ``ref`` (layout R_*): residual res[:dim],
    Jacobian jac[:dim], feed-forward ff[:dim], independent rows ind[:nind], basis bas."""
    dof = q.shape[0]
    code = int(row[W_CODE])
    x = kin[16:19].copy()
    line = kin[19:25].copy()
    Jxw = kin[25 : 25 + 6 * dof].reshape(6, dof)
    J_x, J_w = Jxw[:3].copy(), Jxw[3:].copy()
    vel = row[W_VEL : W_VEL + 3].copy()
    A, Bv, s = row[W_A : W_A + 3].copy(), row[W_B : W_B + 3].copy(), row[W_S]
    if code == 0 or code == 3:  # position: x − x_ref, J_x, ẋ_ref
        if row[W_FOLLOW] == 1.0:
            x_ref, rate = ref[lay.R_POS : lay.R_POS + 3].copy(), ref[lay.R_VEL : lay.R_VEL + 3]
        else:
            x_ref, rate = A + t * vel, vel
        res[:3] = x - x_ref
        ff[:3] = rate
        jac[:3, :dof] = J_x
        ind[:3, :dof] = J_x
        if code == 3:  # pose: 2 sgn(w) v of q' q_ref⁻¹ = (w, v), sgn(w)(w I − [v]×) J_w
            qa = _quaternion(kin[:16].reshape(4, 4)[:3, :3].copy())
            qb = np.array([Bv[0], Bv[1], Bv[2], s])
            qw = qa[3] * qb[3] - qa[0] * qb[0] - qa[1] * qb[1] - qa[2] * qb[2]
            qv = np.array([
                qa[3] * qb[0] + qa[0] * qb[3] + qa[1] * qb[2] - qa[2] * qb[1],
                qa[3] * qb[1] + qa[1] * qb[3] + qa[2] * qb[0] - qa[0] * qb[2],
                qa[3] * qb[2] + qa[2] * qb[3] + qa[0] * qb[1] - qa[1] * qb[0],
            ])  # fmt: skip
            flip = 1.0 if qw >= 0.0 else -1.0
            vw = np.empty((3, dof))
            _cross_cols(qv, J_w, vw)
            J_o = flip * (qw * J_w - vw)
            res[3:6] = 2.0 * flip * qv
            ff[3:6] = 0.0
            jac[3:6, :dof] = J_o
            ind[3:6, :dof] = J_o
    elif code == 1:  # direction: n − n_ref, ω × n, ṅ_ref
        n = line[:3].copy()
        if row[W_FOLLOW] == 1.0:
            n_ref, rate = ref[lay.R_DIR : lay.R_DIR + 3].copy(), ref[lay.R_RATE : lay.R_RATE + 3]
        else:
            n_ref, rate = A, np.zeros(3)
        J_n = np.empty((3, dof))
        _cross_cols(n, J_w, J_n)
        J_n = -J_n
        res[:3] = n - n_ref
        ff[:3] = rate
        jac[:3, :dof] = J_n
        _rows_times(_across(n), J_n, ind[:2])
    elif code == 2 or code == 10:  # line, axis_on_line: (n, c × n) − L, Plücker rows
        n, c, J_n, J_c = _tool_line(x, line, J_x, J_w)
        m_tool = _cross(c, n)
        if code == 2:  # ReferenceSample.line and line_rate
            x_r, v_r = ref[lay.R_POS : lay.R_POS + 3], ref[lay.R_VEL : lay.R_VEL + 3]
            n_r, w_r = ref[lay.R_DIR : lay.R_DIR + 3], ref[lay.R_RATE : lay.R_RATE + 3]
            res[:3] = n - n_r
            res[3:6] = m_tool - _cross(x_r, n_r)
            ff[:3] = w_r
            ff[3:6] = _cross(v_r, n_r) + _cross(x_r, w_r)
        else:
            m_L = Bv + t * _cross(vel, A)
            res[:3] = n - A
            res[3:6] = m_tool - m_L
            ff[:3] = 0.0
            ff[3:6] = _cross(vel, A)
        _line_parts(n, c, J_n, J_c, jac, ind)
    elif code == 4:  # posture: q − q_ref, I, 0
        for k in range(dof):
            res[k] = q[k] - row[W_Q + k]
            ff[k] = 0.0
            for j in range(dof):
                jac[k, j] = 1.0 if k == j else 0.0
                ind[k, j] = jac[k, j]
    elif code == 5 or code == 14 or code == 11:  # plane: n·x − d(t), nᵀ J_x, n·v
        d = s + t * _dot(A, vel)
        J: FloatArray = np.empty(dof)
        _row_times(A, J_x, J)
        height, speed = _dot(A, x) - d, _dot(A, vel)
        if code == 11:  # axis_in_plane: (n·n_π, height)
            n = line[:3].copy()
            J_n = np.empty((3, dof))
            _cross_cols(n, J_w, J_n)
            angle = np.empty(dof)
            _row_times(A, -J_n, angle)
            res[0], res[1] = _dot(A, n), height
            ff[0], ff[1] = 0.0, speed
            jac[0, :dof], jac[1, :dof] = angle, J
            ind[0, :dof], ind[1, :dof] = angle, J
        else:
            res[0], ff[0] = height, speed
            jac[0, :dof] = J
            ind[0, :dof] = J
    elif code == 6 or code == 12 or code == 13:  # sphere: |x − c(t)| − ρ
        offset = x - (A + t * vel)
        r = math.sqrt(_dot(offset, offset))
        J = np.empty(dof)
        _row_times(offset, J_x, J)
        J = J / r
        sign = -1.0 if code == 13 else 1.0
        res[0] = sign * (r - s)
        ff[0] = sign * (_dot(offset, vel) / r)
        for j in range(dof):
            jac[0, j] = sign * J[j]
            ind[0, j] = jac[0, j]
    elif code == 7:  # point_on_line: n × (x − p(t)), n × J_x, n × v
        p = _cross(A, Bv) + t * vel
        J = np.empty((3, dof))
        _cross_cols(A, J_x, J)
        res[:3] = _cross(A, x - p)
        ff[:3] = _cross(A, vel)
        jac[:3, :dof] = J
        _rows_times(_across(A), J, ind[:2])
    elif code == 8:  # point_on_circle: (n·(x − c(t)), |x − c(t)| − ρ)
        offset = x - (Bv + t * vel)
        r = math.sqrt(_dot(offset, offset))
        J0 = np.empty(dof)
        J1 = np.empty(dof)
        _row_times(A, J_x, J0)
        _row_times(offset, J_x, J1)
        J1 = J1 / r
        res[0], res[1] = _dot(A, offset), r - s
        ff[0], ff[1] = _dot(A, vel), _dot(offset, vel) / r
        jac[0, :dof], jac[1, :dof] = J0, J1
        ind[0, :dof], ind[1, :dof] = J0, J1
    elif code == 9:  # axis_through_point: n × (p(t) − c), solved on B J
        n, c, J_n, J_c = _tool_line(x, line, J_x, J_w)
        arm = A + t * vel - c
        a = np.empty((3, dof))
        b = np.empty((3, dof))
        _cross_cols(arm, J_n, a)
        _cross_cols(n, J_c, b)
        J = -a - b
        B = _across(n)
        res[:3] = _cross(n, arm)
        ff[:3] = -_cross(n, vel)
        jac[:3, :dof] = J
        _rows_times(B, J, ind[:2])
        bas[:2, :3] = B
    elif code == 15:  # axis_tangent_to_sphere: |n × (c(t) − c')| − ρ
        n, c, J_n, J_c = _tool_line(x, line, J_x, J_w)
        arm = A + t * vel - c
        w = _cross(n, arm)
        d = math.sqrt(_dot(w, w))
        a = np.empty((3, dof))
        b = np.empty((3, dof))
        _cross_cols(arm, J_n, a)
        _cross_cols(n, J_c, b)
        J = np.empty(dof)
        _row_times(w, -a - b, J)
        if not d > THROUGH_CENTRE_TOL:  # the axis through the centre: NaN fails the step
            d = math.nan
        res[0] = d - s
        ff[0] = -_dot(w, _cross(n, vel)) / d
        for j in range(dof):
            jac[0, j] = J[j] / d
            ind[0, j] = jac[0, j]


@njit(cache=True, error_model="numpy")
def evaluate_twins(
    rows: FloatArray, q: FloatArray, t: float, ref: FloatArray, kin: FloatArray,
    values: FloatArray, max_dim: int,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """Every row's twin into ``values`` = [res (n, m) | ff (n, m) | jac (n, m, dof) | ind
    (n, m, dof) | basis (n, 2, m)], m = max_dim (the value layout of
    :mod:`cgactl.control.compiled.task_feed`)."""
    n, m, dof = rows.shape[0], max_dim, q.shape[0]
    a, b = n * m, n * m * dof
    res = values[:a].reshape(n, m)
    ff = values[a : 2 * a].reshape(n, m)
    jac = values[2 * a : 2 * a + b].reshape(n, m, dof)
    ind = values[2 * a + b : 2 * a + 2 * b].reshape(n, m, dof)
    bas = values[2 * a + 2 * b : 2 * a + 2 * b + 2 * a].reshape(n, 2, m)
    for i in range(n):
        evaluate_twin(rows[i], q, t, ref, kin, res[i], jac[i], ff[i], ind[i], bas[i])
