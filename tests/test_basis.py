"""Blade tables of G(4,1) against an independent product of index lists (bubble sort)."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl.basis import BLADE_NAMES, GRADES, N_BLADES, TABLES, blade_index, grade_mask
from cgactl.errors import UnknownBladeError

METRIC = {1: 1.0, 2: 1.0, 3: 1.0, 4: 1.0, 5: -1.0}


def brute_product(a: tuple[int, ...], b: tuple[int, ...]) -> tuple[tuple[int, ...], float]:
    """e_a e_b by sorting the concatenated index list and contracting equal neighbours."""
    word = list(a) + list(b)
    sign = 1.0
    changed = True
    while changed:
        changed = False
        for k in range(len(word) - 1):
            if word[k] > word[k + 1]:
                word[k], word[k + 1] = word[k + 1], word[k]
                sign = -sign
                changed = True
            elif word[k] == word[k + 1]:
                sign *= METRIC[word[k]]
                del word[k : k + 2]
                changed = True
                break
    return tuple(word), sign


def indices(name: str) -> tuple[int, ...]:
    return () if name == "1" else tuple(int(d) for d in name[1:])


def test_32_canonical_blades_by_grade_then_lexicographic() -> None:
    assert N_BLADES == 32 and len(set(BLADE_NAMES)) == 32
    assert BLADE_NAMES[:7] == ("1", "e1", "e2", "e3", "e4", "e5", "e12")
    assert BLADE_NAMES[-1] == "e12345"
    assert list(GRADES) == sorted(GRADES)
    assert np.bincount(GRADES).tolist() == [1, 5, 10, 10, 5, 1]


def test_geometric_product_table_matches_brute_force() -> None:
    index, sign = TABLES["gp"]
    for i, na in enumerate(BLADE_NAMES):
        for j, nb in enumerate(BLADE_NAMES):
            word, s = brute_product(indices(na), indices(nb))
            k = BLADE_NAMES.index("1" if not word else "e" + "".join(map(str, word)))
            assert index[i, j] == k and sign[i, j] == s, (na, nb)


@pytest.mark.parametrize(
    ("kind", "keep"),
    [
        ("outer", lambda r, s, k: k == r + s),
        ("left", lambda r, s, k: k == s - r),
        ("right", lambda r, s, k: k == r - s),
        ("inner", lambda r, s, k: k == abs(r - s) and r > 0 and s > 0),
        ("scalar", lambda r, s, k: k == 0),
    ],
)
def test_derived_tables_are_grade_selections_of_the_geometric_product(kind, keep) -> None:  # type: ignore[no-untyped-def]
    index, gp = TABLES["gp"]
    _, table = TABLES[kind]
    for i in range(32):
        for j in range(32):
            expected = gp[i, j] if keep(GRADES[i], GRADES[j], GRADES[index[i, j]]) else 0.0
            assert table[i, j] == expected


def test_blade_index_signs_of_permuted_names() -> None:
    assert blade_index("e12") == (BLADE_NAMES.index("e12"), 1.0)
    assert blade_index("e21") == (BLADE_NAMES.index("e12"), -1.0)
    assert blade_index("e312") == (BLADE_NAMES.index("e123"), 1.0)  # two swaps
    assert blade_index("e321") == (BLADE_NAMES.index("e123"), -1.0)
    assert blade_index("") == blade_index("1") == (0, 1.0)
    for bad in ("e0", "e6", "e112", "f12", "e"):
        with pytest.raises(UnknownBladeError):
            blade_index(bad)


def test_grade_mask() -> None:
    mask = grade_mask(0, 5)
    assert mask.sum() == 2 and mask[0] and mask[31]
