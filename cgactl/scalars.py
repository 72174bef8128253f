"""Scalar operands of the algebra: float64 numbers or casadi symbols (``SX``/``MX``), and the
few operations that must treat the two differently."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl import kernels
from cgactl.basis import N_BLADES
from cgactl.errors import NonFiniteError


def is_symbol(value: Any) -> bool:
    return type(value).__module__.startswith("casadi")


def is_scalar_like(value: Any) -> bool:
    return isinstance(value, (int, float, np.floating, np.integer)) or is_symbol(value)


def times(value: Any, factor: Any) -> Any:
    """``value * factor`` with a casadi factor on the left of the operator (a numpy scalar on
    the left would try to turn the symbol into an array)."""
    return factor * value if is_symbol(factor) else value * factor


def scale(coefficients: NDArray[Any], factor: Any) -> NDArray[Any]:
    """Coefficients times a scalar; element by element (exact zeros kept) for a symbol,
    since ``ndarray * SX`` would make casadi swallow the whole array into one SX column."""
    if not is_symbol(factor):
        scaled: NDArray[Any] = coefficients * factor
        return scaled
    out = np.empty(N_BLADES, dtype=object)
    for i, c in enumerate(coefficients):
        out[i] = 0.0 if kernels.is_zero(c) else factor * c
    return out


def check_finite_scalar(value: Any) -> None:
    """NonFiniteError for a NaN or infinite numeric scalar operand (symbols pass)."""
    if not is_symbol(value) and not math.isfinite(float(value)):
        raise NonFiniteError("scalar operand", detail=f"{value!r}; use a finite number")
