"""Tasks as objects: one class per task (one file each), one protocol, and their combiner.

Protocol (:class:`~cgactl.control.tasks.base.ControlTask`): ``type`` (the study type), ``kind``
(``"equality"`` or ``"inequality"``), ``name``, ``dim``, ``independent_rows``, ``gain`` [1/s],
``weight``, ``priority`` and ``evaluate(state) -> TaskValue`` (residual, Jacobian, feed-forward
of a moving target, independent rows); ``residual``, ``jacobian`` and ``feedforward`` read it.
Targets are cgactl entities (Multivectors of :mod:`cgactl.entities`) or the numbers that
build them, optionally translating at a constant ``velocity`` [m/s].

- following the reference: :class:`PositionTask`, :class:`DirectionTask`, :class:`LineTask`
  (the paper's pair, what :class:`~cgactl.control.TaskLaw` builds), and :class:`PoseTask` (the
  full 6-D pose: the reference's position and a fixed orientation);
- primitives (equalities): :class:`PointOnPlane`, :class:`PointOnSphere`, :class:`PointOnLine`,
  :class:`PointOnCircle`, :class:`AxisThroughPoint`, :class:`AxisOnLine`, :class:`AxisInPlane`,
  :class:`AxisTangentToSphere`;
- inequalities (QP methods): :class:`InsideSphere`, :class:`OutsideSphere`, :class:`AbovePlane`;
- :class:`PostureTask` (q → q_ref, for the lowest priority);
- :class:`TaskStack` (weighted stack or strict hierarchy) and :class:`TaskController`.

The residuals, Jacobians and Euclidean forms are in docs/conventions.md ("Tasks").
"""

from cgactl.control.tasks.above_plane import AbovePlane
from cgactl.control.tasks.axis_in_plane import AxisInPlane
from cgactl.control.tasks.axis_on_line import AxisOnLine
from cgactl.control.tasks.axis_tangent_to_sphere import AxisTangentToSphere
from cgactl.control.tasks.axis_through_point import AxisThroughPoint
from cgactl.control.tasks.base import (
    EQUALITY,
    INEQUALITY,
    ControlTask,
    TaskBase,
    TaskInput,
    TaskValue,
    ToolSource,
)
from cgactl.control.tasks.controller import TaskController, TaskSolveInfo, evaluate_tasks
from cgactl.control.tasks.direction import DirectionTask
from cgactl.control.tasks.from_law import law_tasks
from cgactl.control.tasks.inside_sphere import InsideSphere
from cgactl.control.tasks.line import LineTask
from cgactl.control.tasks.outside_sphere import OutsideSphere
from cgactl.control.tasks.point_on_circle import PointOnCircle
from cgactl.control.tasks.point_on_line import PointOnLine
from cgactl.control.tasks.point_on_plane import PointOnPlane
from cgactl.control.tasks.point_on_sphere import PointOnSphere
from cgactl.control.tasks.pose import PoseTask
from cgactl.control.tasks.position import PositionTask
from cgactl.control.tasks.posture import PostureTask
from cgactl.control.tasks.stack import TaskStack
from cgactl.registry import import_files

#: The package's files that are not a task type (the protocol, the records, the combiners).
SUPPORT_FILES = ("base", "controller", "from_law", "kernel", "products", "schema", "stack",
                 "targets")  # fmt: skip
#: The task type files found in this package, each imported: a type's file registers its
#: records (its kernel, its study-file kind) when imported, so a new type needs only its file;
#: the imports above give the shipped classes their short names.
TASK_FILES = import_files(__name__, __path__, SUPPORT_FILES)

__all__ = [
    "EQUALITY",
    "INEQUALITY",
    "AbovePlane",
    "AxisInPlane",
    "AxisOnLine",
    "AxisTangentToSphere",
    "AxisThroughPoint",
    "ControlTask",
    "DirectionTask",
    "InsideSphere",
    "LineTask",
    "OutsideSphere",
    "PointOnCircle",
    "PointOnLine",
    "PointOnPlane",
    "PointOnSphere",
    "PoseTask",
    "PositionTask",
    "PostureTask",
    "TaskBase",
    "TaskController",
    "TaskInput",
    "TaskSolveInfo",
    "TaskStack",
    "TaskValue",
    "ToolSource",
    "evaluate_tasks",
    "law_tasks",
]
