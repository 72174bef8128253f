"""A chunk's rows: one row per solve (the judge's verdict, the solver's counts, its time), written
the same way for the pose and the primitive chunks, and read out as the result columns."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.ik import IKResult
from cgactl.studies.ik_benchmark.chains import IKChain
from cgactl.studies.ik_benchmark.chunk_plan import Chunk
from cgactl.studies.ik_benchmark.protocol import COLUMNS


def empty_rows() -> dict[str, list[Any]]:
    """One empty list per column a solve fills (the others are the chunk's own)."""
    own = ("robot", "chain", "dof", "method", "within_timeout")
    return {c: [] for c in COLUMNS if c not in own}


def record(
    rows: dict[str, list[Any]], kind: str, sample: int, result: IKResult, elapsed: float,
    success: bool, pos_err_max: float, rot_err_max: float, within_limits: bool,
) -> None:  # fmt: skip
    """Append one solve's row: the judge's verdict, the solver's counts, its time [s]."""
    for key, value in (
        ("seed_kind", kind),
        ("sample", sample),
        ("success", success),
        ("iterations", result.iterations),
        ("restarts", result.restarts),
        ("time_s", elapsed),
        ("pos_err_max", pos_err_max),
        ("rot_err_max", rot_err_max),
        ("within_limits", within_limits),
    ):
        rows[key].append(value)


def columns(chain: IKChain, chunk: Chunk, rows: dict[str, list[Any]]) -> dict[str, NDArray[Any]]:
    """The chunk's rows as the result columns (:data:`~studies.ik_benchmark.protocol.COLUMNS`)."""
    n = len(rows["sample"])
    success = np.array(rows["success"], dtype=bool)
    time_s = np.array(rows["time_s"], dtype=np.float64)
    return {
        "robot": np.full(n, chain.robot, dtype=object),
        "chain": np.full(n, chunk.chain, dtype=object),
        "dof": np.full(n, chain.dof, dtype=np.int64),
        "method": np.full(n, chunk.method, dtype=object),
        "seed_kind": np.array(rows["seed_kind"], dtype=object),
        "sample": np.array(rows["sample"], dtype=np.int64),
        "success": success,
        "iterations": np.array(rows["iterations"], dtype=np.int64),
        "restarts": np.array(rows["restarts"], dtype=np.int64),
        "time_s": time_s,
        "within_timeout": success & (time_s <= chunk.timeout_s),
        "pos_err_max": np.array(rows["pos_err_max"], dtype=np.float64),
        "rot_err_max": np.array(rows["rot_err_max"], dtype=np.float64),
        "within_limits": np.array(rows["within_limits"], dtype=bool),
    }
