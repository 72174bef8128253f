"""Results on disk: one Parquet partition per chunk under ``<out>/ik_results.parquet/``, each
written to a temporary file in that directory and moved into place (``os.replace``), so an
interrupted run leaves only whole partitions; ``ik_run.log`` gets one line per computed chunk.

A partition's file name is the chunk's name, which ends with the fingerprint of everything its
rows depend on: a rerun reuses exactly the partitions of its own chunks and computes the rest.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.studies.ik_benchmark.chunk_plan import Chunk
from cgactl.studies.ik_benchmark.protocol import COLUMNS
from cgactl.studies.results import TMP_SUFFIX, atomic_write  # the one atomic file writer

RESULTS_DIR = "ik_results.parquet"
LOG_FILE = "ik_run.log"


def results_dir(out: Path) -> Path:
    return out / RESULTS_DIR


def partition_path(out: Path, chunk: Chunk) -> Path:
    return results_dir(out) / f"{chunk.name}.parquet"


def remove_temporaries(out: Path) -> None:
    """Delete partial files a killed run left behind."""
    folder = results_dir(out)
    if folder.is_dir():
        for path in folder.glob(f".*{TMP_SUFFIX}"):
            path.unlink(missing_ok=True)


def missing_chunks(out: Path, chunks: Iterable[Chunk]) -> list[Chunk]:
    """The chunks without a partition on disk, in order."""
    return [c for c in chunks if not partition_path(out, c).exists()]


def _schema() -> Any:
    import pyarrow as pa

    types = {
        "robot": pa.string(),
        "chain": pa.string(),
        "dof": pa.int64(),
        "method": pa.string(),
        "seed_kind": pa.string(),
        "sample": pa.int64(),
        "success": pa.bool_(),
        "iterations": pa.int64(),
        "restarts": pa.int64(),
        "time_s": pa.float64(),
        "within_timeout": pa.bool_(),
        "pos_err_max": pa.float64(),
        "rot_err_max": pa.float64(),
        "within_limits": pa.bool_(),
    }
    return pa.schema([(name, types[name]) for name in COLUMNS])


def write_partition(
    out: Path, chunk: Chunk, columns: Mapping[str, NDArray[Any]], elapsed: float
) -> Path:
    """Write the chunk's rows atomically and log it; returns the partition path."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = _schema()
    table = pa.Table.from_arrays(
        [pa.array(columns[name], type=schema.field(name).type) for name in COLUMNS],
        schema=schema,
    )
    path = partition_path(out, chunk)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda handle: pq.write_table(table, handle))
    with open(out / LOG_FILE, "a", encoding="utf-8") as log:
        log.write(f"{time.strftime('%Y-%m-%dT%H:%M:%S')} computed {chunk.name} {elapsed:.3f}\n")
    return path


def read_columns(out: Path, chunks: Iterable[Chunk], columns: list[str]) -> dict[str, NDArray[Any]]:
    """The given columns of the chunks' partitions, concatenated in chunk order."""
    import pyarrow.parquet as pq

    parts: dict[str, list[NDArray[Any]]] = {c: [] for c in columns}
    for chunk in chunks:
        table = pq.read_table(partition_path(out, chunk), columns=columns)
        for name in columns:
            parts[name].append(table.column(name).to_numpy(zero_copy_only=False))
    return {
        name: np.concatenate(values) if values else np.array([]) for name, values in parts.items()
    }


def computed_log(out: Path) -> list[str]:
    """Chunk names in ``ik_run.log``, in the order they were computed."""
    log = out / LOG_FILE
    if not log.exists():
        return []
    return [line.split()[2] for line in log.read_text(encoding="utf-8").splitlines() if line]
