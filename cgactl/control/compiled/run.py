"""The compiled-loop entry of :func:`cgactl.control.simulate`: run it or say it cannot."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.control.compiled import feed, loop, task_feed, task_loop
from cgactl.control.compiled.form import controller_form
from cgactl.control.compiled.path import active_path
from cgactl.control.compiled.reference import reference_params
from cgactl.control.compiled.task_form import stack_form
from cgactl.control.tasks import TaskController

FloatArray = NDArray[np.float64]


def compiled_run(
    controller: Any, reference: Any, q0: FloatArray, dt: float, n: int, integrator: str
) -> loop.LoopRun | str:
    """The compiled run of n samples, or why the Python loop runs instead: the path in force
    is ``"python"``, or the controller or the reference has no compiled form.

    The whole loop compiles over a ``SerialChain`` (``LoopRun.path`` ``"compiled"``); over a
    provider with a ``kinematics_feed`` hook (a task list: a ``task_feed`` hook) the loop stays
    in Python around one compiled call per step (:mod:`.feed`, :mod:`.task_feed`, path
    ``"compiled-step"``).

    Hook: a controller of a higher layer offers its own loop as a method
    ``compiled_run(reference, q0, dt, n, integrator) -> LoopRun | str | None``; it runs
    instead (a string or None: it declined, the string saying why)."""
    if active_path() == "python":
        return "the path in force is 'python'"
    own = getattr(controller, "compiled_run", None)
    if own is not None:
        run: loop.LoopRun | str | None = own(reference, q0, dt, n, integrator)
        if run is None:
            return f"{type(controller).__name__} declined to run its compiled loop"
        return run
    params = reference_params(reference)
    form = controller_form(controller)
    if form is not None:
        if params is None:
            return f"the reference {type(reference).__name__} has no compiled form"
        return loop.run(form, params, q0, dt, n, integrator)
    fed = feed.feed_form(controller)
    if fed is not None:
        if params is None:
            return f"the reference {type(reference).__name__} has no compiled form"
        fed_run = feed.run(fed, params, q0, dt, n, integrator)
        if fed_run is None:
            return f"{type(fed.provider).__name__} declined to feed the compiled step"
        return fed_run
    listed = task_feed.task_feed_form(controller)
    if listed is not None:
        if isinstance(listed, str):
            return f"{type(controller).__name__} has no compiled form: {listed}"
        if params is None:
            return f"the reference {type(reference).__name__} has no compiled form"
        listed_run = task_feed.run(listed, params, q0, dt, n, integrator)
        if isinstance(listed_run, str):
            provider = type(listed.provider).__name__
            return f"{provider} declined to feed the compiled task step: {listed_run}"
        return listed_run
    if not isinstance(controller, TaskController):
        return f"{type(controller).__name__} has no compiled form"
    tasks = stack_form(controller)
    if isinstance(tasks, str):
        return f"{type(controller).__name__} has no compiled form: {tasks}"
    if params is None:
        return f"the reference {type(reference).__name__} has no compiled form"
    return task_loop.run(tasks, params, q0, dt, n, integrator)
