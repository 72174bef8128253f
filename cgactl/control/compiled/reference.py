"""Compiled forms of the shipped references: a small parameter array and one numba sampler.

Layout of the array (``P_*`` indices): the kind, a rigid transform (R row-major, p) applied to
the sample (identity unless the reference is a :class:`~cgactl.control.TransformedReference`,
nested ones composed), the unit tool direction, then the kind's numbers. The formulas are
those of the ``sample`` methods in :mod:`cgactl.control.references`, operation for operation.
A reference may also name the reference it samples with a ``compiled_reference`` attribute
(a wrapper that only observes the calls, such as a progress reporter).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
from cgactl.control.references import (
    BipedHipReference,
    CircleReference,
    OscillationReference,
    OutAndBackReference,
    ReferenceSample,
    SetPoint,
    TransformedReference,
)

FloatArray = NDArray[np.float64]
SETPOINT, CIRCLE, HIP, OSCILLATION, OUT_AND_BACK = 0.0, 1.0, 2.0, 3.0, 4.0
P_KIND, P_R, P_P, P_DIR, P_ARGS = 0, 1, 10, 13, 16
PARAMS_SIZE = P_ARGS + 12
_PLANE_AXES = {"xy": (0, 1), "yz": (1, 2), "zx": (2, 0), "xz": (0, 2), "yx": (1, 0), "zy": (2, 1)}


def load_sample(ref: ReferenceSample, out: FloatArray) -> FloatArray:
    """Copy a reference sample's position [m], velocity [m/s], direction and direction rate
    [1/s] into the buffer ``out`` ``(REF_SIZE,)`` (layout R_*); returns ``out``."""
    # one call (layout R_POS, R_VEL, R_DIR, R_RATE: consecutive (3,) blocks)
    np.concatenate((ref.position, ref.velocity, ref.direction, ref.direction_rate), out=out)
    return out


def _own(reference: Any) -> FloatArray | None:
    """The parameters of an untransformed reference (identity transform), or None."""
    out = np.zeros(PARAMS_SIZE)
    kind = type(reference)
    args = out[P_ARGS:]
    if kind is SetPoint:
        out[P_KIND] = SETPOINT
        args[:3] = reference.position
    elif kind is CircleReference:
        out[P_KIND] = CIRCLE
        ia, ib = _PLANE_AXES[reference.plane]
        args[:3] = reference.centre
        args[3:8] = (reference.radius, reference.omega, reference.phase, ia, ib)
    elif kind is BipedHipReference:
        out[P_KIND] = HIP
        args[:3], args[3:6], args[6:9] = reference.offset, reference.amplitude, reference.omega
        args[9:12] = [1.0 if k == "sin" else 0.0 for k in reference.kinds]
    elif kind is OscillationReference or kind is OutAndBackReference:
        out[P_KIND] = OSCILLATION if kind is OscillationReference else OUT_AND_BACK
        args[:3], args[3:6] = reference.centre, reference.axis
        args[6] = reference.amplitude
        args[7] = reference.omega if kind is OscillationReference else reference.period
    else:
        return None
    out[P_R : P_R + 9] = np.eye(3).ravel()
    out[P_DIR : P_DIR + 3] = reference.direction
    return out


def reference_params(reference: Any) -> FloatArray | None:
    """The compiled form of ``reference``, or None when it has none (the Python loop runs)."""
    inner = getattr(reference, "compiled_reference", None)
    if inner is not None:
        return reference_params(inner)
    if type(reference) is TransformedReference:
        params = reference_params(reference.reference)
        if params is None:
            return None
        R_in = params[P_R : P_R + 9].reshape(3, 3)
        R, p = reference.T[:3, :3], reference.T[:3, 3]
        params[P_P : P_P + 3] = R @ params[P_P : P_P + 3] + p
        params[P_R : P_R + 9] = (R @ R_in).ravel()
        return params
    return _own(reference)


@njit(cache=True)
def sample(params: FloatArray, t: float, out: FloatArray) -> int:  # pragma: no cover - compiled
    """Write the sample at t [s] into ``out`` (layout R_*); returns OK or FAIL_REF."""
    kind = params[P_KIND]
    a = params[P_ARGS:]
    pos = np.empty(3)
    vel = np.zeros(3)
    rate = np.zeros(3)
    if kind == SETPOINT:
        pos[:] = a[:3]
    elif kind == CIRCLE:
        ia, ib = int(a[6]), int(a[7])
        angle = a[4] * t + a[5]
        c, s = math.cos(angle), math.sin(angle)
        pos[:] = a[:3]
        pos[ia] += a[3] * c
        pos[ib] += a[3] * s
        vel[ia] = -a[3] * a[4] * s
        vel[ib] = a[3] * a[4] * c
    elif kind == HIP:
        for k in range(3):
            phase = a[6 + k] * t
            if a[9 + k] == 1.0:
                value, slope = math.sin(phase), math.cos(phase)
            else:
                value, slope = math.cos(phase), -math.sin(phase)
            pos[k] = a[k] + a[3 + k] * value
            vel[k] = a[3 + k] * (slope * a[6 + k])
    elif kind == OSCILLATION:
        s, c = math.sin(a[7] * t), math.cos(a[7] * t)
        for k in range(3):
            pos[k] = a[k] + a[6] * s * a[3 + k]
            vel[k] = a[6] * a[7] * c * a[3 + k]
    else:  # OUT_AND_BACK
        offset, speed = 0.0, 0.0
        if t < a[7]:
            phase = math.pi * t / a[7]
            offset = a[6] * math.sin(phase) ** 2
            speed = a[6] * (math.pi / a[7]) * math.sin(2.0 * phase)
        for k in range(3):
            pos[k] = a[k] + offset * a[3 + k]
            vel[k] = speed * a[3 + k]
    R = params[P_R : P_R + 9]
    for i in range(3):
        out[lay.R_POS + i] = (
            R[3 * i] * pos[0] + R[3 * i + 1] * pos[1] + R[3 * i + 2] * pos[2] + params[P_P + i]
        )
        out[lay.R_VEL + i] = R[3 * i] * vel[0] + R[3 * i + 1] * vel[1] + R[3 * i + 2] * vel[2]
        d = params[P_DIR:]
        out[lay.R_DIR + i] = R[3 * i] * d[0] + R[3 * i + 1] * d[1] + R[3 * i + 2] * d[2]
        out[lay.R_RATE + i] = R[3 * i] * rate[0] + R[3 * i + 1] * rate[1] + R[3 * i + 2] * rate[2]
    for k in range(lay.REF_SIZE):
        if not math.isfinite(out[k]):
            return lay.FAIL_REF
    return lay.OK
