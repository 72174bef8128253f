"""The controllers of task lists for the built-in method kinds (each kind's ``build_tasks``):

- ``cga``: :class:`cgactl.control.tasks.TaskController` on the CGA chain (the tasks' residuals in
  the algebra, Jacobians from ``SerialChain.entity_jacobian``);
- ``pinocchio``: the same controller on ``PinocchioKinematics``, whose ``evaluate_task`` hook
  runs the Euclidean twins (``baselines.euclidean_tasks``);
- ``qp``: :class:`baselines.qp_tasks.TaskQPController` (equalities as costs, a cascade of QPs
  for priority levels, inequalities as velocity-damper constraints exact for the zero-order
  hold) on the kinematics its ``kinematics`` option names.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from cgactl.studies.methods import MethodContext, MethodSpec


def build_cga(method: MethodSpec, ctx: MethodContext, stack: Any) -> Any:
    from cgactl.control.tasks import TaskController

    return TaskController(ctx.entry.cga_chain(ctx.chain), stack, name=method.name)


def build_pinocchio(method: MethodSpec, ctx: MethodContext, stack: Any) -> Any:
    from cgactl.control.tasks import TaskController

    return TaskController(ctx.entry.pinocchio_kinematics(ctx.chain), stack, name=method.name)


def build_qp(method: MethodSpec, ctx: MethodContext, stack: Any) -> Any:
    from cgactl.baselines.qp_tasks import TaskQPController
    from cgactl.studies.methods import qp_kinematics

    kin = qp_kinematics(method, ctx)
    spec = ctx.entry.chain(ctx.chain)
    return TaskQPController(
        kin, stack, ctx.lower, ctx.upper, spec.velocity_limit, ctx.dt,
        solver=method.option("solver"), regularization=method.option("regularization"),
        name=method.name,
    )  # fmt: skip
