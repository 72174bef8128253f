"""A compiled dispatch written from a registry of records: one small generated module that
imports every registered ``njit`` kernel and calls it by its type code.

numba cannot call a function chosen at run time from a table, so a dispatch over kernels that
plugins add is written as source: :class:`GeneratedDispatch` writes it into the cache
directory (``$CGACTL_CACHE_DIR``, else ``~/.cache/cgactl``) under a name that carries the
SHA-256 of its text and of every source its kernels may be compiled from (its ``stamp``), and
imports it. numba's on-disk cache keys a function by its own file, so a changed or added kernel
gives a new name and compiles afresh instead of loading stale code. A meta-path finder builds
the module when numba's cache asks for it by name before first use.

Used by the task kernels of the compiled engine (:mod:`cgactl.control.compiled.task_eval`) and
by the Euclidean twins of the ``pinocchio`` method.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.abc
import importlib.util
import os
import sys
import tempfile
from collections.abc import Callable, Iterable
from importlib.metadata import entry_points
from pathlib import Path
from types import ModuleType
from typing import Any, Generic, Protocol, TypeVar

from cgactl.errors import CgaError
from cgactl.registry import PluginError, Registry


class Record(Protocol):
    """What the dispatch reads of a record: its class (whose ``type`` names it) and its code."""

    @property
    def task_class(self) -> type[Any]: ...

    @property
    def code(self) -> float: ...

    @property
    def type(self) -> str: ...


R = TypeVar("R", bound=Record)


def cache_dir() -> Path:
    """Where generated modules are written: ``$CGACTL_CACHE_DIR``, else ``~/.cache/cgactl``
    (a temporary directory when neither can be written)."""
    for candidate in (os.environ.get("CGACTL_CACHE_DIR"), Path.home() / ".cache" / "cgactl"):
        if not candidate:
            continue
        path = Path(candidate)
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(path, os.W_OK):
            return path
    path = Path(tempfile.gettempdir()) / f"cgactl-{os.getuid() if hasattr(os, 'getuid') else 0}"
    path.mkdir(parents=True, exist_ok=True)
    return path


def records_by_code(
    registry: Registry[R], plugin_codes: float
) -> tuple[dict[float, R], dict[str, str]]:
    """The loadable records of ``registry`` by type code, and the reason of every one that is
    not (a plugin that fails to load, a taken code, a code that is not a non-negative integer,
    a name that is not its class's type, a plugin's code below ``plugin_codes``)."""
    by_code: dict[float, R] = {}
    broken: dict[str, str] = {}
    for name in registry.names():
        try:
            record = registry.get(name)
        except PluginError as exc:
            broken[name] = str(exc)
            continue
        clash = by_code.get(record.code)
        if clash is not None:
            broken[name] = f"type code {record.code} is taken by {clash.type!r}"
        elif name != record.type:
            broken[name] = f"registered as {name!r}, but its class's type is {record.type!r}"
        elif record.code != int(record.code) or record.code < 0.0:
            broken[name] = f"type code {record.code} is not a non-negative integer"
        elif record.task_class.__module__.startswith("cgactl.") != (record.code < plugin_codes):
            broken[name] = f"a plugin's type code must be {plugin_codes:g} or more"
        else:
            by_code[record.code] = record
    return by_code, broken


def sources_stamp(text: str, files: Iterable[Path], group: str) -> str:
    """SHA-256 of ``text``, the ``files`` and every plugin of the entry-point ``group`` (its
    entry and its module's file, found without importing it)."""
    h = hashlib.sha256(text.encode())
    for path in files:
        h.update(path.read_bytes())
    for point in sorted(entry_points(group=group), key=lambda p: p.name):
        h.update(f"{point.name}={point.value}".encode())
        spec = importlib.util.find_spec(point.module) if point.module else None
        origin = spec.origin if spec is not None else None
        if origin and Path(origin).is_file():
            h.update(Path(origin).read_bytes())
    return h.hexdigest()


def _load(name: str, source: str) -> ModuleType:
    if name in sys.modules:
        return sys.modules[name]
    path = cache_dir() / f"{name}.py"
    if not path.exists() or path.read_text() != source:
        part = path.with_suffix(f".{os.getpid()}.part")
        part.write_text(source)
        os.replace(part, path)  # atomic: concurrent workers write the same text
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:  # pragma: no cover - a .py path always has a loader
        raise ImportError(f"cannot load the generated dispatch {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


class GeneratedDispatch(Generic[R]):
    """The dispatch over the records of ``registry``: ``source(by_code)`` writes its text;
    built once per process, on first use."""

    def __init__(
        self, prefix: str, registry: Callable[[], Registry[R]], plugin_codes: float,
        source: Callable[[dict[float, R]], str], stamp: str,
    ) -> None:  # fmt: skip
        self.prefix, self.stamp = prefix, stamp
        self._registry, self._plugin_codes, self._source = registry, plugin_codes, source
        _FINDER.dispatches[prefix] = self

    @functools.cached_property
    def built(self) -> tuple[ModuleType, dict[float, R], dict[str, str]]:
        """The generated module, the records it calls by type code and the ones left out with
        the reason."""
        by_code, left_out = records_by_code(self._registry(), self._plugin_codes)
        source = self._source(by_code)
        digest = hashlib.sha256((self.stamp + source).encode()).hexdigest()
        return _load(f"{self.prefix}{digest[:20]}", source), by_code, left_out

    def dispatched(self, record: R, group: str) -> str | None:
        """None when the dispatch calls ``record``'s kernel, else why not."""
        _, by_code, left_out = self.built
        if by_code.get(record.code) is record:
            return None
        registry = self._registry()
        for name, reason in left_out.items():  # the record itself, under whatever name it came
            try:
                if registry.get(name) is record:
                    return reason
            except CgaError:  # a plugin that fails to load, a name gone
                continue
        why = left_out.get(record.type)  # a plugin of its type that failed to load
        if why:
            return why
        return ("it was registered after the compiled dispatch was built: register it through "
                f"the entry-point group {group!r}")  # fmt: skip


class _ExistingModule(importlib.abc.Loader):
    def __init__(self, module: ModuleType) -> None:
        self.module = module

    def create_module(self, spec: Any) -> ModuleType:
        return self.module

    def exec_module(self, module: ModuleType) -> None:
        return None


class _DispatchFinder(importlib.abc.MetaPathFinder):
    """Builds a dispatch when numba's cache asks for its module by name before first use."""

    def __init__(self) -> None:
        self.dispatches: dict[str, GeneratedDispatch[Any]] = {}

    def find_spec(self, fullname: str, path: Any, target: Any = None) -> Any:
        for prefix, dispatch in self.dispatches.items():
            if fullname.startswith(prefix):
                module = dispatch.built[0]
                if module.__name__ != fullname:
                    return None
                return importlib.util.spec_from_loader(fullname, _ExistingModule(module))
        return None


_FINDER = _DispatchFinder()
sys.meta_path.append(_FINDER)
