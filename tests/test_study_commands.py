"""``cgactl study list`` and ``cgactl study show``: a folder's studies (one on a URDF with
every joint type, one invalid), the shipped ones, and the resolved study with every default
filled in and where each robot limit came from."""

from __future__ import annotations

import io
import tomllib
from pathlib import Path

import pytest

from cgactl.cli import main as cgactl_main
from cgactl.studies import shipped_study_files
from cgactl.studies.cli import main
from cgactl.studies.spec import expand_cases, load_study
from cgactl.studies.study_commands import show_study
from tests.urdf_fixtures import every_joint_urdf

STUDY = """
name = "every_joint_circle"
title = "Every joint type on a circle"
conventions = "step k sees ref(t_k); the feed-forward enters inside the law (ZOH)"
duration = 0.5
[robot]
urdf = "every.urdf"
[robot.chains.arm]
base = "l0"
tip = "tip"
[reference]
type = "circle"
centre = "tip"
radius = 0.01
[limits.upper]
j_prismatic = 0.25
[[methods]]
name = "cga"
kind = "cga"
[[methods]]
name = "qp"
kind = "qp"
solver = "osqp"
[sweep]
methods = ["cga"]
k1 = [1.0, 2.0]
"""


def _folder(tmp_path: Path, seed: int = 0) -> tuple[Path, list]:  # type: ignore[type-arg]
    text, joints = every_joint_urdf(seed)
    (tmp_path / "every.urdf").write_text(text)
    (tmp_path / "every_joint_circle.toml").write_text(STUDY)
    return tmp_path / "every_joint_circle.toml", joints


def test_list_a_folder_with_a_study_on_every_joint_type(tmp_path, capsys):
    _folder(tmp_path)
    (tmp_path / "broken.toml").write_text(STUDY.replace('kind = "qp"', 'kind = "nope"'))
    assert main(["study", "list", str(tmp_path)]) == 1  # one file is invalid
    out, err = capsys.readouterr()
    lines = out.splitlines()
    assert lines[0].split() == ["study", "robot", "cases", "methods;", "title"]
    row = lines[1].split(maxsplit=3)
    assert row[:3] == ["every_joint_circle", "every", "3"]  # the robot: the URDF's stem
    assert row[3] == "cga (cga), qp (qp); Every joint type on a circle"
    assert lines[2].strip() == "cases: cga-k1_1, cga-k1_2, qp"
    assert lines[3].startswith(f"invalid {tmp_path / 'broken.toml'}: ")
    assert "methods[1].kind" in lines[3] and "'nope'" in lines[3] and "Traceback" not in err
    assert len(lines) == 4


def test_list_the_shipped_studies(capsys):
    assert cgactl_main(["study", "list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [line.split()[0] for line in lines[1:] if not line.startswith(" ")]
    files = shipped_study_files()
    assert names == [load_study(f).name for f in files] and len(files) >= 10
    ur5 = next(line for line in lines if line.startswith("ur5_keep_out "))
    assert ur5.split()[1:3] == ["ur5", "4"] and "qp_pinocchio (qp)" in ur5


def test_list_a_missing_folder_is_a_clean_message(tmp_path, capsys):
    assert main(["study", "list", str(tmp_path / "nowhere")]) == 2
    err = capsys.readouterr().err
    assert "no folder or study file" in err and "Traceback" not in err


def _resolved(target: str) -> str:
    buffer = io.StringIO()
    show_study(target, buffer)
    return buffer.getvalue()


def test_show_fills_every_default_and_names_each_limits_source(tmp_path):
    file, joints = _folder(tmp_path, seed=1)
    text = _resolved(str(file))
    toml_part, rest = text.split("\n# cases")
    data = tomllib.loads(toml_part)
    assert data["dt"] == 0.001 and data["integrator"] == "zoh" and data["chains"] == ["arm"]
    assert 'integrator = "zoh"  # default' in toml_part and "duration = 0.5\n" in toml_part
    assert data["reference"]["omega"] == 2.0 and data["reference"]["plane"] == "yz"
    assert data["methods"][1]["regularization"] == 1e-6  # the qp kind's own default
    assert data["methods"][0]["pinv"] == {"type": "dls", "alpha0": 0.01, "h_s": 0.1,
                                          "schedule": "linear"}  # fmt: skip
    assert rest.startswith(" (3): cga-k1_1, cga-k1_2, qp")
    sources = _sources(rest)
    limits = {j.name: j for j in joints}
    prismatic = limits["j_prismatic"]
    assert sources["j_prismatic"]["upper"] == ("0.25", "every_joint_circle.toml [limits.upper]")
    assert sources["j_prismatic"]["lower"] == (f"{prismatic.lower:g}", "every.urdf (joint limits)")
    assert sources["j_revolute"]["speed"] == (f"{limits['j_revolute'].velocity:g}",
                                               "every.urdf (velocity limit)")  # fmt: skip
    assert sources["j_continuous"]["upper"][0] == "inf"
    assert sources["j_continuous"]["upper"][1].startswith("unbounded")
    assert sources["j_universal:1"]["lower"] == (f"{limits['j_universal'].lower:g}",
                                                  "every.urdf (joint limits)")  # fmt: skip
    assert sources["j_revolute"]["start"][1] == "the nominal configuration"


def _sources(text: str) -> dict[str, dict[str, tuple[str, str]]]:
    """Coordinate → quantity → (value, source) from show's provenance lines."""
    out: dict[str, dict[str, tuple[str, str]]] = {}
    coordinate = ""
    for line in text.splitlines():
        if line.startswith("#   ") and not line.startswith("#     "):
            coordinate = line.split()[1]
            out[coordinate] = {}
        elif line.startswith("#     "):
            label, value, source = line[1:].split(maxsplit=2)
            out[coordinate][label] = (value, source)
    return out


@pytest.mark.parametrize(
    "name", ["paper_arm_circle", "gain_sweep", "ur5_pen_on_plane", "paper_biped_vertical"]
)
def test_show_of_a_shipped_study_resolves_to_itself(tmp_path, name):
    """The resolved study is a study file: shown again, every value is set (no default left)
    and the same; it expands to the same cases."""
    first = _resolved(name)
    file = tmp_path / f"{name}.toml"
    file.write_text(first.split("\n# cases")[0])
    second = _resolved(str(file))
    assert "# default" in first and "# default" not in second
    assert first.replace("  # default", "").splitlines()[1:] == second.splitlines()[1:]
    original, resolved = (
        load_study(next(f for f in shipped_study_files() if f.stem == name)),
        load_study(file),
    )
    assert [c.name for c in expand_cases(original)] == [c.name for c in expand_cases(resolved)]
    assert resolved.methods == original.methods and resolved.dt == original.dt


def test_show_a_bad_name_is_a_clean_message(capsys):
    assert cgactl_main(["study", "show", "no_such_study"]) == 2
    err = capsys.readouterr().err
    assert "not a study file nor a shipped study's name" in err and "paper_arm_circle" in err
