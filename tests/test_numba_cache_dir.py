"""cgactl's kernels are cached under a directory keyed by the modules whose values they freeze
(layouts, basis and product tables), so a changed layout cannot load a kernel compiled with the
old one; other packages' kernels keep numba's own cache locations."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import cgactl.numba_cache as nc

PROBE = """
import json, sys
from numba import njit
from cgactl.control.compiled import task_parts
from cgactl.numba_cache import CACHE_DIR
sys.path.insert(0, sys.argv[1])
import foreign
print(json.dumps({"ours": task_parts.blades._cache._cache_path,
                  "foreign": foreign.twice._cache._cache_path, "dir": str(CACHE_DIR)}))
"""


def test_the_cache_directory_changes_with_every_frozen_source(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    for name in nc.FROZEN_SOURCES:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(Path(nc.__file__).parent / name, tmp_path / name)
    monkeypatch.setattr(nc, "_ROOT", tmp_path)
    seen = {nc.frozen_digest()}
    for name in nc.FROZEN_SOURCES:
        path = tmp_path / name
        original = path.read_bytes()
        path.write_bytes(original + b"\n# changed\n")
        seen.add(nc.frozen_digest())
        path.write_bytes(original)
    assert len(seen) == 1 + len(nc.FROZEN_SOURCES)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "base"))
    assert nc.cache_dir() == tmp_path / "base" / f"frozen-{nc.frozen_digest()[:16]}"


def test_cgactl_kernels_are_filed_under_it_and_foreign_ones_are_not(tmp_path: Path) -> None:
    foreign = tmp_path / "foreign.py"
    foreign.write_text(
        textwrap.dedent("""
        from numba import njit

        @njit(cache=True)
        def twice(x):
            return 2 * x
    """)
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    done = subprocess.run([sys.executable, "-c", PROBE, str(tmp_path)], capture_output=True,
                          text=True, env=env, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr
    paths = json.loads(done.stdout)
    assert paths["dir"].startswith(str(tmp_path / "numba" / "frozen-"))
    assert paths["ours"].startswith(paths["dir"] + os.sep)
    assert not paths["foreign"].startswith(paths["dir"])  # numba's own locator


def test_a_frozen_folder_files_its_kernels_under_the_digest_of_its_sources(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import cgactl.baselines.twins.parts as parts

    folder = Path(parts.__file__).resolve().parent
    assert folder in nc.FOLDER_DIGESTS  # the twins' package declares itself
    digest = nc.FOLDER_DIGESTS[folder]
    assert parts.cross._cache._cache_path.endswith(f"-{digest[:12]}")
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "b.py").write_text("y = 2\n")
    monkeypatch.setattr(nc, "FOLDER_DIGESTS", {})
    first = nc.freeze_folder(tmp_path)
    (tmp_path / "b.py").write_text("y = 3\n")  # a sibling changes: a new directory
    assert nc.freeze_folder(tmp_path) != first
    assert {tmp_path.resolve(): nc.freeze_folder(tmp_path)} == nc.FOLDER_DIGESTS
