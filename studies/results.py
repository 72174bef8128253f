"""On-disk case results: atomic writes of ``<case>.npz`` + ``<case>.json``, and reading them back.

Layout under a study's output directory ``<out>/<study>/``::

    cases/<case>.npz    time series (subsampled, deflate-compressed), written first
    cases/<case>.json   status, metrics, reason of a failure, fingerprint; written last
    run.log             one line per computed case ("computed <case> <status> <seconds>")

A case counts as finished when its ``.json`` is a case record and, for status ``ok``, its
``.npz`` holds the arrays whose SHA-256 (:func:`arrays_digest`) the record stores
(:func:`inspect_case` says why a case on disk is unusable). Both files are written to a
temporary file ``.<file>.<host>-<pid>.<token>.tmp`` in the same directory (mode
:data:`CASE_FILE_MODE` whatever the umask) and moved into place with ``os.replace``, so an
interrupted run never leaves a half-written result; :func:`remove_stale_temporaries` deletes
only the temporaries of processes that are no longer alive. A failure records its ``cause``:
``environment`` (OSError, MemoryError: retried by the next run) or ``method``.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import secrets
import socket
import zipfile
import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

TMP_SUFFIX = ".tmp"
#: Permission bits of every case file (``.npz``, ``.json``), independent of the umask.
CASE_FILE_MODE = 0o600
#: Errors that come from the machine, not the method: such a failed case is retried.
ENVIRONMENT_ERRORS: tuple[type[BaseException], ...] = (OSError, MemoryError)
RECORD_KEYS = ("name", "status", "fingerprint")
#: This machine in a temporary's name (the host name, other characters as ``_``).
HOST = re.sub(r"[^A-Za-z0-9_]", "_", socket.gethostname()) or "host"
_TMP = re.compile(r"^\.(?P<file>.+)\.(?P<host>[A-Za-z0-9_]+)-(?P<pid>[0-9]+)\.[0-9a-f]+\.tmp$")


@dataclass
class CaseResult:
    """What a case function returns.

    Attributes:
        arrays: name → array (time series, subsampled; ``t`` [s] first axis).
        metrics: metric name → value (float, or None where the metric does not apply).
        info: extra JSON-serialisable facts (chains, units, conventions...).
    """

    arrays: dict[str, NDArray[Any]]
    metrics: dict[str, float | None]
    info: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class CaseRecord:
    """A finished case as read from its ``.json`` (arrays loaded on demand)."""

    name: str
    status: str
    reason: str
    metrics: Mapping[str, float | None]
    info: Mapping[str, Any]
    fingerprint: str
    elapsed: float
    npz_path: Path | None
    cause: str = ""  # of a failure: "environment" (retried by the next run) or "method"
    digest: str = ""  # SHA-256 of the arrays (arrays_digest), "" in an older record

    @property
    def retryable(self) -> bool:
        """Whether a rerun recomputes this failure by itself (the environment caused it)."""
        return self.status != "ok" and self.cause == "environment"

    def arrays(self) -> dict[str, NDArray[Any]]:
        """Load the saved time series (empty for a failed case)."""
        if self.npz_path is None or not self.npz_path.exists():
            return {}
        with np.load(self.npz_path, allow_pickle=False) as data:
            return {key: data[key] for key in data.files}


def arrays_digest(arrays: Mapping[str, NDArray[Any]]) -> str:
    """SHA-256 (hex) of named arrays: every name, dtype, shape and the bytes, in name order."""
    digest = hashlib.sha256()
    for key in sorted(arrays):
        value = np.ascontiguousarray(arrays[key])
        digest.update(f"{key}\0{value.dtype.str}\0{value.shape}\0".encode())
        digest.update(value.tobytes())
    return digest.hexdigest()


def case_paths(cases_dir: Path, case_name: str) -> tuple[Path, Path]:
    """``(npz, json)`` paths of a case."""
    return cases_dir / f"{case_name}.npz", cases_dir / f"{case_name}.json"


def temporary_path(path: Path) -> Path:
    """A temporary name beside ``path`` unique to this process (host, pid, random token)."""
    token = secrets.token_hex(6)
    return path.with_name(f".{path.name}.{HOST}-{os.getpid()}.{token}{TMP_SUFFIX}")


def atomic_write(path: Path, write: Any) -> None:
    """Write ``path`` through ``write(handle)`` on a temporary sibling renamed into place, so
    a reader never sees a partial file."""
    tmp = temporary_path(path)
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, CASE_FILE_MODE)
    try:
        os.fchmod(fd, CASE_FILE_MODE)  # open()'s mode is filtered by the umask
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def clean_metric(value: Any) -> float | None:
    """A stored metric: a float (±inf kept, e.g. "never converged"), or None for NaN/missing."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(number) else number


