"""Readable display of multivectors in the null basis {e1, e2, e3, e0, e∞}.

Coefficients are stored in the e1..e5 basis; for display they are re-expressed on the blades
``e0^a ∧ e_A ∧ e∞^b`` (A ⊂ {1, 2, 3}), printed as e.g. ``e1∞``, ``e01``, ``e0∞``, ``e023∞``.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from numpy.typing import NDArray

from cgactl.basis import N_BLADES, NAME_TO_INDEX
from cgactl.kernels import product

FloatArray = NDArray[np.float64]


def _null_basis() -> tuple[list[str], FloatArray]:
    def vec(i: int) -> FloatArray:
        a = np.zeros(N_BLADES)
        a[i] = 1.0
        return a

    e = {k: vec(NAME_TO_INDEX[f"e{k}"]) for k in (1, 2, 3)}
    e4, e5 = vec(NAME_TO_INDEX["e4"]), vec(NAME_TO_INDEX["e5"])
    einf = e4 + e5
    e0 = 0.5 * (e5 - e4)
    one = vec(0)
    names: list[tuple[tuple[int, int, bool, tuple[int, ...]], str, FloatArray]] = []
    for has0 in (False, True):
        for grade in range(4):
            for combo in combinations((1, 2, 3), grade):
                for hasinf in (False, True):
                    blade = e0 if has0 else one
                    for k in combo:
                        blade = product("outer", blade, e[k])
                    if hasinf:
                        blade = product("outer", blade, einf)
                    label = "e" + ("0" if has0 else "") + "".join(map(str, combo))
                    label += "∞" if hasinf else ""
                    label = "1" if label == "e" else label
                    names.append(
                        ((grade + has0 + hasinf, has0 + hasinf, not has0, combo), label, blade)
                    )
    names.sort(key=lambda t: t[0])
    columns = np.stack([t[2] for t in names], axis=1)
    inverse = np.asarray(np.linalg.inv(columns), dtype=np.float64)
    return [t[1] for t in names], inverse


NULL_NAMES, TO_NULL = _null_basis()


def null_coefficients(coefficients: FloatArray) -> dict[str, float]:
    """Non-zero coefficients in the null basis, keyed by display name."""
    values = TO_NULL @ coefficients
    return {n: float(v) for n, v in zip(NULL_NAMES, values, strict=True) if v != 0.0}


def format_null_basis(coefficients: FloatArray, digits: int = 6) -> str:
    """``"1.0 + 0.5 e12 - 0.25 e1∞"`` style text; terms below 1e-15 relative are omitted."""
    values = TO_NULL @ coefficients
    scale = max(1.0, float(np.max(np.abs(values))))
    parts: list[str] = []
    for name, value in zip(NULL_NAMES, values, strict=True):
        if abs(value) <= 1e-15 * scale:
            continue
        mag = f"{abs(value):.{digits}g}"
        if "." not in mag and "e" not in mag and "inf" not in mag:
            mag += ".0"
        term = mag if name == "1" else f"{mag} {name}"
        if not parts:
            parts.append(term if value >= 0 else f"-{term}")
        else:
            parts.append(("+ " if value >= 0 else "- ") + term)
    return " ".join(parts) if parts else "0"
