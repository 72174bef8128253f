"""The blade basis of G(4,1) and its product tables.

Blades are bitmasks over e1..e5 (bit 0 = e1, ..., bit 4 = e5) and are stored in canonical
order: by grade, then lexicographically (1, e1, ..., e5, e12, e13, ..., e45, e123, ...,
e12345). The metric is diag(+1, +1, +1, +1, -1). Every product table maps a pair of blade
indices (i, j) to the index k of the result blade and a sign (0 where the product vanishes).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import UnknownBladeError

N_DIMS = 5
N_BLADES = 1 << N_DIMS
METRIC = (1.0, 1.0, 1.0, 1.0, -1.0)


def _canonical_masks() -> list[int]:
    masks: list[int] = []
    for grade in range(N_DIMS + 1):
        for combo in combinations(range(N_DIMS), grade):
            masks.append(sum(1 << i for i in combo))
    return masks


BLADE_MASKS: tuple[int, ...] = tuple(_canonical_masks())
MASK_TO_INDEX: dict[int, int] = {m: i for i, m in enumerate(BLADE_MASKS)}
GRADES: NDArray[np.int64] = np.array([bin(m).count("1") for m in BLADE_MASKS], dtype=np.int64)
BLADE_NAMES: tuple[str, ...] = tuple(
    "1" if m == 0 else "e" + "".join(str(i + 1) for i in range(N_DIMS) if m >> i & 1)
    for m in BLADE_MASKS
)
NAME_TO_INDEX: dict[str, int] = {n: i for i, n in enumerate(BLADE_NAMES)}


def _reorder_sign(a: int, b: int) -> float:
    """Sign of moving the basis vectors of blade b past those of blade a (canonical order)."""
    swaps = 0
    a >>= 1
    while a:
        swaps += bin(a & b).count("1")
        a >>= 1
    return -1.0 if swaps & 1 else 1.0


def _metric_sign(common: int) -> float:
    sign = 1.0
    for i in range(N_DIMS):
        if common >> i & 1:
            sign *= METRIC[i]
    return sign


def _build_tables() -> dict[str, tuple[NDArray[np.int64], NDArray[np.float64]]]:
    n = N_BLADES
    index = np.zeros((n, n), dtype=np.int64)
    gp = np.zeros((n, n))
    for i, a in enumerate(BLADE_MASKS):
        for j, b in enumerate(BLADE_MASKS):
            index[i, j] = MASK_TO_INDEX[a ^ b]
            gp[i, j] = _reorder_sign(a, b) * _metric_sign(a & b)
    ga = GRADES[:, None]
    gb = GRADES[None, :]
    gk = GRADES[index]
    outer = np.where(gk == ga + gb, gp, 0.0)
    left = np.where(gk == gb - ga, gp, 0.0)  # A ⌋ B: grade(B) - grade(A)
    right = np.where(gk == ga - gb, gp, 0.0)  # A ⌊ B: grade(A) - grade(B)
    hestenes = np.where((gk == np.abs(ga - gb)) & (ga > 0) & (gb > 0), gp, 0.0)
    scalar = np.where(gk == 0, gp, 0.0)
    return {
        "gp": (index, gp),
        "outer": (index, outer),
        "left": (index, left),
        "right": (index, right),
        "inner": (index, hestenes),
        "scalar": (index, scalar),
    }


TABLES = _build_tables()
PRODUCT_INDEX: NDArray[np.int64] = TABLES["gp"][0]

REVERSE_SIGNS: NDArray[np.float64] = np.array(
    [(-1.0) ** (g * (g - 1) // 2) for g in GRADES], dtype=np.float64
)
INVOLUTION_SIGNS: NDArray[np.float64] = np.array([(-1.0) ** g for g in GRADES], dtype=np.float64)
CONJUGATE_SIGNS: NDArray[np.float64] = REVERSE_SIGNS * INVOLUTION_SIGNS


def blade_index(name: str) -> tuple[int, float]:
    """Index and sign of a blade name in the e1..e5 basis.

    ``"1"`` or ``""`` is the scalar; ``"e12"`` is e1∧e2; a permuted name such as ``"e21"``
    returns the canonical index with sign -1.

    Raises:
        UnknownBladeError: the name is not a blade of G(4,1).
    """
    if name in NAME_TO_INDEX:
        return NAME_TO_INDEX[name], 1.0
    if name in ("", "1", "scalar"):
        return 0, 1.0
    if not name.startswith("e") or len(name) < 2:
        raise UnknownBladeError(name)
    digits = name[1:]
    if (
        not digits.isdigit()
        or any(d not in "12345" for d in digits)
        or len(set(digits)) != len(digits)
    ):
        raise UnknownBladeError(name)
    order = [int(d) for d in digits]
    # count inversions for the sign of the permutation to canonical order
    inversions = sum(
        1 for x in range(len(order)) for y in range(x + 1, len(order)) if order[x] > order[y]
    )
    mask = sum(1 << (d - 1) for d in order)
    return MASK_TO_INDEX[mask], -1.0 if inversions & 1 else 1.0


def grade_mask(*grades: int) -> NDArray[np.bool_]:
    """Boolean mask over the 32 blades selecting the given grades."""
    return np.isin(GRADES, np.array(grades, dtype=np.int64))
