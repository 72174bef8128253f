"""Run chunks serially in this process or on a Dask cluster, handing each finished chunk's
columns to a callback (which writes its partition) as soon as it arrives.

On Dask at most ``2 × workers + 2`` chunks are in flight, so the driver holds only a few
chunks' results at a time whatever the number of samples (flat memory). A worker that dies
has its chunks rerun by the scheduler on the others (and on its restarted replacement); a chunk
that raises, or that kills the workers it is given (Dask's KilledWorker), ends the run with
:class:`studies.errors.ChunkFailedError` and the partitions written so far kept.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from typing import Any

from numpy.typing import NDArray

from cgactl.studies.errors import ChunkFailedError, SchedulerLostError
from cgactl.studies.ik_benchmark.chunk_plan import Chunk
from cgactl.studies.ik_benchmark.chunks import run_chunk

Columns = dict[str, NDArray[Any]]
#: ``on_done(chunk, columns, elapsed_s)``.
OnDone = Callable[[Chunk, Columns, float], None]


def run_serial(chunks: list[Chunk], on_done: OnDone) -> None:
    """Every chunk in order, in this process."""
    for chunk in chunks:
        start = time.perf_counter()
        try:
            columns = run_chunk(chunk)
        except Exception as exc:
            raise ChunkFailedError(chunk.name, f"{type(exc).__name__}: {exc}") from exc
        on_done(chunk, columns, time.perf_counter() - start)


def timed_chunk(chunk: Chunk) -> tuple[Columns, float]:
    """``(columns, seconds)`` of one chunk, run here (a worker's task)."""
    start = time.perf_counter()
    columns = run_chunk(chunk)
    return columns, time.perf_counter() - start


def run_dask(client: Any, chunks: list[Chunk], on_done: OnDone) -> None:
    """Every chunk on the client's cluster, a bounded number in flight."""
    from distributed import as_completed

    from cgactl.studies.dask_cluster import scheduler_lost

    workers = max(1, len(client.scheduler_info().get("workers", {})))
    window = 2 * workers + 2
    pending: Iterator[Chunk] = iter(chunks)
    by_key: dict[str, Chunk] = {}

    def submit() -> Any:
        chunk = next(pending, None)
        if chunk is None:
            return None
        future = client.submit(timed_chunk, chunk, key=f"ik-{chunk.name}", pure=False)
        by_key[future.key] = chunk
        return future

    first = [f for f in (submit() for _ in range(window)) if f is not None]
    stream = as_completed(first)
    for future in stream:
        chunk = by_key.pop(future.key)
        try:
            columns, elapsed = future.result()
        except Exception as exc:  # a chunk that raised, or KilledWorker after repeated deaths
            if scheduler_lost(exc):  # not the chunk's fault: one line, Dask's log in its file
                raise SchedulerLostError(str(client.scheduler.address)) from None
            raise ChunkFailedError(chunk.name, f"{type(exc).__name__}: {exc}") from exc
        future.release()
        on_done(chunk, columns, elapsed)
        nxt = submit()
        if nxt is not None:
            stream.add(nxt)
