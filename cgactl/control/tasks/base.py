"""The task protocol: what every task object of :mod:`cgactl.control.tasks` provides.

A task is a residual ``e(q, t)`` of ``dim`` rows that the controller drives to zero
(*equality*: ``J q̇ = f − K e`` so that ``ė = −K e``) or keeps non-negative (*inequality*, QP
methods only: ``J q̇ ≥ f − γ e``, so that e may shrink at most at the rate γ·e). At one
configuration it gives (:class:`TaskValue`):

- ``residual`` ``(dim,)`` in the task's units,
- ``jacobian`` ``(dim, dof)`` = ∂e/∂q,
- ``feedforward`` ``(dim,)`` = −∂e/∂t, the rate at which a moving target (an entity translated
  at a constant ``velocity`` [m/s], or the study's reference) changes the residual,
- ``independent`` ``(independent_rows, dof)``: the Jacobian rows made independent (used for the
  manipulability h, σ_min and the null-space dimension), ``independent_rows`` being the rank the
  task removes (a point on a line: 3 rows, 2 independent);
- ``basis`` (optional) ``(independent_rows, dim)``: when given, ``independent = basis @
  jacobian`` and the controllers solve the task on those rows, ``basis J q̇ = basis (f − K e)``
  (a task whose extra row is not identically zero but only vanishes at the goal, so that it
  would otherwise constrain the motion: the look-at task's along-axis row).

Residuals are evaluated in the algebra from conformal entities (:class:`TaskInput` carries the
tool point X' and line L' with their entity Jacobians); the Euclidean twin of every task type,
on Pinocchio, lives on the study side (``baselines.twins``). Each class has a stable
``type`` string (the study file's ``type``).
"""

from __future__ import annotations

from typing import Any, ClassVar, NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.chain.result import ChainKinematics
from cgactl.conformal import up_coefficients
from cgactl.control.references import ReferenceSample
from cgactl.entities.line import plucker_to_blades
from cgactl.errors import InvalidInputError, ShapeError
from cgactl.validation import real_number

FloatArray = NDArray[np.float64]
EQUALITY = "equality"
INEQUALITY = "inequality"


class TaskValue(NamedTuple):
    """A task at one configuration (see the module docstring for the meaning and units)."""

    residual: FloatArray
    jacobian: FloatArray
    feedforward: FloatArray
    independent: FloatArray
    basis: FloatArray | None = None


class ToolSource:
    """Where the carried tool entities of a kinematics provider come from.

    A :class:`~cgactl.SerialChain` carries ``up(ee_point)`` and its end-effector line with
    :meth:`~cgactl.SerialChain.carry_and_jacobian` (the commutator with the joint generators);
    any other provider has them rebuilt from its ``ChainKinematics``: ``X' = up(x)``,
    ``dX'/dq_j = J_x,j + (x·J_x,j) e∞`` and ``L'``, ``dL'/dq`` from the Plücker rows of ``J_L``.
    """

    def __init__(self, provider: Any) -> None:
        self.chain = provider if hasattr(provider, "carry_and_jacobian") else None
        if self.chain is not None:
            self.point_home = up_coefficients(np.asarray(provider.ee_point, dtype=np.float64))
            self.line_home = np.asarray(plucker_to_blades(provider.ee_line), dtype=np.float64)

    def point(self, q: FloatArray, kin: ChainKinematics) -> tuple[FloatArray, FloatArray]:
        """``(X', dX'/dq)`` of the tool point."""
        if self.chain is not None:
            carried: tuple[FloatArray, FloatArray] = self.chain.carry_and_jacobian(
                self.point_home, q
            )
            return carried
        x, J_x = kin.position, kin.J_x
        jac = np.zeros((32, J_x.shape[1]))
        jac[1:4] = J_x
        jac[4] = jac[5] = x @ J_x
        return up_coefficients(x), jac

    def line(self, q: FloatArray, kin: ChainKinematics) -> tuple[FloatArray, FloatArray]:
        """``(L', dL'/dq)`` of the tool line."""
        if self.chain is not None:
            carried: tuple[FloatArray, FloatArray] = self.chain.carry_and_jacobian(
                self.line_home, q
            )
            return carried
        jac = np.stack([plucker_to_blades(column) for column in kin.J_L.T], axis=1)
        return np.asarray(plucker_to_blades(kin.line), dtype=np.float64), jac


