"""A numba kernel's compiled entry point for one signature, cached the way numba caches a
call's compile.

``dispatcher.compile(signature)`` looks the signature up in numba's on-disk cache exactly as it
is given: a string, or types with a return type, is another cache key than the argument-type
tuple under which a call from compiled code (or from Python) saves the same kernel. A kernel
that is both called from another kernel and compiled here would then be compiled again by a
process that loads its caller from the cache. :func:`entry_point` always passes the argument
types, so every path shares one cache entry.
"""

from __future__ import annotations

from typing import Any

from numba.core import sigutils


def entry_point(dispatcher: Any, signature: str) -> Any:
    """``dispatcher`` compiled (or loaded from numba's cache) for the argument types of
    ``signature`` (numba's signature syntax; a return type in it is ignored), called without
    numba's type dispatch."""
    args, _ = sigutils.normalize_signature(signature)  # type: ignore[no-untyped-call]
    return dispatcher.compile(tuple(args))
