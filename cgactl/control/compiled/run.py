"""The compiled-loop entry of :func:`cgactl.control.simulate`: a controller's one compiled form
(:class:`.integrate.LoopForm`), run by the loop of :mod:`.integrate`, or why it has none."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.task_feed as task_feed
import cgactl.control.compiled.task_loop as task_loop
from cgactl.chain.serial_chain import SerialChain
from cgactl.control.compiled.form import controller_form
from cgactl.control.compiled.integrate import LoopForm, LoopRun, run_form
from cgactl.control.compiled.path import active_path
from cgactl.control.compiled.reference import reference_params
from cgactl.control.controller import TrackingController
from cgactl.control.tasks.controller import TaskController

FloatArray = NDArray[np.float64]


def compiled_run(
    controller: Any, reference: Any, q0: FloatArray, dt: float, n: int, integrator: str
) -> LoopRun | str:
    """The compiled run of n samples, or why the Python loop runs instead: the path in force
    is ``"python"``, or the controller or the reference has no compiled form.

    Hook: a controller of a higher layer offers its own loop as a method
    ``compiled_run(reference, q0, dt, n, integrator) -> LoopRun | str | None``; it runs
    instead (a string or None: it declined, the string saying why)."""
    if active_path() == "python":
        return "the path in force is 'python'"
    own = getattr(controller, "compiled_run", None)
    if own is not None:
        run: LoopRun | str | None = own(reference, q0, dt, n, integrator)
        if run is None:
            return f"{type(controller).__name__} declined to run its compiled loop"
        return run
    form = compiled_form(controller, reference, n, dt)
    if isinstance(form, str):
        return form
    return run_form(form, q0, dt, n, integrator)


def compiled_form(controller: Any, reference: Any, n: int, dt: float) -> LoopForm | str:
    """The loop form of n samples of ``controller`` following ``reference`` at the period
    dt [s], or why it has none. The whole loop compiles over a ``SerialChain`` (``LoopRun.path``
    ``"compiled"``); over a provider with a ``kinematics_feed`` hook (a task list: a
    ``task_feed`` hook) the step is the provider's fill and one compiled call
    (:mod:`.task_feed`, path ``"compiled-step"``)."""
    name = type(controller).__name__
    kind = type(controller)
    if kind is not TrackingController and kind is not TaskController:
        return f"{name} has no compiled form"
    chain = type(controller.kinematics) is SerialChain
    params = reference_params(reference)
    no_reference = f"the reference {type(reference).__name__} has no compiled form"
    if chain:
        tasks = controller_form(controller)
        if isinstance(tasks, str):
            return f"{name} has no compiled form" + ("" if kind is TrackingController
                                                    else f": {tasks}")  # fmt: skip
        return no_reference if params is None else task_loop.loop_form(tasks, params, n)
    listed = task_feed.task_feed_form(controller)
    if listed is None and kind is TrackingController:
        return f"{name} has no compiled form"
    if listed is None:
        kin = type(controller.kinematics).__name__
        return f"{name} has no compiled form: its kinematics {kin} is not a SerialChain"
    if isinstance(listed, str):
        return f"{name} has no compiled form: {listed}"
    if params is None:
        return no_reference
    made_list = task_feed.loop_form(listed, params, n, dt)
    if isinstance(made_list, str):
        if listed.evaluate:
            return made_list
        provider = type(listed.provider).__name__
        return f"{provider} declined to feed the compiled task step: {made_list}"
    return made_list
