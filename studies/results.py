"""On-disk case results: atomic writes of ``<case>.npz`` + ``<case>.json``, and reading them back.

Layout under a study's output directory ``<out>/<study>/``::

    cases/<case>.npz    time series (subsampled), written first
    cases/<case>.json   status, metrics, reason of a failure, fingerprint; written last
    run.log             one line per computed case ("computed <case> <status> <seconds>")

A case counts as finished when its ``.json`` exists (and, for status ``ok``, its ``.npz``).
Both files are written to a temporary file in the same directory and moved into place with
``os.replace``, so an interrupted run never leaves a half-written result.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

TMP_SUFFIX = ".tmp"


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

    def arrays(self) -> dict[str, NDArray[Any]]:
        """Load the saved time series (empty for a failed case)."""
        if self.npz_path is None or not self.npz_path.exists():
            return {}
        with np.load(self.npz_path, allow_pickle=False) as data:
            return {key: data[key] for key in data.files}


def case_paths(cases_dir: Path, case_name: str) -> tuple[Path, Path]:
    """``(npz, json)`` paths of a case."""
    return cases_dir / f"{case_name}.npz", cases_dir / f"{case_name}.json"


def _atomic(path: Path, write: Any) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=TMP_SUFFIX)
    try:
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
) -> None:
    """Write one case atomically: the arrays (if ok), then the JSON record.

    ``failure`` is ``(error type, readable reason, traceback)`` for a failed case;
    ``case_info`` (method kind, name, variant) is recorded for failures too.
    """
    cases_dir.mkdir(parents=True, exist_ok=True)
    npz, js = case_paths(cases_dir, case_name)
    record: dict[str, Any] = {"name": case_name, "fingerprint": fingerprint, "elapsed": elapsed}
    if result is not None:
        arrays = {k: np.ascontiguousarray(v) for k, v in result.arrays.items()}
        _atomic(npz, lambda handle: np.savez(handle, **arrays))  # type: ignore[arg-type]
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
            reason=f"{error_type}: {reason}",
            metrics={},
            info={**(case_info or {}), "traceback": trace},
        )
    text = json.dumps(record, indent=1, sort_keys=True)  # ±inf as Infinity
    _atomic(js, lambda handle: handle.write(text.encode()))


def read_case(cases_dir: Path, case_name: str) -> CaseRecord | None:
    """The finished record of a case, or None if it is missing or incomplete."""
    npz, js = case_paths(cases_dir, case_name)
    try:
        data = json.loads(js.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if data.get("status") == "ok" and not npz.exists():
        return None
    return CaseRecord(
        name=data["name"],
        status=data["status"],
        reason=data.get("reason", ""),
        metrics=data.get("metrics", {}),
        info=data.get("info", {}),
        fingerprint=data.get("fingerprint", ""),
        elapsed=float(data.get("elapsed", 0.0)),
        npz_path=npz if data["status"] == "ok" else None,
    )


def remove_stale_temporaries(cases_dir: Path) -> int:
    """Delete temporary files an interrupted run left behind; return how many."""
    count = 0
    if cases_dir.is_dir():
        for tmp in cases_dir.glob(f".*{TMP_SUFFIX}"):
            tmp.unlink(missing_ok=True)
            count += 1
    return count


def append_log(study_dir: Path, line: str) -> None:
    """Append one line to ``run.log`` (a single O_APPEND write)."""
    study_dir.mkdir(parents=True, exist_ok=True)
    with open(study_dir / "run.log", "a", encoding="utf-8") as handle:
        handle.write(line.rstrip("\n") + "\n")
