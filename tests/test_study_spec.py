"""Study file validation: every kind of error names the file, the key and the valid choices."""

from __future__ import annotations

from pathlib import Path

import pytest

from cgactl import robots
from cgactl.studies import STUDIES_DIR
from cgactl.studies.errors import StudySpecError
from cgactl.studies.methods import METHODS, QP_SOLVERS
from cgactl.studies.metrics import METRICS
from cgactl.studies.references import REFERENCES
from cgactl.studies.spec import REPLAY_MODES, TOP_KEYS, expand_cases, load_study

BASE = """
name = "s"
conventions = "step k sees ref(t_k); feed-forward inside the law"
robot = "{robot}"
dt = {dt}
duration = 1.0
metrics = ["position_max"]
{top}
[reference]
type = "{ref}"

[[methods]]
name = "cga"
kind = "{kind}"
k1 = {k1}
{method}
"""


def write(tmp_path: Path, **fields: str) -> Path:
    values = {"robot": "paper_arm", "dt": "0.001", "ref": "circle", "kind": "cga", "k1": "1.0",
              "top": "", "method": ""}  # fmt: skip
    values.update(fields)
    path = tmp_path / "study.toml"
    path.write_text(BASE.format(**values))
    return path


def error_of(path: Path) -> StudySpecError:
    with pytest.raises(StudySpecError) as info:
        load_study(path)
    assert info.value.file == str(path)
    assert str(path) in str(info.value)
    return info.value


def test_valid_file_loads_with_defaults(tmp_path: Path) -> None:
    spec = load_study(write(tmp_path))
    assert (spec.robot, spec.dt, spec.duration, spec.integrator) == ("paper_arm", 1e-3, 1.0, "zoh")
    method = spec.methods[0]
    assert (method.kind, method.k1, method.k2, method.combination) == ("cga", 1.0, 2.0, "stacked")
    assert (method.pinv.type, method.pinv.alpha0, method.pinv.h_s) == ("dls", 1e-2, 0.1)
    assert [c.name for c in expand_cases(spec)] == ["cga"]


def test_unknown_robot(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, robot="r2d2"))
    assert err.key == "robot"
    assert err.choices == robots.names()
    assert "'r2d2'" in err.reason


def test_unknown_method_kind(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, kind="magic"))
    assert err.key == "methods[0].kind"
    assert err.choices == METHODS.names() == ["cga", "pinocchio", "qp"]


def test_unknown_top_level_key(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, top='speling = "x"'))
    assert err.key == "speling"
    assert err.choices == list(TOP_KEYS)
    assert err.reason == "unknown key"


def test_unknown_method_key_and_pinv_key(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, method="gain = 3"))
    assert err.key == "methods[0].gain"
    assert "k1" in (err.choices or [])
    err = error_of(write(tmp_path, method="pinv = { type = 'dls', damping = 0.1 }"))
    assert err.key == "methods[0].pinv.damping"
    assert err.choices == ["type", "alpha0", "h_s", "schedule"]


def test_wrong_types(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, dt='"fast"'))
    assert (err.key, err.reason) == ("dt", "must be a number, got string")
    err = error_of(write(tmp_path, k1="[1.0, 2.0]"))
    assert err.key == "methods[0].k1"
    assert "list of 3 numbers" in err.reason
    err = error_of(write(tmp_path, k1="-1.0"))
    assert err.key == "methods[0].k1"
    assert "> 0" in err.reason


def test_unknown_reference_metric_and_pinv_values(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, ref="spiral"))
    assert err.key == "reference.type"
    assert err.choices == REFERENCES.names()
    path = write(tmp_path)
    path.write_text(path.read_text().replace('["position_max"]', '["rms"]'))
    err = error_of(path)
    assert (err.key, err.choices) == ("metrics[0]", METRICS.names())
    err = error_of(write(tmp_path, method="pinv = { type = 'svd' }"))
    assert (err.key, err.choices) == ("methods[0].pinv.type", ["plain", "dls"])