def write_case(
    cases_dir: Path,
    case_name: str,
    fingerprint: str,
    elapsed: float,
    result: CaseResult | None,
    failure: tuple[str, str, str] | None = None,
    case_info: Mapping[str, Any] | None = None,
    cause: str = "method",
) -> None:
    """Write one case atomically: the arrays (if ok), then the JSON record.

    ``failure`` is ``(error type, readable reason, traceback)`` for a failed case, ``cause``
    ``"environment"`` or ``"method"``; ``case_info`` (method kind, name, variant) is
    recorded for failures too.
    """
    cases_dir.mkdir(parents=True, exist_ok=True)
    npz, js = case_paths(cases_dir, case_name)
    record: dict[str, Any] = {"name": case_name, "fingerprint": fingerprint, "elapsed": elapsed}
    if result is not None:
        arrays = {k: np.ascontiguousarray(v) for k, v in result.arrays.items()}
        # compressed: the checksum is of the array content, so an older uncompressed .npz
        # (np.load reads both) verifies against the same digest
        atomic_write(npz, lambda handle: np.savez_compressed(handle, **arrays))  # type: ignore[arg-type]
        record["arrays_sha256"] = arrays_digest(arrays)
        metrics = {k: clean_metric(v) for k, v in result.metrics.items()}
        not_applicable = sorted(
            k for k, v in result.metrics.items() if v is not None and metrics[k] is None
        )
        info = {**(case_info or {}), **result.info}
        if not_applicable:
            info["not_applicable"] = not_applicable
        record.update(status="ok", reason="", metrics=metrics, info=info)
    else:
        npz.unlink(missing_ok=True)
        error_type, reason, trace = failure or ("Error", "unknown failure", "")
        record.update(
            status="failed",
            cause=cause,
            reason=f"{error_type}: {reason}",
            metrics={},
            info={**(case_info or {}), "traceback": trace},
        )
    text = json.dumps(record, indent=1, sort_keys=True)  # ±inf as Infinity
    atomic_write(js, lambda handle: handle.write(text.encode()))


def _record(data: Any, npz: Path) -> CaseRecord | str:
    """The record in a parsed ``.json``, or why it is not one."""
    if not isinstance(data, dict):
        return f"the record is a JSON {type(data).__name__}, not a case record"
    absent = [key for key in RECORD_KEYS if key not in data]
    if absent:
        return f"the record lacks {', '.join(absent)}"
    try:
        return CaseRecord(
            name=str(data["name"]),
            status=str(data["status"]),
            reason=str(data.get("reason", "")),
            metrics=dict(data.get("metrics", {})),
            info=dict(data.get("info", {})),
            fingerprint=str(data["fingerprint"]),
            elapsed=float(data.get("elapsed", 0.0)),
            npz_path=npz if data["status"] == "ok" else None,
            cause=str(data.get("cause", "")),
            digest=str(data.get("arrays_sha256", "")),
        )
    except (TypeError, ValueError) as exc:
        return f"the record has a malformed entry ({exc})"


def _arrays_problem(record: CaseRecord) -> str | None:
    """Why the ``.npz`` of an ok record does not hold the arrays it recorded, or None (a
    record without a checksum, from an older version, only needs arrays that load: the zip
    members' CRC-32 are checked on reading)."""
    try:
        actual = arrays_digest(record.arrays())
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, zlib.error) as exc:
        return f"its arrays cannot be read ({type(exc).__name__}: {exc})"
    if record.digest and actual != record.digest:
        return "its arrays do not match the checksum in its record"
    return None


def add_checksum(cases_dir: Path, record: CaseRecord) -> CaseRecord:
    """Store the checksum of a verified record's arrays in its ``.json`` (for a record an
    older version wrote without one); returns the updated record."""
    _, js = case_paths(cases_dir, record.name)
    data = json.loads(js.read_text(encoding="utf-8"))
    data["arrays_sha256"] = arrays_digest(record.arrays())
    text = json.dumps(data, indent=1, sort_keys=True)
    atomic_write(js, lambda handle: handle.write(text.encode()))
    return replace(record, digest=data["arrays_sha256"])


def inspect_case(cases_dir: Path, case_name: str) -> tuple[CaseRecord | None, str | None]:
    """``(record, None)`` for a usable case, ``(None, None)`` when nothing is recorded yet and
    ``(None, reason)`` when what is on disk cannot be used (unreadable or not a case record,
    arrays missing, unreadable or not matching their checksum)."""
    npz, js = case_paths(cases_dir, case_name)
    if not js.exists():
        return None, None
    try:
        data = json.loads(js.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        return None, f"its record cannot be read ({type(exc).__name__}: {exc})"
    record = _record(data, npz)
    if isinstance(record, str):
        return None, record
    if record.status != "ok":
        return record, None
    if not npz.exists():
        return None, "its arrays (.npz) are missing"
    problem = _arrays_problem(record)
    return (None, problem) if problem else (record, None)


def read_case(cases_dir: Path, case_name: str) -> CaseRecord | None:
    """The finished, verified record of a case, or None if it is missing or unusable."""
    return inspect_case(cases_dir, case_name)[0]


def process_alive(pid: int) -> bool:
    """Whether process ``pid`` on this host is running. A zombie (killed or exited, not yet
    reaped: an orphaned pool worker of a killed run waits so where PID 1 reaps late, as in
    many containers) is dead: it writes nothing more."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, another user's
        return True
    try:  # Linux: the state after the command's closing parenthesis
        state = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0]
    except (OSError, IndexError):
        return True  # no /proc (or it went meanwhile): trust the signal test
    return state not in ("Z", "X")


def remove_stale_temporaries(cases_dir: Path) -> int:
    """Delete the temporary files of runs that are no longer alive (a temporary of a live
    process on this host is kept; one in an older naming scheme is removed); return how many."""
    count = 0
    if cases_dir.is_dir():
        for tmp in cases_dir.glob(f".*{TMP_SUFFIX}"):
            match = _TMP.match(tmp.name)
            if match and match["host"] == HOST and process_alive(int(match["pid"])):
                continue
            if match and match["host"] != HOST:
                continue  # another machine's process: we cannot tell whether it is alive
            tmp.unlink(missing_ok=True)
            count += 1
    return count


def append_log(study_dir: Path, line: str) -> None:
    """Append one line to ``run.log`` (a single O_APPEND write)."""
    study_dir.mkdir(parents=True, exist_ok=True)
    with open(study_dir / "run.log", "a", encoding="utf-8") as handle:
        handle.write(line.rstrip("\n") + "\n")
