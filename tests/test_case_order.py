"""The pool's case order: every case once, each kernel family's cases in study order, and the
first cases of a run from as many different families as there are."""

from __future__ import annotations

from pathlib import Path

from cgactl.studies import STUDIES_DIR
from cgactl.studies.case_order import PendingCase, compile_family, spread_families
from cgactl.studies.spec import expand_cases, load_study


def _todo() -> list[PendingCase]:
    return [(case, Path("."), None) for file in sorted(STUDIES_DIR.glob("*.toml"))
            for case in expand_cases(load_study(file))]  # fmt: skip


def test_spread_is_a_permutation_keeping_each_family_in_order() -> None:
    todo = _todo()
    spread = spread_families(todo)
    assert sorted(map(id, spread)) == sorted(map(id, todo))
    for family in {compile_family(item[0]) for item in todo}:
        ours = [item for item in spread if compile_family(item[0]) == family]
        theirs = [item for item in todo if compile_family(item[0]) == family]
        assert [id(i) for i in ours] == [id(i) for i in theirs]


def test_the_first_cases_come_from_distinct_families() -> None:
    todo = _todo()
    families = [compile_family(item[0]) for item in spread_families(todo)]
    count = len(set(families))
    assert count >= 5  # the shipped studies: cga, pinocchio, qp over either, task lists or not
    assert len(set(families[:count])) == count
    assert families[0] == compile_family(todo[0][0])
