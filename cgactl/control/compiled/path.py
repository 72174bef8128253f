"""Which loop :func:`cgactl.control.simulate` runs: the compiled one when it can, or Python.

``"auto"`` (default): the compiled loop when the controller and the reference have compiled
forms, else the Python loop. ``"python"``: always the Python loop (the readable reference
path). The environment variable ``CGACTL_PATH`` (``auto`` | ``python``) sets the default for a
process and its workers; :func:`use_path` overrides it in a ``with`` block.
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


def active_path() -> str:
    """The path in force: the innermost :func:`use_path`, else ``$CGACTL_PATH``, else auto."""
    if _override:
        return _override[-1]
    value = os.environ.get(ENV)  # read at every call: a step asks, so unset costs one lookup
    if value is None:
        return "auto"
    return _check(value.strip().lower() or "auto")


@contextmanager
def use_path(path: str) -> Iterator[None]:
    """``with use_path("python"): ...`` runs every simulation in the block on that path."""
    _override.append(_check(path))
    try:
        yield
    finally:
        _override.pop()
