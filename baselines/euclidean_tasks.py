"""The Euclidean twin of every task type, on Pinocchio: the ``pinocchio`` method's own
implementation of the tasks (no cgactl algebra).

Each twin reads the task's Euclidean target parameters (normal and offset, centre and radius,
point and direction, velocity) and the provider's kinematics — the tool point x, the tool
direction n, J_x and J_w = ω (Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobian moved to the tool
point), J_L = (ω × n, v_c × n + c × (ω × n)) — and computes residual, Jacobian and feed-forward
with distances and cross products only. :class:`~baselines.pinocchio_kinematics.
PinocchioKinematics` exposes them as its ``evaluate_task`` hook, which
:class:`cgactl.control.tasks.TaskController` and the QP baseline call. Twins are registered per
task ``type`` (entry-point group ``cgactl.euclidean_tasks`` for a plugin's tasks).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.control.tasks import TaskInput, TaskValue
from cgactl.control.tasks.axis_tangent_to_sphere import THROUGH_CENTRE, THROUGH_CENTRE_TOL
from cgactl.errors import DegenerateGeometryError
from cgactl.registry import Registry

FloatArray = NDArray[np.float64]
Twin = Callable[[Any, TaskInput], TaskValue]

EUCLIDEAN_TWINS: Registry[Twin] = Registry("Euclidean task twin", group="cgactl.euclidean_tasks")
_ZERO1 = np.zeros(1)
_ZERO3 = np.zeros(3)


def _register(type_name: str) -> Callable[[Twin], Twin]:
    def decorate(fn: Twin) -> Twin:
        EUCLIDEAN_TWINS.register(type_name, fn)
        return fn

    return decorate


def _cross_columns(a: FloatArray, B: FloatArray) -> FloatArray:
    """``a × B[:, j]`` for every column (3, dof)."""
    return np.vstack(
        [a[1] * B[2] - a[2] * B[1], a[2] * B[0] - a[0] * B[2], a[0] * B[1] - a[1] * B[0]]
    )


def _across(n: FloatArray) -> FloatArray:
    """``(2, 3)`` rows of an orthonormal basis perpendicular to the unit vector n."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b1 = a - (a @ n) * n
    b1 /= np.linalg.norm(b1)
    return np.vstack([b1, np.cross(n, b1)])


def _direction_rates(state: TaskInput) -> FloatArray:
    """d n / d q = ω × n (3, dof) from the angular-velocity Jacobian."""
    kin = state.kin
    n = kin.direction
    return -_cross_columns(n, kin.J_w)


# ------------------------------------------------------------------ the reference tasks
@_register("position")
def position(task: Any, state: TaskInput) -> TaskValue:
    """x − x_ref, J_x, ẋ_ref."""
    x_ref, rate = task.target(state)
    J = state.kin.J_x
    return TaskValue(state.kin.position - x_ref, J, rate, J)


@_register("direction")
def direction(task: Any, state: TaskInput) -> TaskValue:
    """n − n_ref, ω × n, ṅ_ref."""
    if task.direction is None:
        ref = state.reference(task.name)
        n_ref, rate = ref.direction, ref.direction_rate
    else:
        n_ref, rate = task.direction, _ZERO3
    n = state.kin.direction
    J = _direction_rates(state)
    return TaskValue(n - n_ref, J, rate, _across(n) @ J)


def _line_rows(n: FloatArray, c: FloatArray, J_n: FloatArray, J_c: FloatArray) -> FloatArray:
    """Plücker Jacobian of the line (n, c × n): (ṅ, ċ × n + c × ṅ)."""
    return np.vstack([J_n, -_cross_columns(n, J_c) + _cross_columns(c, J_n)])


