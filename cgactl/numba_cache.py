"""Where numba keeps cgactl's compiled kernels (``cache=True``): a directory keyed by the
SHA-256 of the modules whose values the kernels freeze as constants (the row and array layouts,
the basis and product tables).

numba's on-disk cache keys a kernel by its own source file only. A kernel that reads
``task_layout.T_GAIN`` or a product table of another module keeps the value it was compiled
with when that module changes, and would load stale code. So this module files cgactl's kernels
(those of this package and of the folders it links) under one directory per digest of those
modules: a changed layout or table compiles every kernel afresh. A changed kernel that another
module's kernel calls is covered by the callers' stamps (:mod:`cgactl.control.compiled.stack_step`,
:mod:`cgactl.control.compiled.integrate`). A folder whose kernels call each other across its
files (one kernel per file and their shared pieces) is declared with :func:`freeze_folder`: its
kernels are filed under the digest of all its sources as well. The base directory is
``$NUMBA_CACHE_DIR`` when it is set, else ``~/.cache/cgactl/numba``. Other packages' kernels
are left to numba's own locators.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

from numba.core.caching import CacheImpl, UserProvidedCacheLocator

_ROOT = Path(__file__).resolve().parent
#: The sources whose module-level values compiled kernels freeze.
FROZEN_SOURCES = ("basis.py", "kernels.py", "control/compiled/layout.py",
                  "control/compiled/task_layout.py", "control/compiled/task_parts.py")  # fmt: skip
#: The source folders whose kernels are filed here: this package and the folders it links.
OWN_FOLDERS = tuple({_ROOT, *(p.resolve() for p in _ROOT.iterdir() if p.is_symlink())})


def frozen_digest() -> str:
    """SHA-256 of :data:`FROZEN_SOURCES`."""
    h = hashlib.sha256()
    for name in FROZEN_SOURCES:
        h.update((_ROOT / name).read_bytes())
    return h.hexdigest()


#: Folders declared by :func:`freeze_folder`: the folder → the SHA-256 of its ``*.py``.
FOLDER_DIGESTS: dict[Path, str] = {}


def freeze_folder(folder: Path) -> str:
    """File the kernels of ``folder`` under the SHA-256 of all its ``*.py`` as well (numba keys
    a kernel by its own file; kernels there call each other's files). Call it before the
    folder's kernels are decorated (in its package's ``__init__``); returns the digest."""
    folder = Path(folder).resolve()
    h = hashlib.sha256()
    for path in sorted(folder.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    FOLDER_DIGESTS[folder] = h.hexdigest()
    return FOLDER_DIGESTS[folder]


def cache_dir() -> Path:
    """The numba cache directory of this source tree's kernels."""
    base = os.environ.get("NUMBA_CACHE_DIR") or str(Path.home() / ".cache" / "cgactl" / "numba")
    return Path(base) / f"frozen-{frozen_digest()[:16]}"


#: The directory of cgactl's kernels in this process.
CACHE_DIR = cache_dir()


def _own(py_file: str) -> bool:
    path = Path(py_file).resolve()
    return any(path.is_relative_to(folder) for folder in OWN_FOLDERS)


class FrozenKeyedLocator(UserProvidedCacheLocator):
    """numba's locator for cgactl's kernels: under :data:`CACHE_DIR`, by source file."""

    def __init__(self, py_func: Any, py_file: str) -> None:
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        subpath: str = self.get_suitable_cache_subpath(py_file)  # type: ignore[no-untyped-call]
        folder = FOLDER_DIGESTS.get(Path(py_file).resolve().parent)
        self._cache_path = str(CACHE_DIR / (f"{subpath}-{folder[:12]}" if folder else subpath))

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> FrozenKeyedLocator | None:
        if not os.path.exists(py_file) or not _own(py_file):
            return None
        locator = cls(py_func, py_file)
        try:
            locator.ensure_cache_path()  # type: ignore[no-untyped-call]
        except OSError:
            return None
        return locator


if FrozenKeyedLocator not in CacheImpl._locator_classes:
    CacheImpl._locator_classes.insert(0, FrozenKeyedLocator)