def test_malformed_and_missing_files(tmp_path: Path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text("robot = [unclosed\n")
    err = error_of(path)
    assert err.key is None
    assert "not valid TOML" in err.reason
    missing = tmp_path / "missing.toml"
    err = error_of(missing)
    assert "cannot read the file" in err.reason


def test_sweep_expands_grid_and_one_at_a_time(tmp_path: Path) -> None:
    path = write(tmp_path, top="", method="[sweep]\nk1 = [0.5, 10.0]\nalpha0 = [0.0, 0.1]\n")
    cases = expand_cases(load_study(path))
    assert [c.name for c in cases] == [
        "cga-k1_0.5-alpha0_0", "cga-k1_0.5-alpha0_0.1", "cga-k1_10-alpha0_0",
        "cga-k1_10-alpha0_0.1",
    ]  # fmt: skip
    assert [(c.method.k1, c.method.pinv.alpha0) for c in cases] == [
        (0.5, 0.0), (0.5, 0.1), (10.0, 0.0), (10.0, 0.1)
    ]  # fmt: skip
    assert len({c.fingerprint() for c in cases}) == 4
    path.write_text(path.read_text().replace("[sweep]", '[sweep]\nmode = "one_at_a_time"'))
    cases = expand_cases(load_study(path))
    assert [c.name for c in cases] == ["cga-k1_0.5", "cga-k1_10", "cga-alpha0_0", "cga-alpha0_0.1"]
    err = error_of(write(tmp_path, method='[sweep]\nmethods = ["qp"]\nk1 = [1.0]\n'))
    assert (err.key, err.choices) == ("sweep.methods", ["cga"])


def test_fingerprint_follows_what_changes_the_result(tmp_path: Path) -> None:
    first = expand_cases(load_study(write(tmp_path)))[0].fingerprint()
    assert expand_cases(load_study(write(tmp_path)))[0].fingerprint() == first
    assert expand_cases(load_study(write(tmp_path, k1="2.0")))[0].fingerprint() != first
    retitled = write(tmp_path, top='title = "another title"')
    assert expand_cases(load_study(retitled))[0].fingerprint() == first


def test_every_shipped_study_loads_and_runs_the_three_method_kinds() -> None:
    files = sorted(STUDIES_DIR.glob("*.toml"))
    assert len(files) >= 10
    for file in files:
        spec = load_study(file)
        assert {"cga", "pinocchio", "qp"} <= {m.kind for m in spec.methods}, file
        assert "feed-forward" in spec.conventions, file


def test_each_method_kind_takes_its_own_keys_only(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, method='solver = "daqp"'))  # a qp key on a cga method
    assert err.key == "methods[0].solver" and err.reason == "unknown key"
    assert "solver" not in (err.choices or []) and "k1" in (err.choices or [])
    spec = load_study(write(tmp_path, kind="qp", method='solver = "daqp"'))
    assert spec.methods[0].option("solver") == "daqp"
    assert spec.methods[0].option("regularization") == 1e-6  # the registered default
    err = error_of(write(tmp_path, kind="qp", method='solver = "gurobi"'))
    assert (err.key, err.choices) == ("methods[0].solver", list(QP_SOLVERS))
    err = error_of(write(tmp_path, kind="qp", method="regularization = -1.0"))
    assert err.key == "methods[0].regularization" and "≥ 0" in err.reason


def test_reference_parameters_come_from_the_registry(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, ref="setpoint"))
    assert err.key == "reference.position" and "required" in err.reason
    path = write(tmp_path)
    path.write_text(path.read_text().replace('type = "circle"', 'type = "circle"\nperiod = 2.0'))
    err = error_of(path)
    assert err.key == "reference.period"
    keys = {p.key for p in REFERENCES.get("circle").params}
    assert set(err.choices or []) == {"type", "frame", "check_reach", "reach_margin"} | keys


def test_replay_key_takes_the_replay_modes(tmp_path: Path) -> None:
    assert load_study(write(tmp_path)).replay == "comparison"  # the default
    for text, mode in (('"per-method"', "per-method"), ('"none"', "none"),
                       ('"comparison"', "comparison"), ("true", "comparison"),
                       ("false", "none")):  # fmt: skip
        assert load_study(write(tmp_path, top=f"replay = {text}")).replay == mode, text
    err = error_of(write(tmp_path, top='replay = "all"'))
    assert (err.key, err.choices) == ("replay", list(REPLAY_MODES))
    assert "unknown value 'all'" in err.reason
    assert "per-method" in str(err) and "comparison" in str(err)
    err = error_of(write(tmp_path, top="replay = 3"))
    assert err.key == "replay" and "must be a string" in err.reason
    # what the report draws does not change a case's result
    first = expand_cases(load_study(write(tmp_path)))[0].fingerprint()
    per_method = write(tmp_path, top='replay = "per-method"')
    assert expand_cases(load_study(per_method))[0].fingerprint() == first
