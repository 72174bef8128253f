"""The records of the task types: every shipped class has its kernel record and its study form,
the study form builds the class from a table's values, and the generated dispatch leaves out a
plugin record it cannot call, saying why. (A plugin that runs compiled through its entry point:
``tests/test_plugin_task.py``.)"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import cgactl.control.compiled.task_eval as task_eval
import cgactl.control.tasks as tasks
import cgactl.control.tasks.kernel as kernel_module
import cgactl.generated_dispatch as generated_dispatch
from cgactl.control.compiled.task_form import task_row
from cgactl.control.tasks.kernel import PLUGIN_CODES, TASK_KERNELS, TaskKernel, kernel_of
from cgactl.control.tasks.schema import SHIPPED_KINDS
from cgactl.generated_dispatch import records_by_code
from cgactl.numba_cache import CACHE_DIR, FrozenKeyedLocator
from cgactl.registry import Registry
from cgactl.studies.tasks import TASKS

#: one table's values per shipped type (the study layer fills name, gain, ... and resolves tip)
COMMON = {"name": "t", "gain": 2.0, "weight": 1.5, "priority": 1, "velocity": [0.01, 0.0, 0.0],
          "rate": 3.0}  # fmt: skip
VALUES: dict[str, dict[str, Any]] = {
    "position": {"point": [0.3, 0.1, 0.5]},
    "direction": {"direction": [0.0, 0.0, -1.0]},
    "line": {},
    "pose": {"point": [0.3, 0.1, 0.5], "rotation": np.eye(3)},
    "posture": {"q": [0.1, 0.2, 0.3]},
    "point_on_plane": {"normal": [0.0, 0.0, 2.0], "offset": 0.4},
    "axis_in_plane": {"normal": [0.0, 0.0, 2.0], "offset": 0.4},
    "above_plane": {"normal": [0.0, 0.0, 2.0], "offset": 0.4},
    "point_on_sphere": {"centre": [0.2, 0.0, 0.5], "radius": 0.1},
    "axis_tangent_to_sphere": {"centre": [0.2, 0.0, 0.5], "radius": 0.1},
    "inside_sphere": {"centre": [0.2, 0.0, 0.5], "radius": 0.1},
    "outside_sphere": {"centre": [0.2, 0.0, 0.5], "radius": 0.1},
    "point_on_line": {"point": [0.2, 0.0, 0.5], "direction": [0.0, 3.0, 0.0]},
    "axis_on_line": {"point": [0.2, 0.0, 0.5], "direction": [0.0, 3.0, 0.0]},
    "point_on_circle": {"centre": [0.2, 0.0, 0.5], "normal": [0.0, 0.0, 1.0], "radius": 0.1},
    "axis_through_point": {"point": [0.6, 0.2, 0.1]},
}


def _built(name: str) -> Any:
    return TASKS.get(name).build({**COMMON, **VALUES[name]})


def test_every_shipped_type_has_both_records_and_they_name_each_other() -> None:
    names = sorted(k.name for k in SHIPPED_KINDS)
    assert names == sorted(VALUES) == TASK_KERNELS.names() == TASKS.names()
    for name in names:
        task = _built(name)
        assert task.type == name and TASKS.get(name) is SHIPPED_KINDS[
            [k.name for k in SHIPPED_KINDS].index(name)]  # fmt: skip
        record = kernel_of(task)
        assert isinstance(record, TaskKernel) and record.task_class is type(task)
        assert TASK_KERNELS.get(name) is record and record.code < PLUGIN_CODES
        assert task_eval.dispatched(record) is None
    codes = [TASK_KERNELS.get(n).code for n in names]
    assert len(set(codes)) == len(codes)


def test_the_study_form_builds_the_class_from_the_values() -> None:
    plane = _built("point_on_plane")
    np.testing.assert_allclose(plane.target.normal, [0.0, 0.0, 1.0], atol=1e-15)  # normalised
    assert plane.target.offset == 0.4  # n̂·x = offset, with the normalised normal
    assert (plane.weight, plane.priority) == (1.5, 1)
    np.testing.assert_array_equal(plane.gain, [2.0])
    np.testing.assert_array_equal(plane.target.velocity, [0.01, 0.0, 0.0])
    for name in ("above_plane", "inside_sphere", "outside_sphere"):
        monitor = _built(name)
        assert monitor.kind == tasks.INEQUALITY and monitor.rate == 3.0
    sphere = _built("inside_sphere")
    np.testing.assert_array_equal(sphere.target.centre, [0.2, 0.0, 0.5])
    assert sphere.target.radius == 0.1
    line = _built("point_on_line")
    np.testing.assert_allclose(line.target.direction, [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(line.target.moment, np.cross([0.2, 0.0, 0.5], [0.0, 1.0, 0.0]),
                               atol=1e-15)  # fmt: skip
    assert _built("position").point.tolist() == [0.3, 0.1, 0.5]
    assert _built("posture").q_ref.tolist() == [0.1, 0.2, 0.3]
    circle = _built("point_on_circle")
    assert circle.radius == 0.1 and circle.centre.tolist() == [0.2, 0.0, 0.5]
    reach = {k.name: k.reach for k in SHIPPED_KINDS}
    assert reach["inside_sphere"] == "ball" and reach["outside_sphere"] == ""
    assert reach["point_on_plane"] == "entity" and reach["axis_through_point"] == ""


class _Foreign(tasks.PositionTask):
    type = "foreign_position"


def _typed(name: str) -> type:
    """A plugin-like class (defined outside cgactl) of task type ``name``."""
    return type(name.title(), (_Foreign,), {"type": name, "__module__": "plugin"})


def _fake(*records: tuple[str, Any]) -> Registry[TaskKernel]:
    registry: Registry[TaskKernel] = Registry("task kernel")
    for name, record in records:
        registry.register(name, record)
    return registry


def test_the_dispatch_leaves_out_a_record_it_cannot_call_and_says_why(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    shipped = TASK_KERNELS.get("position")
    fn, pack = shipped.evaluate, shipped.pack
    clash = TaskKernel(_typed("z_clash"), 0.0, fn, pack)
    low = TaskKernel(_typed("b_low"), 7.5, fn, pack)
    shipped_range = TaskKernel(_typed("d_shipped_range"), 42.0, fn, pack)
    misnamed = TaskKernel(_Foreign, 101.0, fn, pack)
    fine = TaskKernel(_Foreign, 102.0, fn, pack)
    registry = _fake(("position", shipped), ("z_clash", clash), ("b_low", low),
                     ("c_misnamed", misnamed), ("d_shipped_range", shipped_range),
                     ("foreign_position", fine))  # fmt: skip
    monkeypatch.setattr(task_eval, "TASK_KERNELS", registry)
    by_code, left_out = records_by_code(task_eval.TASK_KERNELS, PLUGIN_CODES)
    assert sorted(by_code) == [0.0, 102.0]
    assert "is taken by 'position'" in left_out["z_clash"]
    assert "a plugin's type code must be 100 or more" in left_out["d_shipped_range"]
    assert "not a non-negative integer" in left_out["b_low"]
    assert "registered as 'c_misnamed'" in left_out["c_misnamed"]
    source = task_eval._source(by_code)
    assert "position_kernel as kernel_0" in source and "if code == 102.0:" in source


def test_a_record_the_dispatch_does_not_call_runs_in_python_with_the_reason(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    late = TaskKernel(_Foreign, 103.0, TASK_KERNELS.get("position").evaluate, lambda t, r, d: None)
    assert "registered after the compiled dispatch was built" in str(task_eval.dispatched(late))
    monkeypatch.setattr(kernel_module, "TASK_KERNELS", _fake(("foreign_position", late)))
    why = task_row(_Foreign([0.1, 0.2, 0.3], name="f"), 200, 6, False)
    assert isinstance(why, str)
    assert "'f' (_Foreign) has no compiled form: it was registered after" in why


def test_the_dispatch_is_importable_by_name_for_numbas_cache(tmp_path: Path) -> None:
    module = task_eval.DISPATCH.built[0]
    finder = generated_dispatch._FINDER
    assert finder.find_spec("cgactl_task_dispatch_0000", None) is None
    assert finder.find_spec("numpy", None) is None
    spec = finder.find_spec(module.__name__, None)
    assert spec is not None and spec.loader is not None
    assert spec.loader.create_module(spec) is module
    spec.loader.exec_module(module)  # nothing to run: the module is the one in use
    assert task_eval.evaluate_rows is module.evaluate_rows
    assert task_eval.KERNELS is task_eval.DISPATCH.built[1] and task_eval.LEFT_OUT == {}
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        _ = task_eval.nothing


def test_the_cache_directories(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CGACTL_CACHE_DIR", str(tmp_path / "mine"))
    assert task_eval.cache_dir() == tmp_path / "mine"
    blocked = tmp_path / "file"
    blocked.write_text("not a directory")
    monkeypatch.setenv("CGACTL_CACHE_DIR", str(blocked / "sub"))
    monkeypatch.setenv("HOME", str(blocked))  # ~/.cache cannot be made either
    assert task_eval.cache_dir().name.startswith("cgactl-")  # the temporary directory
    foreign = tmp_path / "foreign.py"
    foreign.write_text("def f():\n    return 1\n")
    namespace: dict[str, Any] = {}
    exec(compile(foreign.read_text(), str(foreign), "exec"), namespace)
    assert FrozenKeyedLocator.from_function(namespace["f"], str(foreign)) is None
    ours = FrozenKeyedLocator.from_function(task_eval.cache_dir, task_eval.__file__)
    assert ours is not None
    assert str(ours._cache_path).startswith(str(CACHE_DIR))
    assert FrozenKeyedLocator.from_function(namespace["f"], str(tmp_path / "gone.py")) is None
