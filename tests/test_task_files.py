"""A shipped task type is found by its files alone: the task package and the twins' folder
import every file they hold (``cgactl.registry.import_files``), so a new type is its task file
and its twin's file, with no list of names to extend beside them."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import cgactl.baselines.twins as twins
import cgactl.control.tasks as tasks
from cgactl.baselines.twins import EUCLIDEAN_TWINS, EuclideanTwin
from cgactl.control.tasks.kernel import TASK_KERNELS
from cgactl.registry import import_files

ROOT = Path(__file__).resolve().parents[1]


def _files(package: object, skip: tuple[str, ...]) -> set[str]:
    folder = Path(package.__file__).parent  # type: ignore[attr-defined]
    return {p.stem for p in folder.glob("*.py") if p.stem != "__init__"} - set(skip)


def test_every_file_of_the_folders_is_a_type_with_its_records() -> None:
    # the folders' file names, read here by glob, against what the packages imported
    assert set(tasks.TASK_FILES) == _files(tasks, tasks.SUPPORT_FILES)
    assert set(twins.TWIN_FILES) == _files(twins, twins.SUPPORT_FILES)
    assert len(tasks.TASK_FILES) == 16 and tasks.TASK_FILES == twins.TWIN_FILES
    for name in tasks.TASK_FILES:
        module = sys.modules[f"cgactl.control.tasks.{name}"]
        assert module.STUDY.name == name  # the study-file type is the file's name
        kernel = TASK_KERNELS.get(name)
        assert kernel is module.KERNEL and sys.modules[kernel.task_class.__module__] is module
        twin = EUCLIDEAN_TWINS.get(name)
        assert isinstance(twin, EuclideanTwin) and twin is sys.modules[
            f"cgactl.baselines.twins.{name}"
        ].TWIN  # fmt: skip


def test_import_files_imports_in_name_order_and_skips() -> None:
    found = import_files("cgactl.baselines.twins", twins.__path__, ("record", "dispatch"))
    assert found == tuple(sorted(_files(twins, ("record", "dispatch"))))
    assert "parts" in found and "record" not in found


@pytest.mark.slow
def test_a_new_file_in_either_folder_is_imported_with_the_package(tmp_path: Path) -> None:
    # a copy of the sources with one new file in each folder: importing the two packages
    # imports both files, and no list of names was edited
    copy = tmp_path / "cgactl"
    shutil.copytree(ROOT / "cgactl", copy, ignore=shutil.ignore_patterns("__pycache__"))
    for folder, name in (("control/tasks", "new_task"), ("baselines/twins", "new_twin")):
        (copy / folder / f"{name}.py").write_text("IMPORTED = True\n")
    script = (
        "import sys, cgactl, cgactl.control.tasks as t, cgactl.baselines.twins as w\n"
        "print(cgactl.__file__)\n"
        "new = sys.modules['cgactl.control.tasks.new_task'], 'new_task' in t.TASK_FILES\n"
        "print(new[0].IMPORTED, new[1])\n"
        "new = sys.modules['cgactl.baselines.twins.new_twin'], 'new_twin' in w.TWIN_FILES\n"
        "print(new[0].IMPORTED, new[1])\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, check=False,
        env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)},
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith(str(copy))  # the copy was imported, not the checkout
    assert lines[1:] == ["True True", "True True"]
