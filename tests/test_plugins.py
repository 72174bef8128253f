"""Extension points: another installed package adds a method kind, a reference type, a metric
and a ``cgactl`` sub-command through entry points, and a study runs with them.

The "installed package" is a distribution on ``PYTHONPATH`` (a module plus its
``*.dist-info`` with ``entry_points.txt``), which ``importlib.metadata`` finds exactly as it
finds a pip-installed one; every run is a fresh ``python`` process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

PLUGIN = '''
"""A third-party extension of cgactl (test fixture)."""
import numpy as np

from cgactl.control import DampedPinv, ReferenceSample, TaskLaw, TrackingController
from cgactl.studies.methods import MethodKind, Option
from cgactl.studies.metrics import MetricEntry
from cgactl.studies.references import Param, ReferenceKind


def _build(method, ctx):
    """The stacked law with damping on at every step (alpha0 from the study)."""
    law = TaskLaw(k1=method.k1, k2=method.k2,
                  pinv=DampedPinv(method.option("alpha0"), h_s=1e9), error_path="cga")
    return TrackingController(ctx.entry.cga_chain(ctx.chain), law, name=method.name)


METHOD = MethodKind("always_damped", "the stacked law, damped at every step", _build,
                    options=(Option("alpha0", "number", 0.05, "damping [m^2]", minimum=0.0),))


class FigureEight:
    def __init__(self, centre, size, omega):
        self.centre, self.size, self.omega = np.asarray(centre), float(size), float(omega)

    def sample(self, t):
        w, a = self.omega, self.size
        pos = self.centre + a * np.array([0.0, np.sin(w * t), np.sin(2 * w * t) / 2])
        vel = a * w * np.array([0.0, np.cos(w * t), np.cos(2 * w * t)])
        return ReferenceSample(t, pos, vel, np.array([0.0, 0.0, -1.0]), np.zeros(3))


REFERENCE = ReferenceKind(
    "figure_eight", "a figure eight in the y-z plane",
    (Param("centre", "vector", (0.7, 0.0, 0.9), "centre [m]", tip=True),
     Param("size", "number", 0.05, "half width [m]"),
     Param("omega", "number", 1.0, "rate [rad/s]")),
    lambda v: FigureEight(v["centre"], v["size"], v["omega"]))

METRIC = MetricEntry("final_speed", "rad/s", "|q_dot| at the last step",
                     compute=lambda run: float(np.linalg.norm(run.qdot[-1])))


def hello(argv):
    """Say hello (a plugin sub-command)."""
    print("hello from the plugin", *argv)
    return 0
'''

ENTRY_POINTS = """
[cgactl.methods]
always_damped = cgactl_test_plugin:METHOD

[cgactl.references]
figure_eight = cgactl_test_plugin:REFERENCE

[cgactl.metrics]
final_speed = cgactl_test_plugin:METRIC

[cgactl.commands]
hello = cgactl_test_plugin:hello
"""

STUDY = """
name = "plugged"
conventions = "step k sees the reference at t_k; the feed-forward enters inside the law"
robot = "paper_arm"
dt = 0.01
duration = 1.0
store_every = 1
replay = false
metrics = ["position_max", "final_speed"]

[reference]
type = "figure_eight"
centre = "tip"
size = 0.05

[[methods]]
name = "damped"
kind = "always_damped"
alpha0 = 0.02

[[methods]]
name = "cga"
kind = "cga"
"""


@pytest.fixture(scope="module")
def plugin_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("site")
    (root / "cgactl_test_plugin.py").write_text(textwrap.dedent(PLUGIN))
    info = root / "cgactl_test_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: cgactl-test-plugin\nVersion: 0.1\n"
    )
    (info / "entry_points.txt").write_text(ENTRY_POINTS)
    return root


def _run(args: list[str], plugin: Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(plugin), os.getcwd()])}
    return subprocess.run(
        [sys.executable, "-m", "cgactl.cli", *args],
        capture_output=True, text=True, timeout=300, env=env, cwd=cwd,
    )  # fmt: skip


def test_a_plugin_sub_command_is_listed_and_runs(plugin_path: Path, tmp_path: Path) -> None:
    listed = _run([], plugin_path, tmp_path)
    assert listed.returncode == 0 and "hello" in listed.stdout
    assert "Say hello" in listed.stdout or "A third-party extension" in listed.stdout
    done = _run(["hello", "world"], plugin_path, tmp_path)
    assert (done.returncode, done.stdout.strip()) == (0, "hello from the plugin world")


@pytest.mark.slow
def test_a_study_runs_with_a_plugin_method_reference_and_metric(
    plugin_path: Path, tmp_path: Path
) -> None:
    study = tmp_path / "plugged.toml"
    study.write_text(STUDY)
    out = tmp_path / "out"
    done = _run(["study", "run", str(study), "--out", str(out), "--jobs", "1", "--quiet"],
                plugin_path, tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    cases = out / "plugged" / "cases"
    for name in ("damped", "cga"):
        record = json.loads((cases / f"{name}.json").read_text())
        assert record["status"] == "ok", record["reason"]
        arrays = np.load(cases / f"{name}.npz")
        # the plugin metric, recomputed from the stored (every-step) q̇
        speed = float(np.linalg.norm(arrays["arm.qdot"][-1]))
        assert record["metrics"]["final_speed"] == pytest.approx(speed, rel=1e-12, abs=1e-15)
        # the plugin reference, in closed form at the stored times, about the start tip
        t, ref = arrays["t"], arrays["arm.ref_position"]
        centre = ref[0] - np.array([0.0, 0.0, 0.0])
        expected = centre + 0.05 * np.stack([0 * t, np.sin(t), np.sin(2 * t) / 2], axis=1)
        np.testing.assert_allclose(ref, expected, atol=1e-12)
    damped = np.load(cases / "damped.npz")["arm.q"]
    plain = np.load(cases / "cga.npz")["arm.q"]
    assert np.abs(damped - plain).max() > 1e-6  # the plugin's damping changed the motion
    assert np.load(cases / "damped.npz")["arm.alpha"].min() > 0.0  # damped at every step


def test_a_broken_plugin_is_named_in_a_clean_error(plugin_path: Path, tmp_path: Path) -> None:
    broken = tmp_path / "broken"
    broken.mkdir()
    info = broken / "cgactl_broken-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: cgactl-broken\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[cgactl.commands]\nboom = no_such_module:main\n")
    done = _run(["boom"], broken, tmp_path)
    assert done.returncode == 2
    assert "no_such_module" in done.stderr and "Traceback" not in done.stderr
    assert _run(["demo"], broken, tmp_path).returncode == 0  # the others still work
