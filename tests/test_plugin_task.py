"""A plugin's task type, installed through entry points: with a kernel (group
``cgactl.task_kernels``) its step runs compiled, without one it runs on the Python path and the
run and the study case record why; the study file names both types (group ``cgactl.tasks``);
its Euclidean twin (group ``cgactl.euclidean_tasks``) runs the ``pinocchio`` provider's step
compiled, and on the Python path the same kernel.

The plugin is a distribution on ``PYTHONPATH`` (a module plus its ``*.dist-info``), found by
``importlib.metadata`` as a pip-installed one; every check runs in a fresh ``python``. The
references are closed form and Pinocchio: the height residual decays as e₀·exp(−k t) (one
task of full row rank on the first level), and Pinocchio's forward kinematics gives the
stored residual at the last step."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

#: each run compiles the steps afresh for the plugin's dispatch (minutes): not in test-fast; one
#: pytest-xdist worker runs both tests, so the second finds the first one's numba cache
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("plugin_task")]

PLUGIN = '''
"""A third-party task type for cgactl (test fixture): the tool point at a height."""
import numpy as np
from numba import njit

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.task_layout as tl
import cgactl.control.compiled.task_parts as tp
from cgactl.control.tasks import TaskBase, TaskValue
from cgactl.control.tasks.kernel import TaskKernel
from cgactl.studies.tasks import TaskKind, TaskParam
from cgactl.baselines.twins import EuclideanTwin
from cgactl.baselines.twins.record import W_A


class TipHeight(TaskBase):
    """The tool point at height h [m]: residual z' - h, Jacobian the third row of J_x."""

    type = "tip_height"
    dim = 1
    independent_rows = 1

    def __init__(self, height, *, name=None, gain=1.0, weight=1.0, priority=0):
        super().__init__(name=name, gain=gain, weight=weight, priority=priority)
        self.height = float(height)

    def evaluate(self, state):
        J = state.kin.J_x[2:3]
        return TaskValue(np.array([state.kin.position[2] - self.height]), J, np.zeros(1), J)


@njit(cache=True)
def tip_height_kernel(row, q, t, ref, kin, work, out):
    pl, Jxw = kin[tp.KIN_PL], kin[tp.KIN_JXW]
    res, jac, ff, ind = out[tp.OUT_RES], out[tp.OUT_JAC], out[tp.OUT_FF], out[tp.OUT_IND]
    res[0] = pl[2] - row[tl.T_POINT]
    ff[0] = 0.0
    for j in range(q.shape[0]):
        jac[0, j] = Jxw[2, j]
        ind[0, j] = Jxw[2, j]
    return lay.OK


def pack(task, row, dof):
    row[tl.T_POINT] = task.height


KERNEL = TaskKernel(TipHeight, 100.0, tip_height_kernel, pack, same_rows=True)


@njit(cache=True, error_model="numpy")
def tip_height_twin(row, q, t, ref, kin, res, jac, ff, ind, bas):
    dof = q.shape[0]
    res[0] = kin[18] - row[W_A]  # kin: pose 16 | x 3 | line 6 | [J_x; J_w] (6, dof) | J_L
    ff[0] = 0.0
    for j in range(dof):
        jac[0, j] = kin[25 + 2 * dof + j]
        ind[0, j] = jac[0, j]


def pack_twin(task, row, dof):
    row[W_A] = task.height


TWIN = EuclideanTwin(TipHeight, 100.0, tip_height_twin, pack_twin)


class TipHeightPython(TipHeight):
    """The same task, registered without a kernel."""

    type = "tip_height_python"
    no_kernel = "its residual is written in Python only"


def _kind(cls):
    return TaskKind(
        cls.type, "the tool point's height [length]",
        (TaskParam("height", "number", None, "height [length]"),),
        lambda v: cls(v["height"], name=v["name"], gain=v["gain"], weight=v["weight"],
                      priority=v["priority"]),
    )


