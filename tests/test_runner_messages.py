"""Input the run cannot use gives one plain message and a documented exit status, no
traceback: an unusable --out, a bad --case-fn, a missing study file, a full disk."""

from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import Any

import pytest

from cgactl.studies import results as studies_results
from cgactl.studies.cli import EXIT_CASES, EXIT_USAGE, main
from cgactl.studies.errors import OutputDirError
from cgactl.studies.run_lock import prepare_output_dir
from tests.runner_fixtures import CASE_FN, run_cli
from tests.study_fixtures import write_study


def _unusable_out(tmp_path: Path, kind: str) -> Path:
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    if kind == "a file":
        return blocker
    if kind == "under a file":
        return blocker / "out"
    read_only = tmp_path / "read_only"
    read_only.mkdir(mode=0o500)
    return read_only / "out"


@pytest.mark.parametrize(
    ("kind", "reason"),
    [
        ("a file", "it is a file, not a directory"),
        ("under a file", "a part of the path is a file, not a directory"),
        ("read-only", "it is not writable"),
    ],
)
def test_an_unusable_out_is_one_line_and_status_2(tmp_path: Path, kind: str, reason: str) -> None:
    if kind == "read-only" and os.geteuid() == 0:
        pytest.skip("root writes into read-only directories (see the monkeypatched test)")
    study = write_study(tmp_path, duration=0.2)
    out = _unusable_out(tmp_path, kind)
    done = run_cli(str(study), "--out", str(out), "--jobs", "1", "--quiet", "--case-fn", CASE_FN)
    assert done.returncode == EXIT_USAGE == 2
    assert "Traceback" not in done.stderr
    assert done.stderr.strip() == (
        f"cgactl study: cannot use the output directory {str(out)!r}: {reason}"
    )


def test_a_directory_that_refuses_writes_is_reported(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def refuse(self: Path, data: bytes) -> int:
        raise PermissionError(errno.EACCES, "Permission denied", str(self))

    monkeypatch.setattr(Path, "write_bytes", refuse)
    with pytest.raises(OutputDirError, match="it is not writable"):
        prepare_output_dir(tmp_path / "out")


@pytest.mark.parametrize(
    ("spec", "reason"),
    [
        ("nodots", "not of the form module:function"),
        ("no_such_module_x:run", "cannot import 'no_such_module_x'"),
        (
            "cgactl.studies.cases:no_such_function",
            "module 'cgactl.studies.cases' has no 'no_such_function'",
        ),
        ("cgactl.studies.cases:DIVERGED_Q", "'DIVERGED_Q' is a float, not a function"),
    ],
)
def test_a_bad_case_fn_is_one_line_and_status_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], spec: str, reason: str
) -> None:
    study = write_study(tmp_path, duration=0.2)
    out = tmp_path / "out"
    assert main(["run", str(study), "--out", str(out), "--case-fn", spec, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"cgactl study: --case-fn {spec!r}: {reason}")
    assert err.endswith("(expected 'module:function')\n") and err.count("\n") == 1
    assert not (out / "standin").exists()


def test_a_missing_study_file_is_listed_in_the_index_with_status_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    good = write_study(tmp_path, duration=0.2)
    missing = tmp_path / "no_such_study.toml"
    out = tmp_path / "out"
    code = main(["run", str(missing), str(good), "--out", str(out), "--jobs", "1", "--quiet",
                 "--case-fn", CASE_FN])  # fmt: skip
    assert code == EXIT_CASES == 1
    captured = capsys.readouterr()
    reason = f"{missing}: cannot read the file (No such file or directory)"
    assert f"  invalid {missing}: {reason}" in captured.out
    page = (out / "index.html").read_text()
    assert "Study files that did not validate" in page and reason in page
    assert "Traceback" not in captured.err


def test_a_full_disk_with_one_job_is_a_message_and_the_case_is_missing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def full(path: Path, write: Any) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(studies_results, "atomic_write", full)
    study = write_study(tmp_path, duration=0.2)
    out = tmp_path / "out"
    code = main(["run", str(study), "--out", str(out), "--jobs", "1", "--quiet", "--no-report",
                 "--case-fn", CASE_FN])  # fmt: skip
    assert code == EXIT_CASES
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err + captured.out
    assert "0 failed, 3 missing" in captured.out
    assert (
        "  missing standin/cga: its result could not be written: OSError: [Errno 28] No space "
        "left on device"
    ) in captured.out
    monkeypatch.undo()  # space again: the next run computes them
    assert main(["run", str(study), "--out", str(out), "--jobs", "1", "--quiet", "--no-report",
                 "--case-fn", CASE_FN]) == 0  # fmt: skip


@pytest.mark.parametrize(
    ("flags", "named"),
    [(["--workers", "3"], "--workers"), (["--scheduler", "tcp://127.0.0.1:1"], "--scheduler")],
)
def test_dask_flags_without_dask_are_refused_not_ignored(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags: list[str], named: str
) -> None:
    study = write_study(tmp_path, duration=0.2)
    out = tmp_path / "out"
    args = ["run", str(study), "--out", str(out), "--executor", "local", "--quiet", *flags]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err == (
        f"cgactl study: {named} does nothing with --executor local; it is for --executor dask\n"
    )
    assert not out.exists() or not any(out.iterdir())
