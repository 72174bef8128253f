"""The compiled (numba) control path: one task-list engine for the tracking and task-list
controllers, and the closed loop.

:func:`cgactl.control.simulate` asks :func:`run.compiled_form` once for the controller's
compiled form (:class:`integrate.LoopForm`: the step, its buffers and the reference
parameters) and runs it in the one loop of :mod:`.integrate` (zero-order hold, RK4), when the
controller (:func:`form.controller_form`: a task list, or a ``TaskLaw``'s task list) and the
reference (:func:`reference.reference_params`) have compiled forms and the path in force
(:func:`use_path`, ``$CGACTL_PATH``) allows it; over a kinematics provider numba cannot call
(one with a ``kinematics_feed`` or ``task_feed`` hook, e.g. Pinocchio) the step is the
provider's fill and one compiled call (:mod:`.task_feed`). The controllers'
public ``step`` runs the compiled step too (:mod:`.outputs`: the same ``ControlOutput``). The
Python objects remain the readable reference path, held equal by the tests.
"""

from importlib import import_module
from typing import Any

#: Public name → the module that defines it (imported on first use, so that a task's file can
#: import the row layout and the kernel pieces of this package without importing the engine).
_LAZY = {
    "PATHS": "path",
    "active_path": "path",
    "use_path": "path",
    "controller_form": "form",
    "reference_params": "reference",
    "StackForm": "task_form",
    "stack_form": "task_form",
    "CompiledTaskStep": "task_stepper",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(f"{__name__}.{module}"), name)


__all__ = [
    "PATHS",
    "CompiledTaskStep",
    "StackForm",
    "active_path",
    "controller_form",
    "reference_params",
    "stack_form",
    "use_path",
]
