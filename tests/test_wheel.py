"""The wheel, built from this checkout and installed into a fresh venv outside the repository:
one top-level package (``cgactl``), every source and data file of the five folders inside it,
``import cgactl`` with numpy and numba only, nothing of ours at the top level, and a command
whose extra is missing refused in one line."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = ("baselines", "robots", "studies", "reports")
#: what a build reads: the project file, the readme and the package with its linked folders
BUILD_INPUTS = ("pyproject.toml", "README.md", "cgactl", *FOLDERS)
#: never part of a build: caches and outputs other tests may be writing while the wheel builds
NOT_SOURCES = shutil.ignore_patterns("__pycache__", "*.pyc", "out", "*.egg-info", "build")
HEAVY = ("pinocchio", "casadi", "pandas", "scipy", "matplotlib", "meshcat", "qpsolvers", "dask")

pytestmark = pytest.mark.slow
#: the environment of the fresh venv's processes: nothing of this checkout or its venv
CLEAN_ENV = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The wheel of a copy of the sources: pip builds in the tree it is given, and the checkout's
    caches change under it while the other tests run beside this one."""
    out = tmp_path_factory.mktemp("wheel")
    sources = tmp_path_factory.mktemp("sources")
    for name in BUILD_INPUTS:
        path = ROOT / name
        if path.is_symlink() or path.is_file():
            shutil.copy2(path, sources / name, follow_symlinks=False)
        else:
            shutil.copytree(path, sources / name, symlinks=True, ignore=NOT_SOURCES)
    done = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(out), str(sources)],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    (found,) = out.glob("cgactl-*.whl")
    return found


def _expected_files() -> set[str]:
    """Every file the wheel must hold, by its path inside the wheel."""
    files = {f"cgactl/{p.relative_to(ROOT / 'cgactl')}" for p in (ROOT / "cgactl").rglob("*.py")}
    files = {f for f in files if f.split("/")[1] not in FOLDERS}
    for folder in FOLDERS:
        base = ROOT / folder
        kept = [*base.rglob("*.py"), *base.rglob("py.typed")]
        kept += [*base.glob("*.toml"), *base.glob("urdf/*.urdf")]
        files |= {f"cgactl/{folder}/{p.relative_to(base)}" for p in kept}
    return {f for f in files if "__pycache__" not in f}


def test_the_wheel_holds_one_top_level_package_with_every_file(wheel: Path) -> None:
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        info = next(n for n in names if n.endswith(".dist-info/top_level.txt"))
        assert archive.read(info).decode().split() == ["cgactl"]
        points = archive.read(info.replace("top_level.txt", "entry_points.txt")).decode()
    assert {n.split("/")[0] for n in names} == {"cgactl", info.split("/")[0]}
    missing = sorted(_expected_files() - names)
    assert not missing, missing
    targets = [line.split("=", 1)[1].strip() for line in points.splitlines() if "=" in line]
    assert targets and all(t.startswith("cgactl.") for t in targets), targets


def test_a_fresh_venv_imports_cgactl_with_numpy_and_numba_only(wheel: Path, tmp_path: Path) -> None:
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    done = subprocess.run(
        [str(python), "-m", "pip", "install", "-q", str(wheel)],
        capture_output=True, text=True, timeout=600, env=CLEAN_ENV,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    listed = subprocess.run(
        [str(python), "-m", "pip", "list", "--format=freeze"],
        capture_output=True,
        text=True,
        env=CLEAN_ENV,
    ).stdout
    installed = {line.split("==")[0].lower() for line in listed.split()}
    assert installed - {"pip", "setuptools", "wheel"} == {"cgactl", "numpy", "numba", "llvmlite"}

    def run(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [*args], capture_output=True, text=True, cwd=tmp_path, timeout=300, env=CLEAN_ENV
        )  # outside the repository: nothing of the checkout on sys.path

    code = (
        "import sys, numpy as np, cgactl, cgactl.control, cgactl.ik; "
        "print(cgactl.__file__); "
        "print(sorted(m for m in " + repr(HEAVY) + " if m in sys.modules)); "
        "print(cgactl.down(cgactl.up(np.array([1.0, 2.0, 3.0]))))"
    )
    done = run(str(python), "-c", code)
    assert done.returncode == 0, done.stderr
    path, heavy, point = done.stdout.splitlines()
    assert Path(path).is_relative_to(env_dir) and heavy == "[]" and point == "[1. 2. 3.]"
    for name in FOLDERS:
        done = run(str(python), "-c", f"import {name}")
        assert done.returncode == 1 and f"No module named '{name}'" in done.stderr
    done = run(str(env_dir / "bin" / "cgactl"), "study", "list")
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.endswith("which is not installed: pip install 'cgactl[study]'\n")
    assert len(done.stderr.splitlines()) == 1, done.stderr