def _tool_line(state: TaskInput) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Tool direction n, its point c closest to the tool point's line origin, J_n and ċ
    (the velocity of the line point: v_c = J_x + ω × (c − x))."""
    kin = state.kin
    n, m = kin.line[:3], kin.line[3:]
    c = np.cross(n, m)
    J_n = _direction_rates(state)
    J_c = kin.J_x - _cross_columns(c - kin.position, kin.J_w)
    return n, c, J_n, J_c


def _line_independent(n: FloatArray, J_n: FloatArray, J_c: FloatArray) -> FloatArray:
    B = _across(n)
    return np.vstack([B @ J_n, B @ J_c])


@_register("line")
def line(task: Any, state: TaskInput) -> TaskValue:
    """(n, c × n) − L_ref, its Plücker Jacobian, L̇_ref."""
    ref = state.reference(task.name)
    n, c, J_n, J_c = _tool_line(state)
    e = np.concatenate([n, np.cross(c, n)]) - ref.line
    J = _line_rows(n, c, J_n, J_c)
    closest = J_c - np.outer(n, n @ J_c)  # the point of the line closest to the origin moves
    return TaskValue(e, J, ref.line_rate, _line_independent(n, J_n, closest))


@_register("pose")
def pose(task: Any, state: TaskInput) -> TaskValue:
    """(x − x_ref, 2 sgn(w) v) of the error quaternion q' q_ref⁻¹ = (w, v) (Pinocchio's
    quaternions), with the Jacobian [J_x; sgn(w)(w I − [v]×) J_w]."""
    import pinocchio as pin

    x_ref, rate = task.target(state)
    kin = state.kin
    error = pin.Quaternion(kin.pose[:3, :3]) * pin.Quaternion(task.rotation).inverse()
    w, v = float(error.w), np.array([error.x, error.y, error.z])
    sign = 1.0 if w >= 0.0 else -1.0
    J_o = sign * (w * kin.J_w - _cross_columns(v, kin.J_w))
    e = np.concatenate([kin.position - x_ref, 2.0 * sign * v])
    J = np.vstack([kin.J_x, J_o])
    return TaskValue(e, J, np.concatenate([rate, _ZERO3]), J)


@_register("posture")
def posture(task: Any, state: TaskInput) -> TaskValue:
    """q − q_ref, I, 0."""
    eye = np.eye(task.dim)
    return TaskValue(state.q - task.q_ref, eye, np.zeros(task.dim), eye)


# ------------------------------------------------------------------ primitives
def _plane(target: Any, state: TaskInput) -> TaskValue:
    """n·x − d(t), nᵀ J_x, n·v."""
    n = target.normal
    d = target.offset + state.t * float(n @ target.velocity)
    J = (n @ state.kin.J_x)[None, :]
    return TaskValue(np.array([n @ state.kin.position - d]), J, np.array([n @ target.velocity]), J)


def _sphere(target: Any, state: TaskInput) -> TaskValue:
    """|x − c(t)| − ρ, (x − c)ᵀ J_x / |x − c|, (x − c)·v / |x − c|."""
    offset = state.kin.position - (target.centre + state.t * target.velocity)
    r = float(np.sqrt(offset @ offset))
    J = (offset @ state.kin.J_x / r)[None, :]
    rate = np.array([offset @ target.velocity / r])
    return TaskValue(np.array([r - target.radius]), J, rate, J)


@_register("point_on_plane")
def point_on_plane(task: Any, state: TaskInput) -> TaskValue:
    return _plane(task.target, state)


@_register("above_plane")
def above_plane(task: Any, state: TaskInput) -> TaskValue:
    return _plane(task.target, state)


@_register("point_on_sphere")
def point_on_sphere(task: Any, state: TaskInput) -> TaskValue:
    return _sphere(task.target, state)


@_register("outside_sphere")
def outside_sphere(task: Any, state: TaskInput) -> TaskValue:
    return _sphere(task.target, state)


@_register("inside_sphere")
def inside_sphere(task: Any, state: TaskInput) -> TaskValue:
    e, J, rate, _, _ = _sphere(task.target, state)
    return TaskValue(-e, -J, -rate, -J)


@_register("point_on_line")
def point_on_line(task: Any, state: TaskInput) -> TaskValue:
    """n × (x − p(t)), n × J_x, n × v."""
    target = task.target
    n = target.direction
    p = np.cross(n, target.moment) + state.t * target.velocity
    J = _cross_columns(n, state.kin.J_x)
    return TaskValue(np.cross(n, state.kin.position - p), J, np.cross(n, target.velocity),
                     _across(n) @ J)  # fmt: skip


@_register("point_on_circle")
def point_on_circle(task: Any, state: TaskInput) -> TaskValue:
    """(n·(x − c(t)), |x − c(t)| − ρ) with their Jacobians and feed-forward."""
    n = task.normal
    offset = state.kin.position - (task.centre + state.t * task.velocity)
    r = float(np.sqrt(offset @ offset))
    J_x = state.kin.J_x
    J = np.vstack([n @ J_x, offset @ J_x / r])
    rate = np.array([n @ task.velocity, offset @ task.velocity / r])
    return TaskValue(np.array([n @ offset, r - task.radius]), J, rate, J)


@_register("axis_through_point")
def axis_through_point(task: Any, state: TaskInput) -> TaskValue:
    """n × (p(t) − c) for the tool axis (n, c): its rate ṅ × (p − c) − n × ċ, −n × v."""
    n, c, J_n, J_c = _tool_line(state)
    arm = task.point + state.t * task.velocity - c
    J = -_cross_columns(arm, J_n) - _cross_columns(n, J_c)
    B = _across(n)
    return TaskValue(np.cross(n, arm), J, -np.cross(n, task.velocity), B @ J, B)


@_register("axis_tangent_to_sphere")
def axis_tangent_to_sphere(task: Any, state: TaskInput) -> TaskValue:
    """|w| − ρ, w = n × (c(t) − c') for the tool axis (n, c'), with the Jacobian
    wᵀ(ṅ × (c − c') − n × ċ')/|w| and −w·(n × v)/|w|; DegenerateGeometryError where
    |w| ≤ THROUGH_CENTRE_TOL (the axis through the centre)."""
    target = task.target
    n, c, J_n, J_c = _tool_line(state)
    arm = target.centre + state.t * target.velocity - c
    w = np.cross(n, arm)
    d = float(np.sqrt(w @ w))
    if not d > THROUGH_CENTRE_TOL:
        raise DegenerateGeometryError(target.what, THROUGH_CENTRE)
    J = (w @ (-_cross_columns(arm, J_n) - _cross_columns(n, J_c)) / d)[None, :]
    rate = np.array([-float(w @ np.cross(n, target.velocity)) / d])
    return TaskValue(np.array([d - target.radius]), J, rate, J)


@_register("axis_on_line")
def axis_on_line(task: Any, state: TaskInput) -> TaskValue:
    """(n − n_L, c × n − m_L(t)), the tool line's Plücker Jacobian, (0, v × n_L)."""
    target = task.target
    n, c, J_n, J_c = _tool_line(state)
    n_L = target.direction
    m_L = target.moment + state.t * np.cross(target.velocity, n_L)
    e = np.concatenate([n - n_L, np.cross(c, n) - m_L])
    J = _line_rows(n, c, J_n, J_c)
    closest = J_c - np.outer(n, n @ J_c)
    rate = np.concatenate([_ZERO3, np.cross(target.velocity, n_L)])
    return TaskValue(e, J, rate, _line_independent(n, J_n, closest))


@_register("axis_in_plane")
def axis_in_plane(task: Any, state: TaskInput) -> TaskValue:
    """(n·n_π, n_π·x − d(t)) with Jacobians (n_π·(ω × n), n_πᵀ J_x) and (0, n_π·v)."""
    height = _plane(task.target, state)
    n_pi = task.target.normal
    angle_row = n_pi @ _direction_rates(state)
    J = np.vstack([angle_row, height.jacobian])
    e = np.array([float(n_pi @ state.kin.direction), height.residual[0]])
    return TaskValue(e, J, np.array([0.0, height.feedforward[0]]), J)


def evaluate_twin(task: Any, state: TaskInput) -> TaskValue:
    """The twin of ``task.type`` at ``state`` (UnknownNameError lists the registered types)."""
    return EUCLIDEAN_TWINS.get(task.type)(task, state)