STUDY_TASK = _kind(TipHeight)
STUDY_TASK_PYTHON = _kind(TipHeightPython)
'''

ENTRY_POINTS = """
[cgactl.task_kernels]
tip_height = cgactl_task_plugin:KERNEL

[cgactl.euclidean_tasks]
tip_height = cgactl_task_plugin:TWIN

[cgactl.tasks]
tip_height = cgactl_task_plugin:STUDY_TASK
tip_height_python = cgactl_task_plugin:STUDY_TASK_PYTHON
"""

RUN = """
import json, sys
import numpy as np
from cgactl import robots
from cgactl.control import SetPoint, simulate, use_path
from cgactl.control.tasks import PostureTask, TaskController, TaskStack
import cgactl_task_plugin as plugin

entry = robots.load("ur5")
chain = entry.cga_chain("arm")
q0 = np.array(entry.chain("arm").q_nominal) + 0.1
kin = chain.kinematics(q0)
out = {"z0": float(kin.position[2])}
for cls in (plugin.TipHeight, plugin.TipHeightPython):
    task = cls(kin.position[2] - 0.05, name="height", gain=2.0)
    stack = TaskStack([task, PostureTask(q0, gain=0.5, priority=1)])
    run = simulate(TaskController(chain, stack), SetPoint(kin.position, kin.direction), q0,
                   dt=0.01, duration=1.0, integrator="rk4")
    out[cls.type] = {"path": run.path, "reason": run.path_reason, "t": run.t.tolist(),
                     "q": run.q.tolist(), "residual": run.residuals["height"][:, 0].tolist()}
pin = entry.pinocchio_kinematics("arm")
task = plugin.TipHeight(kin.position[2] - 0.05, name="height", gain=2.0)
for path in ("auto", "python"):
    stack = TaskStack([task, PostureTask(q0, gain=0.5, priority=1)])
    with use_path(path):
        run = simulate(TaskController(pin, stack), SetPoint(kin.position, kin.direction), q0,
                       dt=0.01, duration=1.0, integrator="rk4")
    out["pinocchio_" + path] = {"path": run.path, "reason": run.path_reason, "q": run.q.tolist()}
json.dump(out, sys.stdout)
"""

STUDY = """
name = "plugged_{kind}"
conventions = "step k sees the reference at t_k; the feed-forward enters inside the law"
robot = "ur5"
dt = 0.01
duration = 0.5
store_every = 1
replay = false
metrics = ["residual_max_ss"]
transient = 0.2

[reference]
type = "setpoint"
position = "tip"

[[tasks]]
name = "height"
type = "{type}"
height = 0.4
gain = 2.0

[[tasks]]
name = "posture"
type = "posture"
q = "nominal"
gain = 0.5
priority = 1

[[methods]]
name = "cga"
kind = "cga"
tasks = ["height", "posture"]
"""


@pytest.fixture(scope="module")
def plugin_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("site")
    (root / "cgactl_task_plugin.py").write_text(textwrap.dedent(PLUGIN))
    info = root / "cgactl_task_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: cgactl-task-plugin\nVersion: 0.1\n"
    )
    (info / "entry_points.txt").write_text(ENTRY_POINTS)
    return root


def _python(args: list[str], plugin: Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(plugin), os.getcwd()]),
           "CGACTL_CACHE_DIR": str(plugin / "cache")}  # fmt: skip
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=600,
                          env=env, cwd=cwd)  # fmt: skip


def test_a_plugin_task_with_a_kernel_runs_compiled_and_one_without_in_python(
    plugin_path: Path, tmp_path: Path
) -> None:
    done = _python(["-c", RUN], plugin_path, tmp_path)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    fast, slow = out["tip_height"], out["tip_height_python"]
    assert (fast["path"], fast["reason"]) == ("compiled", "")
    assert slow["path"] == "python"
    assert "'height' (TipHeightPython) has no compiled form" in slow["reason"]
    assert "its residual is written in Python only" in slow["reason"]
    # closed form: one full-row-rank task on the first level decays as e0 exp(-k t)
    t, e = np.array(fast["t"]), np.array(fast["residual"])
    assert e[0] == pytest.approx(0.05, abs=1e-12)
    np.testing.assert_allclose(e, 0.05 * np.exp(-2.0 * t), rtol=0, atol=1e-9)
    # the kernel and the Python evaluate are two implementations of the same task
    np.testing.assert_allclose(np.array(fast["q"]), np.array(slow["q"]), rtol=0, atol=1e-12)
    # Pinocchio's forward kinematics gives the stored residual at the last step
    from cgactl import robots

    entry = robots.load("ur5")
    model = entry.pinocchio_kinematics("arm")
    q_end = np.array(fast["q"])[-1]
    z_end = float(model.kinematics(q_end).position[2])
    height = out["z0"] - 0.05
    assert z_end - height == pytest.approx(e[-1], abs=1e-12)
    # the generated dispatches call the plugin's kernel and twin, in the cache directory given
    generated = [p.read_text() for p in (plugin_path / "cache").glob("*.py")]
    assert any("tip_height_kernel" in text for text in generated)
    assert any("tip_height_twin" in text for text in generated)
    # the twin on Pinocchio: compiled step, and the same kernel on the Python path
    twin, python = out["pinocchio_auto"], out["pinocchio_python"]
    assert (twin["path"], twin["reason"]) == ("compiled-step", "")
    assert python["path"] == "python"
    np.testing.assert_allclose(np.array(twin["q"]), np.array(python["q"]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.array(twin["q"]), np.array(fast["q"]), rtol=0, atol=1e-12)


def test_a_study_case_records_why_a_plugin_task_ran_in_python(
    plugin_path: Path, tmp_path: Path
) -> None:
    files = []
    for kind, type_ in (("compiled", "tip_height"), ("python", "tip_height_python")):
        files.append(tmp_path / f"plugged_{kind}.toml")
        files[-1].write_text(STUDY.format(kind=kind, type=type_))
    out = tmp_path / "out"
    done = _python(["-m", "cgactl.cli", "study", "run", *map(str, files), "--out", str(out),
                    "--jobs", "1", "--quiet"], plugin_path, tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    compiled = json.loads((out / "plugged_compiled" / "cases" / "cga.json").read_text())
    python = json.loads((out / "plugged_python" / "cases" / "cga.json").read_text())
    assert compiled["status"] == python["status"] == "ok"
    assert (compiled["info"]["path"], compiled["info"]["path_reason"]) == (["compiled"], [])
    assert python["info"]["path"] == ["python"]
    reasons = python["info"]["path_reason"]
    assert any("its residual is written in Python only" in r for r in reasons)
    a = np.load(out / "plugged_compiled" / "cases" / "cga.npz")
    b = np.load(out / "plugged_python" / "cases" / "cga.npz")
    np.testing.assert_allclose(a["arm.q"], b["arm.q"], rtol=0, atol=1e-12)
