"""A case on disk that does not verify (arrays truncated, garbage, swapped; a record that is not
a case record) is recomputed on the next run, which says so, and the report builds."""

from __future__ import annotations

import json
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from cgactl.studies.cli import main
from cgactl.studies.results import CaseResult, arrays_digest, inspect_case, read_case, write_case
from cgactl.studies.spec import expand_cases, load_study
from tests.runner_fixtures import CASE_FN
from tests.study_fixtures import standin_arrays, write_study


def _truncate(cases: Path) -> None:
    npz = cases / "cga.npz"
    npz.write_bytes(npz.read_bytes()[: npz.stat().st_size // 2])


def _garbage(cases: Path) -> None:
    (cases / "cga.npz").write_bytes(b"PK\x03\x04 not really a zip file" * 20)


def _swapped(cases: Path) -> None:  # a valid .npz, but another case's arrays
    (cases / "cga.npz").write_bytes((cases / "qp.npz").read_bytes())


def _list_record(cases: Path) -> None:
    (cases / "cga.json").write_text("[]")


def _keys_missing(cases: Path) -> None:
    (cases / "cga.json").write_text(json.dumps({"name": "cga"}))


DAMAGE = [_truncate, _garbage, _swapped, _list_record, _keys_missing]


def _run(study: Path, out: Path, *extra: str) -> int:
    return main(["run", str(study), "--out", str(out), "--jobs", "1", "--quiet",
                 "--case-fn", CASE_FN, *extra])  # fmt: skip


def test_the_record_holds_the_sha256_of_the_arrays(tmp_path: Path) -> None:
    study = write_study(tmp_path, duration=0.2)
    assert _run(study, tmp_path / "out", "--no-report") == 0
    for case in expand_cases(load_study(study)):
        record = read_case(tmp_path / "out" / "standin" / "cases", case.name)
        assert record is not None
        assert record.digest == arrays_digest(standin_arrays(case))
        assert len(record.digest) == 64


@pytest.mark.parametrize("damage", DAMAGE, ids=[d.__name__.strip("_") for d in DAMAGE])
def test_a_damaged_case_is_recomputed_and_the_report_builds(
    tmp_path: Path, damage: Callable[[Path], None], capsys: pytest.CaptureFixture[str]
) -> None:
    study = write_study(tmp_path, duration=0.2)
    out = tmp_path / "out"
    cases = out / "standin" / "cases"
    assert _run(study, out, "--no-report") == 0
    damage(cases)
    record, problem = inspect_case(cases, "cga")
    assert record is None and problem
    capsys.readouterr()
    assert _run(study, out) == 0  # recomputed, then the report is built from it
    captured = capsys.readouterr()
    assert f"recomputing standin/cga: {problem}" in captured.err
    assert "1 cases computed, 2 reused" in captured.out
    assert (out / "index.html").exists()
    case = next(c for c in expand_cases(load_study(study)) if c.name == "cga")
    fresh = read_case(cases, "cga")
    assert fresh is not None and fresh.status == "ok"
    for key, value in standin_arrays(case).items():
        np.testing.assert_array_equal(fresh.arrays()[key], value)


def test_a_record_without_checksum_is_verified_by_loading_and_gets_one(tmp_path: Path) -> None:
    study = write_study(tmp_path, duration=0.2)
    out = tmp_path / "out"
    cases = out / "standin" / "cases"
    assert _run(study, out, "--no-report") == 0
    record = json.loads((cases / "cga.json").read_text())
    digest = record.pop("arrays_sha256")
    (cases / "cga.json").write_text(json.dumps(record))  # as an older version wrote it
    (cases / "qp.json").write_text(json.dumps({**record, "name": "qp"}))
    _truncate_qp = (cases / "qp.npz").read_bytes()
    (cases / "qp.npz").write_bytes(_truncate_qp[: len(_truncate_qp) // 2])
    assert _run(study, out, "--no-report") == 0
    log = (out / "standin" / "run.log").read_text().splitlines()
    assert [line.split()[1] for line in log if line.startswith("computed")][3:] == ["qp"]
    assert json.loads((cases / "cga.json").read_text())["arrays_sha256"] == digest


def _arrays() -> dict[str, np.ndarray]:
    t = np.arange(0.0, 2.0, 0.01)
    return {
        "t": t,
        "arm.position": np.stack([np.cos(t), np.sin(t), t**2 / 3.0], axis=1),
        "arm.q": np.sin(np.outer(t, np.arange(1.0, 8.0)) + 1.0 / 3.0),
        "flag": (t > 1.0).astype(np.int8),
    }


def test_a_case_is_written_compressed_and_reads_back_bit_identical(tmp_path: Path) -> None:
    arrays = _arrays()
    write_case(tmp_path, "c", "fp", 0.1, CaseResult(arrays=arrays, metrics={"m": 1.0}))
    with zipfile.ZipFile(tmp_path / "c.npz") as archive:
        assert {m.compress_type for m in archive.infolist()} == {zipfile.ZIP_DEFLATED}
    record, problem = inspect_case(tmp_path, "c")
    assert problem is None and record is not None
    assert record.digest == arrays_digest(arrays)
    back = record.arrays()
    assert sorted(back) == sorted(arrays)
    for key, value in arrays.items():
        assert back[key].dtype == value.dtype and back[key].tobytes() == value.tobytes()


def test_an_uncompressed_case_of_an_older_version_still_verifies(tmp_path: Path) -> None:
    arrays = _arrays()
    write_case(tmp_path, "c", "fp", 0.1, CaseResult(arrays=arrays, metrics={}))
    np.savez(tmp_path / "c.npz", **arrays)  # type: ignore[arg-type]  # as an older version: stored
    with zipfile.ZipFile(tmp_path / "c.npz") as archive:
        assert {m.compress_type for m in archive.infolist()} == {zipfile.ZIP_STORED}
    record, problem = inspect_case(tmp_path, "c")
    assert problem is None and record is not None
    changed = {**arrays, "t": arrays["t"] + 1e-15}  # same shapes, other content
    np.savez(tmp_path / "c.npz", **changed)
    assert inspect_case(tmp_path, "c") == (
        None,
        "its arrays do not match the checksum in its record",
    )


def test_a_flipped_byte_in_a_compressed_case_is_detected(tmp_path: Path) -> None:
    write_case(tmp_path, "c", "fp", 0.1, CaseResult(arrays=_arrays(), metrics={}))
    npz = tmp_path / "c.npz"
    data = bytearray(npz.read_bytes())
    with zipfile.ZipFile(npz) as archive:
        member = archive.infolist()[1]
    # a byte in the middle of the member's deflate stream
    middle = member.header_offset + 30 + len(member.filename) + member.compress_size // 2
    data[middle] ^= 0xFF
    npz.write_bytes(bytes(data))
    record, problem = inspect_case(tmp_path, "c")
    assert record is None and problem is not None and "cannot be read" in problem
