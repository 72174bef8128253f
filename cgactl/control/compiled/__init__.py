"""The compiled (numba) control path: the tracking and task-list steps and the closed loop.

:func:`cgactl.control.simulate` runs :func:`loop.run` (:func:`task_loop.run` for a task list)
when the controller (:func:`form.controller_form`, :func:`task_form.stack_form`) and the
reference (:func:`reference.reference_params`) have compiled forms and the path in force
(:func:`use_path`, ``$CGACTL_PATH``) allows it; over a kinematics provider numba cannot call
(one with a ``kinematics_feed`` hook, e.g. Pinocchio) it runs :func:`feed.run`, the compiled
step in a Python loop. The controllers' public ``step`` runs the compiled step too
(:mod:`.outputs`: the same ``ControlOutput``). The Python objects remain the readable reference
path, held equal by the tests.
"""

from cgactl.control.compiled.form import ControllerForm, controller_form, law_params
from cgactl.control.compiled.path import PATHS, active_path, use_path
from cgactl.control.compiled.reference import reference_params
from cgactl.control.compiled.stepper import CompiledStep
from cgactl.control.compiled.task_form import StackForm, stack_form
from cgactl.control.compiled.task_stepper import CompiledTaskStep

__all__ = [
    "PATHS",
    "CompiledStep",
    "CompiledTaskStep",
    "ControllerForm",
    "StackForm",
    "active_path",
    "controller_form",
    "law_params",
    "reference_params",
    "stack_form",
    "use_path",
]
