"""The motor subalgebra as Multivectors: the generic (and casadi-symbolic) path of
:class:`cgactl.SerialChain`.

Motors are stored by their eight coefficients on (1, e23, e31, e12, e1∞, e2∞, e3∞, e123∞),
where e_i∞ = e_i4 + e_i5 and e123∞ = e1234 + e1235 in the e1..e5 blade basis.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.motors import motor_multivector, screw_motor
from cgactl.multivector import Multivector

FloatArray = NDArray[np.float64]


def null_vector_rows(v: Multivector) -> list[Any]:
    """Coefficients of a vector on (e1, e2, e3, e∞, e0): c4 e4 + c5 e5 = ½(c4 + c5) e∞ +
    (c5 - c4) e0."""
    c = v.coefficients
    return [c[1], c[2], c[3], 0.5 * (c[4] + c[5]), c[5] - c[4]]


def stack_columns(columns: list[list[Any]]) -> Any:
    """Columns → (rows, dof) array: float64 for numbers, object for casadi expressions."""
    numeric = all(isinstance(x, (float, np.floating)) for col in columns for x in col)
    return np.array(columns, dtype=np.float64 if numeric else object).T


def joint_motor_multivector(
    generator: FloatArray, kind: str, q: Any, pitch: float = 0.0
) -> Multivector:
    """``exp(-q G/2)``: ``cos(q/2) - sin(q/2) L`` (revolute), ``1 - ½ q d e∞`` (prismatic) or
    the library's screw motor (:func:`cgactl.motors.screw_motor`) about the axis line
    ``(n, m)`` of a helical generator ``(n, m + h n)`` with pitch h [m/rad]."""
    if kind == "prismatic":
        return motor_multivector([1.0, *(-0.5 * q * g for g in generator), 0.0])
    if kind == "helical":
        n, moment = generator[:3], generator[3:] - pitch * generator[:3]
        return screw_motor(np.concatenate([n, moment]), q, pitch)
    if type(q).__module__.startswith("casadi"):
        import casadi

        c, s = casadi.cos(0.5 * q), casadi.sin(0.5 * q)
    else:
        c, s = math.cos(0.5 * q), math.sin(0.5 * q)
    return motor_multivector([c, *(-s * g for g in generator), 0.0])
