"""Compiled forms of controllers: a :class:`~cgactl.control.TrackingController` whose law is a
:class:`~cgactl.control.TaskLaw` and whose kinematics is a :class:`~cgactl.SerialChain` packs
into ``(chain data, law numbers)``; anything else has no compiled form (None)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
from cgactl.chain.serial_chain import SerialChain
from cgactl.control.controller import TrackingController
from cgactl.control.dls import DampedPinv, PlainPinv
from cgactl.control.law import TaskLaw

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ControllerForm:
    """What the compiled step needs: the packed chain (``SerialChain`` data), the law's
    numbers (layout ``L_*``), the orientation error size (3 or 6) and the dof."""

    chain: FloatArray
    law: FloatArray
    n_o: int
    dof: int


def law_params(law: TaskLaw) -> FloatArray | None:
    """The law as a ``(LAW_SIZE,)`` array, or None for a law the compiled step does not do."""
    if type(law) is not TaskLaw:
        return None
    pinv = law.pinv_solver
    out = np.zeros(lay.LAW_SIZE)
    out[lay.L_MODE] = 1.0 if law.orientation_mode == "line" else 0.0
    out[lay.L_COMB] = lay.COMBINATION_CODES[law.combination]
    if type(pinv) is DampedPinv:
        out[lay.L_PINV] = 1.0
        out[lay.L_ALPHA0] = float(pinv.alpha0)
        out[lay.L_HS] = float(pinv.h_s)
        out[lay.L_SCHED] = 0.0 if pinv.schedule == "linear" else 1.0
    elif type(pinv) is not PlainPinv:
        return None
    out[lay.L_RTOL] = float(pinv.rtol)
    out[lay.L_HMEAS] = 0.0 if law.h_measure == "position" else 1.0
    k1 = np.asarray(law.k1, dtype=np.float64)
    k2 = np.asarray(law.k2, dtype=np.float64)
    out[lay.L_K1 : lay.L_K1 + 3] = k1
    out[lay.L_K2 : lay.L_K2 + k2.size] = k2
    return out


def controller_form(controller: Any) -> ControllerForm | None:
    """The compiled form of ``controller``, or None (then the Python loop runs)."""
    if type(controller) is not TrackingController:
        return None
    kin = controller.kinematics
    if type(kin) is not SerialChain:
        return None
    law = law_params(controller.law)
    if law is None:
        return None
    n_o = 6 if controller.law.orientation_mode == "line" else 3
    return ControllerForm(np.ascontiguousarray(kin._data), law, n_o, int(kin.dof))
