"""The Euclidean twins' records (baselines.twins): every shipped task class has one, in its own
file, called by the generated dispatch; the reasons a task has no compiled twin (a subclass, a
plugin's Python-only twin, a plugin that fails to load, a record registered after the dispatch
was built, a packer that refuses); the Python path of a Python-only twin and its errors; and
the registry's refusals. The twins' numbers are checked against the CGA forms and finite
differences in tests/test_control_tasks.py and tests/test_compiled_pinocchio_tasks.py."""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import cgactl.baselines.twins.dispatch as dispatch
import cgactl.baselines.twins.python_path as python_path
from cgactl import robots
from cgactl.baselines.twins import EUCLIDEAN_TWINS, EuclideanTwin, evaluate_twin, twin_of, twin_rows
from cgactl.baselines.twins.position import TWIN as POSITION_TWIN
from cgactl.baselines.twins.record import PLUGIN_CODES
from cgactl.control.tasks import PositionTask, PostureTask, TaskInput, TaskValue, ToolSource
from cgactl.control.tasks.kernel import TASK_KERNELS
from cgactl.errors import InvalidInputError
from cgactl.registry import PluginError, Registry

ENTRY = robots.load("ur5")
PIN = ENTRY.pinocchio_kinematics("arm")
Q0 = np.array(ENTRY.chain("arm").q_nominal, dtype=np.float64)


def test_every_shipped_task_type_has_its_twin_in_its_own_file_and_the_dispatch_calls_it() -> None:
    module, by_code, left_out = dispatch.DISPATCH.built
    assert left_out == {}
    source = Path(module.__file__ or "").read_text()
    shipped = [TASK_KERNELS.get(n).task_class for n in TASK_KERNELS.names()]
    assert len(shipped) == 16
    for cls in shipped:
        twin = EUCLIDEAN_TWINS.get(cls.type)
        assert isinstance(twin, EuclideanTwin) and twin.task_class is cls
        assert twin.code < PLUGIN_CODES and by_code[twin.code] is twin
        assert dispatch.DISPATCH.dispatched(twin, dispatch.GROUP) is None
        assert f"import {twin.evaluate.py_func.__name__} as" in source
        assert importlib.import_module(f"cgactl.baselines.twins.{cls.type}").TWIN is twin


def _fake(**entries: Any) -> Registry[Any]:
    registry: Registry[Any] = Registry("Euclidean task twin")
    for name, entry in entries.items():
        registry.register(name, entry)
    return registry


def _python_twin(task: Any, state: TaskInput) -> TaskValue:
    J = state.kin.J_x
    return TaskValue(state.kin.position - task.point, J, np.zeros(3), J)


def test_the_reasons_a_task_has_no_compiled_twin(monkeypatch: pytest.MonkeyPatch) -> None:
    class Mine(PositionTask):
        """A subclass: no record of its own."""

    assert twin_of(Mine(name="m")) == "task 'm' (Mine) has no compiled twin"
    monkeypatch.setattr(dispatch, "EUCLIDEAN_TWINS", _fake(position=_python_twin))
    why = twin_rows([PositionTask([0.1, 0.2, 0.3], name="p")], 6)
    assert why == "task 'p': the twin of 'position' is a Python function (no compiled kernel)"

    class Broken(Registry[Any]):
        def get(self, name: str) -> Any:
            raise PluginError("cgactl.euclidean_tasks", name, "pkg:TWIN", "no module named pkg")

    broken = Broken("Euclidean task twin")
    broken.register("position", POSITION_TWIN)
    monkeypatch.setattr(dispatch, "EUCLIDEAN_TWINS", broken)
    assert "no module named pkg" in str(twin_of(PositionTask(name="p")))
    late = EuclideanTwin(PositionTask, 0.0, POSITION_TWIN.evaluate, POSITION_TWIN.pack)
    monkeypatch.setattr(dispatch, "EUCLIDEAN_TWINS", _fake(position=late))
    assert "registered after the compiled dispatch was built" in str(twin_of(PositionTask()))
    assert "'cgactl.euclidean_tasks'" in str(twin_of(PositionTask()))


def test_a_packer_that_refuses_is_the_reason_on_both_paths() -> None:
    short = PostureTask(Q0[:5], name="posture")  # five joints for a six-joint chain
    assert twin_rows([short], 6) == "task 'posture': q_ref has 5 joints, the chain 6"
    state = TaskInput(Q0, PIN.kinematics(Q0), None, 0.0, ToolSource(PIN))
    with pytest.raises(InvalidInputError, match="q_ref has 5 joints, the chain 6"):
        evaluate_twin(short, state)


def test_the_python_path_calls_a_python_only_twin_and_needs_a_reference_to_follow(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    state = TaskInput(Q0, PIN.kinematics(Q0), None, 0.0, ToolSource(PIN))
    task = PositionTask([0.1, 0.2, 0.3], name="p")
    want = evaluate_twin(task, state)  # the shipped kernel
    monkeypatch.setattr(python_path, "EUCLIDEAN_TWINS", _fake(position=_python_twin))
    got = evaluate_twin(task, state)  # the plugin's function, as it is
    np.testing.assert_array_equal(got.residual, want.residual)
    monkeypatch.undo()
    with pytest.raises(InvalidInputError, match="task 'follow' follows the reference"):
        evaluate_twin(PositionTask(name="follow"), state)


def test_the_registry_refuses_what_is_not_a_twin() -> None:
    with pytest.raises(InvalidInputError, match="evaluate must be njit"):
        EUCLIDEAN_TWINS.register("x_plain", EuclideanTwin(PositionTask, 100.0, print, print))
    with pytest.raises(InvalidInputError, match="must be an EuclideanTwin or a function"):
        EUCLIDEAN_TWINS.register("x_number", 3)  # type: ignore[arg-type]
    assert "x_plain" not in EUCLIDEAN_TWINS and "x_number" not in EUCLIDEAN_TWINS
