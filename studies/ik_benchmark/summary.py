"""Aggregates of a finished run, read back one (chain, method) group at a time so that memory
does not grow with the number of chains and methods: the per-group table of ``ik_summary.csv``
and the binned solve times and errors behind the report's figures.

Besides the per-method columns, every row carries ``note`` (the reason of an "n/a" row: a
method that cannot handle the chain, no solves; on a primitive family's row, how the method
solved it when its task solver differs from its pose solver) and, on ``cga``'s rows,
``cga_over_<method>``: cga's mean time per solve over that method's on the same chain, seed
kind and target family, for each peer and for ``nlp`` (the reference of the primitive
targets' goal; NaN when the method did not run there). A method that does not report its
iterations or restarts records -1; their means are over the solves that report them (NaN if
none)."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.studies.ik_benchmark.chains import load_chain
from cgactl.studies.ik_benchmark.chunk_plan import Chunk
from cgactl.studies.ik_benchmark.methods import METHODS
from cgactl.studies.ik_benchmark.peers import PEERS
from cgactl.studies.ik_benchmark.protocol import SEED_KINDS
from cgactl.studies.ik_benchmark.store import read_columns

#: Log-spaced bin edges: solve time [s] and pose error [m or rad] (errors below the first edge
#: are counted in the first bin).
TIME_BINS = np.logspace(-6, 1, 141)
#: The methods cga's mean time is divided by in the ``cga_over_<method>`` columns.
RATIO_METHODS = (*PEERS, "nlp")
ERROR_BINS = np.logspace(-17, 1, 91)
SUMMARY_COLUMNS = (
    "chain",
    "dof",
    "method",
    "seed_kind",
    "solves",
    "solve_rate",
    "within_timeout_rate",
    "mean_time_success_ms",
    "mean_time_ms",
    "pos_err_p50",
    "pos_err_p98",
    "rot_err_p50",
    "rot_err_p98",
    "mean_iterations",
    "mean_restarts",
    "note",
    "targets",
    *(f"cga_over_{method}" for method in RATIO_METHODS),
)
_READ = [
    "dof",
    "seed_kind",
    "success",
    "within_timeout",
    "time_s",
    "pos_err_max",
    "rot_err_max",
    "iterations",
    "restarts",
]


@dataclass
class Aggregates:
    """``rows``: one dict per (chain, method, seed kind) with :data:`SUMMARY_COLUMNS`;
    ``time_hist``/``pos_hist``/``rot_hist``: method → counts on TIME_BINS / ERROR_BINS (all
    chains, both seed kinds; times of every solve); ``chain_time_hist``: chain → method →
    counts on TIME_BINS (both seed kinds)."""

    rows: list[dict[str, Any]] = field(default_factory=list)
    chain_time_hist: dict[str, dict[str, NDArray[np.int64]]] = field(default_factory=dict)
    time_hist: dict[str, NDArray[np.int64]] = field(default_factory=dict)
    pos_hist: dict[str, NDArray[np.int64]] = field(default_factory=dict)
    rot_hist: dict[str, NDArray[np.int64]] = field(default_factory=dict)


def _hist(values: NDArray[np.float64], bins: NDArray[np.float64]) -> NDArray[np.int64]:
    clipped = np.clip(values[np.isfinite(values)], bins[0], bins[-1])
    counts, _ = np.histogram(clipped, bins=bins)
    return counts.astype(np.int64)


def _quantile(values: NDArray[np.float64], p: float) -> float:
    return float(np.quantile(values, p)) if values.size else float("nan")


def _mean_reported(values: NDArray[np.int64]) -> float:
    known = values[values >= 0]
    return float(known.mean()) if known.size else float("nan")


def not_applicable_row(chain: str, dof: int, method: str, kind: str, reason: str) -> dict[str, Any]:
    """The summary row of a method that cannot handle the chain: no solves, the reason."""
    row: dict[str, Any] = {k: float("nan") for k in SUMMARY_COLUMNS}
    row.update(
        {"chain": chain, "dof": dof, "method": method, "seed_kind": kind, "solves": 0,
         "note": f"n/a: {reason}", "targets": "pose"}
    )  # fmt: skip
    return row


def add_ratios(rows: list[dict[str, Any]]) -> None:
    """Set ``cga_over_<method>`` on every row: on cga's rows its mean time per solve over the
    method's (same chain, seed kind and target family), NaN elsewhere or when either is
    missing."""
    mean = {
        (r["chain"], r["method"], r["seed_kind"], r.get("targets", "pose")): r["mean_time_ms"]
        for r in rows
    }
    for row in rows:
        for other in RATIO_METHODS:
            ratio = float("nan")
            if row["method"] == "cga":
                key = (row["chain"], other, row["seed_kind"], row.get("targets", "pose"))
                theirs = mean.get(key, float("nan"))
                ratio = row["mean_time_ms"] / theirs if theirs > 0 else float("nan")
            row[f"cga_over_{other}"] = ratio


def aggregate(
    out: Path, chunks: list[Chunk], not_applicable: list[tuple[str, str, str]] | None = None
) -> Aggregates:
    """Aggregates of every (chain, method) group of ``chunks`` (all partitions must exist),
    plus an "n/a" row per seed kind for each ``(method, chain, reason)`` of
    ``not_applicable``."""
    groups: dict[tuple[str, str, str], list[Chunk]] = defaultdict(list)
    for chunk in chunks:
        groups[(chunk.chain, chunk.method, chunk.targets)].append(chunk)
    result = Aggregates()
    for (chain, method, targets), members in groups.items():
        data = read_columns(out, members, _READ)
        for name, store, bins in (
            ("time_s", result.time_hist, TIME_BINS),
            ("pos_err_max", result.pos_hist, ERROR_BINS),
            ("rot_err_max", result.rot_hist, ERROR_BINS),
        ):
            counts = _hist(data[name], bins)
            store[method] = store[method] + counts if method in store else counts
        result.chain_time_hist.setdefault(chain, {})[method] = _hist(data["time_s"], TIME_BINS)
        for kind in SEED_KINDS:
            pick = data["seed_kind"] == kind
            ok = data["success"][pick]
            times = data["time_s"][pick]
            pos, rot = data["pos_err_max"][pick], data["rot_err_max"][pick]
            n = int(pick.sum())
            result.rows.append(
                {
                    "chain": chain,
                    "dof": int(data["dof"][0]),
                    "method": method,
                    "seed_kind": kind,
                    "solves": n,
                    "solve_rate": float(ok.mean()) if n else float("nan"),
                    "within_timeout_rate": float(data["within_timeout"][pick].mean())
                    if n
                    else float("nan"),
                    "mean_time_success_ms": float(times[ok].mean() * 1e3)
                    if ok.any()
                    else float("nan"),
                    "mean_time_ms": float(times.mean() * 1e3) if n else float("nan"),
                    "pos_err_p50": _quantile(pos, 0.5),
                    "pos_err_p98": _quantile(pos, 0.98),
                    "rot_err_p50": _quantile(rot, 0.5),
                    "rot_err_p98": _quantile(rot, 0.98),
                    "mean_iterations": _mean_reported(data["iterations"][pick]),
                    "mean_restarts": _mean_reported(data["restarts"][pick]),
                    "note": "" if targets == "pose" else METHODS.get(method).tasks_doc,
                    "targets": targets,
                }
            )
    for method, chain, reason in not_applicable or []:
        for kind in SEED_KINDS:
            result.rows.append(
                not_applicable_row(chain, load_chain(chain).dof, method, kind, reason)
            )
    add_ratios(result.rows)
    return result


def write_summary_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    """``ik_summary.csv``: one line per chain, method and seed kind."""
    import csv

    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(SUMMARY_COLUMNS))
        writer.writeheader()
        for row in rows:
            writer.writerow(row)