class TaskInput:
    """What a task is evaluated on: q [rad], t [s], the provider's ``ChainKinematics``, the
    reference sample (tasks that follow the study's reference read it) and, computed on first
    use, the carried tool point ``point``/``point_jacobian`` and line ``line``/``line_jacobian``
    (32 coefficients and ``(32, dof)``)."""

    __slots__ = ("_line", "_point", "kin", "q", "ref", "source", "t")

    def __init__(
        self,
        q: FloatArray,
        kin: ChainKinematics,
        ref: ReferenceSample | None,
        t: float,
        source: ToolSource,
    ) -> None:
        self.q, self.kin, self.ref, self.t, self.source = q, kin, ref, t, source
        self._point: tuple[FloatArray, FloatArray] | None = None
        self._line: tuple[FloatArray, FloatArray] | None = None

    def tool_point(self) -> tuple[FloatArray, FloatArray]:
        """``(X', dX'/dq)``."""
        if self._point is None:
            self._point = self.source.point(self.q, self.kin)
        return self._point

    def tool_line(self) -> tuple[FloatArray, FloatArray]:
        """``(L', dL'/dq)``."""
        if self._line is None:
            self._line = self.source.line(self.q, self.kin)
        return self._line

    def reference(self, task: str) -> ReferenceSample:
        """The reference sample; InvalidInputError naming the task when there is none."""
        if self.ref is None:
            raise InvalidInputError(
                f"task {task!r} follows the reference, but the controller was given none; "
                "give the task its own target"
            )
        return self.ref


class ControlTask(Protocol):
    """The protocol every task satisfies (see the module docstring)."""

    type: ClassVar[str]
    kind: ClassVar[str]
    name: str
    dim: int
    independent_rows: int
    weight: float
    priority: int
    gain: FloatArray

    def evaluate(self, state: TaskInput) -> TaskValue: ...


def task_name(value: Any, default: str) -> str:
    """A task name: a non-empty string of letters, digits, '_' and '-' (default: the type)."""
    name = default if value is None else value
    plain = isinstance(name, str) and name.replace("_", "").replace("-", "").isalnum()
    if not plain:
        raise InvalidInputError(f"a task name must use letters, digits, '_' and '-', got {name!r}")
    return name


def task_gain(value: ArrayLike, dim: int, name: str) -> FloatArray:
    """Gain [1/s], a scalar (every row) or one per row ``(dim,)``, finite and > 0."""
    raw = np.asarray(value)
    if raw.dtype.kind not in "fiu" or raw.dtype == np.bool_:
        raise InvalidInputError(f"task {name!r}: gain must be real [1/s], got {value!r}")
    arr = raw.astype(np.float64)
    if arr.ndim == 0:
        arr = np.full(dim, float(arr))
    elif arr.shape != (dim,):
        raise ShapeError(f"task {name!r} gain", f"() or ({dim},)", tuple(arr.shape))
    if not (np.isfinite(arr).all() and (arr > 0.0).all()):
        raise InvalidInputError(f"task {name!r}: gain must be finite and > 0 [1/s], got {arr}")
    return arr


def task_priority(value: Any, name: str) -> int:
    """Priority level: an integer ≥ 0 (0 = highest)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise InvalidInputError(f"task {name!r}: priority must be an integer >= 0, got {value!r}")
    return int(value)


def positive(value: Any, what: str) -> float:
    """A finite real number > 0 (InvalidInputError naming ``what`` otherwise)."""
    number = real_number(value, what)
    if not number > 0.0:
        raise InvalidInputError(f"{what} must be > 0, got {number}")
    return number


class TaskBase:
    """Name, gain [1/s], weight [-] and priority level shared by the equality tasks, plus the
    protocol's convenience accessors ``residual``, ``jacobian`` and ``feedforward``."""

    type: ClassVar[str] = ""
    kind: ClassVar[str] = EQUALITY
    #: why a class without a registered kernel record (:mod:`cgactl.control.tasks.kernel`)
    #: runs on the Python path (shown in ``path_reason``)
    no_kernel: ClassVar[str] = ""
    dim: int = 0
    independent_rows: int = 0

    def __init__(self, *, name: str | None, gain: ArrayLike, weight: float, priority: int) -> None:
        self.name = task_name(name, self.type)
        #: ``(dim,)`` gain per row [1/s].
        self.gain: FloatArray = task_gain(gain, self.dim, self.name)
        self.weight = positive(weight, f"task {self.name!r} weight")
        self.priority = task_priority(priority, self.name)

    def evaluate(self, state: TaskInput) -> TaskValue:
        """Residual, Jacobian, feed-forward and independent rows at ``state``."""
        raise NotImplementedError

    def residual(self, state: TaskInput) -> FloatArray:
        """``(dim,)`` residual at ``state``."""
        return self.evaluate(state).residual

    def jacobian(self, state: TaskInput) -> FloatArray:
        """``(dim, dof)`` ∂e/∂q at ``state``."""
        return self.evaluate(state).jacobian

    def feedforward(self, state: TaskInput) -> FloatArray:
        """``(dim,)`` −∂e/∂t at ``state`` (the moving target's rate)."""
        return self.evaluate(state).feedforward

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, priority={self.priority})"


class InequalityBase(TaskBase):
    """An inequality ``e ≥ 0`` kept by the QP methods with the velocity damper
    ``ė ≥ −γ e`` (``rate`` γ [1/s]); one row, no gain or priority of its own (it holds at every
    level of a hierarchy)."""

    kind: ClassVar[str] = INEQUALITY
    dim = 1
    independent_rows = 0

    def __init__(self, *, name: str | None, rate: float) -> None:
        super().__init__(name=name, gain=1.0, weight=1.0, priority=0)
        self.rate = positive(rate, f"task {self.name!r} rate")
