"""cgactl.studies.toml_reader.TableReader: typed access that names the file, key and choices."""

from __future__ import annotations

import math

import pytest

from cgactl.studies.errors import StudySpecError
from cgactl.studies.toml_reader import TableReader


def reader(table: dict[str, object]) -> TableReader:
    return TableReader("s.toml", table, "methods[0]", ["k1", "gains", "kind", "flag"])


def test_unknown_key_lists_the_allowed_ones() -> None:
    with pytest.raises(StudySpecError) as err:
        reader({"k3": 1.0})
    assert err.value.file == "s.toml" and err.value.key == "methods[0].k3"
    assert err.value.choices == ["k1", "gains", "kind", "flag"]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_numbers_and_vectors_are_rejected(bad: float) -> None:
    with pytest.raises(StudySpecError, match="finite") as err:
        reader({"k1": bad}).number("k1")
    assert err.value.key == "methods[0].k1"
    with pytest.raises(StudySpecError, match="finite"):
        reader({"gains": [1.0, bad, 1.0]}).vector("gains", (3,))


def test_types_choices_and_positive_gains() -> None:
    assert reader({"k1": 2}).number("k1", positive=True) == 2.0
    assert reader({"gains": [1.9, 1.9, 1.9]}).gain("gains", 1.0, (3, 6)) == (1.9, 1.9, 1.9)
    with pytest.raises(StudySpecError, match="must be a number, got string"):
        reader({"k1": "fast"}).number("k1")
    with pytest.raises(StudySpecError, match="must be > 0"):
        reader({"k1": 0.0}).number("k1", positive=True)
    with pytest.raises(StudySpecError, match="gains must be > 0"):
        reader({"gains": [1.0, -1.0, 1.0]}).gain("gains", 1.0, (3,))
    with pytest.raises(StudySpecError) as err:
        reader({"kind": "magic"}).string("kind", choices=("cga", "qp"))
    assert err.value.choices == ["cga", "qp"]
    with pytest.raises(StudySpecError, match="true or false"):
        reader({"flag": 1}).boolean("flag", False)
