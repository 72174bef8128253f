"""The generated dispatch (cgactl.generated_dispatch): the module is written once into the
cache directory under the digest of its text and stamp, loaded by name, and built only on
first use; the records it leaves out carry their reason; the stamp changes with every source
and every plugin of the group."""

from __future__ import annotations

from dataclasses import dataclass
from importlib.metadata import EntryPoint
from pathlib import Path
from typing import Any

import pytest

import cgactl.generated_dispatch as gd
from cgactl.registry import PluginError, Registry


class _Task:
    type = "toy"


class _Other:
    type = "other"


@dataclass(frozen=True)
class _Record:
    task_class: type[Any]
    code: float

    @property
    def type(self) -> str:
        return str(self.task_class.type)


def _registry(*records: tuple[str, Any]) -> Registry[Any]:
    registry: Registry[Any] = Registry("toy record")
    for name, record in records:
        registry.register(name, record)
    return registry


def _source(by_code: dict[float, Any]) -> str:
    return f"CODES = {sorted(by_code)!r}\n"


def test_the_module_is_written_once_and_built_on_first_use(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("CGACTL_CACHE_DIR", str(tmp_path))
    calls: list[int] = []

    def registry() -> Registry[Any]:
        calls.append(1)
        return _registry(("toy", _Record(_Task, 100.0)))

    toy = gd.GeneratedDispatch(f"toy_dispatch_{tmp_path.name}_", registry, 100.0, _source, "s1")
    assert calls == []  # nothing is built before first use
    module, _, left_out = toy.built
    assert module.CODES == [100.0] and left_out == {} and calls == [1]
    written = list(tmp_path.glob("toy_dispatch_*.py"))
    assert len(written) == 1 and written[0].read_text() == "CODES = [100.0]\n"
    assert toy.built[0] is module and calls == [1]
    again = gd.GeneratedDispatch(f"toy_dispatch_{tmp_path.name}_", registry, 100.0, _source, "s1")
    assert again.built[0] is module  # the same text and stamp: the module already loaded
    spec = gd._FINDER.find_spec(module.__name__, None)
    assert spec is not None and spec.loader.create_module(spec) is module


def test_left_out_records_carry_their_reason() -> None:
    class Broken(Registry[Any]):
        def get(self, name: str) -> Any:
            if name == "other":
                raise PluginError("toy.group", name, "pkg:RECORD", "no module named pkg")
            return super().get(name)

    registry = Broken("toy record")
    registry.register("toy", _Record(_Task, 100.0))
    registry.register("other", _Record(_Other, 101.0))
    misnamed = _Record(_Other, 102.0)
    registry.register("misnamed", misnamed)
    by_code, left_out = gd.records_by_code(registry, 100.0)
    assert list(by_code) == [100.0] and "no module named pkg" in left_out["other"]
    toy = gd.GeneratedDispatch("toy_reason_dispatch_", lambda: registry, 100.0, _source, "s2")
    assert "no module named pkg" in str(toy.dispatched(_Record(_Other, 101.0), "toy.group"))
    assert "registered as 'misnamed'" in str(toy.dispatched(misnamed, "toy.group"))


def test_the_stamp_changes_with_every_source_and_plugin(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    source = tmp_path / "kernel.py"
    source.write_text("x = 1\n")
    plugin = tmp_path / "toy_plugin.py"
    plugin.write_text("RECORD = None\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    first = gd.sources_stamp("template", [source], "toy.group")
    source.write_text("x = 2\n")
    second = gd.sources_stamp("template", [source], "toy.group")
    point = EntryPoint(name="toy", value="toy_plugin:RECORD", group="toy.group")
    monkeypatch.setattr(gd, "entry_points", lambda group: [point] if group == "toy.group" else [])
    third = gd.sources_stamp("template", [source], "toy.group")
    plugin.write_text("RECORD = 1\n")  # the plugin's file, read without importing it
    fourth = gd.sources_stamp("template", [source], "toy.group")
    assert len({first, second, third, fourth}) == 4
