"""The compiled-loop entry of :func:`cgactl.control.simulate`: run it or say it cannot."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.control.compiled import loop
from cgactl.control.compiled.form import controller_form
from cgactl.control.compiled.path import active_path
from cgactl.control.compiled.reference import reference_params

FloatArray = NDArray[np.float64]


def compiled_run(
    controller: Any, reference: Any, q0: FloatArray, dt: float, n: int, integrator: str
) -> loop.LoopRun | None:
    """The compiled run of n samples, or None when the path in force is ``"python"`` or the
    controller or the reference has no compiled form (then the Python loop runs).

    Hook: a controller of a higher layer offers its own loop as a method
    ``compiled_run(reference, q0, dt, n, integrator) -> LoopRun | None``; it runs instead."""
    if active_path() == "python":
        return None
    own = getattr(controller, "compiled_run", None)
    if own is not None:
        run: loop.LoopRun | None = own(reference, q0, dt, n, integrator)
        return run
    form = controller_form(controller)
    if form is None:
        return None
    params = reference_params(reference)
    if params is None:
        return None
    return loop.run(form, params, q0, dt, n, integrator)
