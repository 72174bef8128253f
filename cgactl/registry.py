"""Named registries: one source for every list of names, extensible through entry points.

A :class:`Registry` maps names to entries (a builder with its schema and docs, a metric with
its combine rule, a sub-command...). Validators, docs and command lines read the registry, so
a name is listed once. Another installed package adds entries through the registry's
entry-point group (e.g. ``cgactl.methods``): each entry point names an entry object, which is
registered under the entry point's name. Names are known as soon as the registry is read; an
entry point's module is imported only when its entry is first used.

    [project.entry-points."cgactl.methods"]
    my_ik = "my_package.cgactl_plugin:METHOD"
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable, Iterable, Iterator
from importlib.metadata import EntryPoint, entry_points
from typing import Generic, TypeVar

from cgactl.errors import CgaError, InvalidInputError, UnknownNameError

T = TypeVar("T")


class PluginError(CgaError, ImportError):
    """An entry point of a registry group could not be loaded or is of the wrong type.

    Attributes: ``group``, ``name`` of the entry point, ``value`` (its ``module:attr``), ``reason``.
    """

    def __init__(self, group: str, name: str, value: str, reason: str) -> None:
        self.group = group
        self.name = name
        self.value = value
        self.reason = reason
        super().__init__(
            f"entry point {name!r} = {value!r} of group {group!r} failed: {reason}; fix or "
            "uninstall the package that declares it"
        )


class Registry(Generic[T]):
    """Entries by name, with plugins from the entry-point ``group`` (loaded on first read).

    Args:
        kind: what the names are ("method", "reference", ...), used in error messages.
        group: entry-point group of plugins, or None for a closed registry.
        check: optional validation of an entry (raise on a bad one); plugins that fail it
            raise :class:`PluginError`.
    """

    def __init__(
        self, kind: str, group: str | None = None, check: Callable[[T], None] | None = None
    ) -> None:
        self.kind = kind
        self.group = group
        self._check = check
        self._entries: dict[str, T] = {}
        self._pending: dict[str, EntryPoint] = {}
        self._discovered = group is None

    def register(self, name: str, entry: T) -> T:
        """Add ``entry`` under ``name`` (InvalidInputError if the name is taken); returns it."""
        if not isinstance(name, str) or not name:
            raise InvalidInputError(f"a {self.kind} name must be a non-empty string, got {name!r}")
        if name in self._entries or name in self._pending:
            raise InvalidInputError(f"{self.kind} {name!r} is registered twice")
        if self._check is not None:
            self._check(entry)
        self._entries[name] = entry
        return entry

    def _discover(self) -> None:
        group = self.group
        if self._discovered or group is None:
            return
        self._discovered = True
        for point in entry_points(group=group):
            known = self._pending.get(point.name)
            if known is not None and known.value == point.value:
                continue  # the same entry point seen through two metadata copies
            if point.name in self._entries or known is not None:
                raise PluginError(
                    group, point.name, point.value, f"the {self.kind} name is already taken"
                )
            self._pending[point.name] = point

    def _resolve(self, name: str) -> T:
        point = self._pending.pop(name)
        group = self.group or ""
        try:
            entry: T = point.load()
        except Exception as exc:
            raise PluginError(
                group, point.name, point.value, f"{type(exc).__name__}: {exc}"
            ) from exc
        if self._check is not None:
            try:
                self._check(entry)
            except CgaError as exc:
                raise PluginError(group, point.name, point.value, str(exc)) from exc
        self._entries[name] = entry
        return entry

    def get(self, name: str) -> T:
        """The entry called ``name``; :class:`UnknownNameError` lists the valid names."""
        self._discover()
        if name in self._entries:
            return self._entries[name]
        if isinstance(name, str) and name in self._pending:
            return self._resolve(name)
        raise UnknownNameError(self.kind, str(name), self.names())

    def names(self) -> list[str]:
        """Every registered name, sorted (plugins are not imported for this)."""
        self._discover()
        return sorted({*self._entries, *self._pending})

    def items(self) -> list[tuple[str, T]]:
        """``(name, entry)`` pairs, sorted by name (imports every plugin)."""
        return [(name, self.get(name)) for name in self.names()]

    def __contains__(self, name: object) -> bool:
        self._discover()
        return name in self._entries or name in self._pending

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __len__(self) -> int:
        return len(self.names())


def import_files(package: str, path: Iterable[str], skip: Iterable[str] = ()) -> tuple[str, ...]:
    """Import every module of ``package`` (its ``__name__`` and ``__path__``) but those in
    ``skip``, in name order, and return their names: a folder whose files register their own
    records (the shipped task types, their Euclidean twins) finds a new file by itself, with no
    list of names to extend beside it."""
    left_out = frozenset(skip)
    names = sorted(info.name for info in pkgutil.iter_modules(list(path)))
    found = tuple(name for name in names if name not in left_out)
    for name in found:
        importlib.import_module(f"{package}.{name}")
    return found
