"""Which loop :func:`cgactl.control.simulate` runs: the compiled one when it can, or Python.

``"auto"`` (default): the compiled loop when the controller and the reference have compiled
forms, else the Python loop. ``"python"``: always the Python loop (the readable reference
path). The environment variable ``CGACTL_PATH`` (``auto`` | ``python``) sets the default for a
process and its workers: it is read once, when this module is imported (every public step asks
for the path, and a lookup of an unset variable costs ~1.5 µs); :func:`use_path` overrides it
in a ``with`` block.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager

from cgactl.errors import UnknownNameError

PATHS = ("auto", "python")
ENV = "CGACTL_PATH"
_override: list[str] = []


def _check(path: str) -> str:
    if path not in PATHS:
        raise UnknownNameError("simulation path", str(path), list(PATHS))
    return path


def _from_environment() -> str | UnknownNameError:
    """``$CGACTL_PATH`` (auto when unset or empty), or the error naming a wrong value."""
    try:
        return _check(os.environ.get(ENV, "auto").strip().lower() or "auto")
    except UnknownNameError as exc:
        return exc


_DEFAULT = _from_environment()  # the process's default (module docstring)


def active_path() -> str:
    """The path in force: the innermost :func:`use_path`, else ``$CGACTL_PATH`` as it was when
    cgactl was imported, else auto.

    Raises:
        UnknownNameError: ``$CGACTL_PATH`` is neither ``auto`` nor ``python``.
    """
    if _override:
        return _override[-1]
    if isinstance(_DEFAULT, UnknownNameError):
        raise _DEFAULT
    return _DEFAULT


@contextmanager
def use_path(path: str) -> Iterator[None]:
    """``with use_path("python"): ...`` runs every simulation in the block on that path."""
    _override.append(_check(path))
    try:
        yield
    finally:
        _override.pop()
