"""A ``dask.distributed`` client for study cases and the IK benchmark, local or remote.

``with dask_client(scheduler=None, workers=2) as client`` starts a ``LocalCluster`` of
``workers`` processes (one thread each, dashboard off, bound to 127.0.0.1 with its HTTP server
on a free port, so that two runs at once do not collide; one BLAS thread per worker) and closes
it on exit; ``scheduler="tcp://host:8786"`` connects to an existing cluster instead (its
workers need cgactl installed) and leaves it running. An address that does not answer raises
:class:`studies.errors.SchedulerUnreachableError` within ``timeout`` seconds.

``log_file``: Dask's own log (the loggers of :data:`studies.dask_logs.DASK_LOGGERS`:
``distributed.client``, ``distributed.core``, … and the event loop's) goes to that file
instead of the terminal while the client is open (:func:`dask_log`), and so does the log of a
local cluster's worker processes (:class:`~studies.dask_worker_log.WorkerLogFile`), so that a
failed run shows the command's one line only.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from cgactl.errors import InvalidInputError
from cgactl.studies.dask_logs import restore_dask_logs, route_dask_logs
from cgactl.studies.errors import SchedulerLostError, SchedulerUnreachableError

#: Environment of every local worker: one BLAS/OpenMP thread, so results and timings do not
#: depend on how many workers share the machine.
WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def scheduler_lost(exc: BaseException) -> bool:
    """Whether a future's exception says its client lost the scheduler (not a task's own
    failure): Dask cancels every pending future with that reason."""
    return getattr(exc, "reason", None) == "scheduler-connection-lost"


@contextmanager
def dask_log(path: str | Path | None) -> Iterator[None]:
    """While open, the records of Dask's loggers and their children are appended to
    ``path`` (its folder created) and reach no other handler; None: leave logging alone.
    After a lost scheduler they stay so (Dask logs that client's teardown later, from its own
    thread)."""
    if path is None:
        yield
        return
    import distributed  # noqa: F401  (it installs its handlers on import: replace those)

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    handler = logging.FileHandler(path, encoding="utf-8", delay=True)
    handler.setFormatter(logging.Formatter("%(asctime)s - %(name)s - %(levelname)s - %(message)s"))
    saved = route_dask_logs(handler)
    try:
        yield
    except SchedulerLostError:
        # Dask goes on logging from its event loop's thread as the lost client's reconnection
        # is torn down (up to the process's exit): its log stays in the file
        raise
    except BaseException:
        restore_dask_logs(saved, handler)
        raise
    restore_dask_logs(saved, handler)


@contextmanager
def dask_client(
    scheduler: str | None = None,
    workers: int = 2,
    timeout: float = 10.0,
    log_file: str | Path | None = None,
) -> Iterator[Any]:
    """A connected ``distributed.Client`` (see the module docstring).

    Args:
        scheduler: ``tcp://host:port`` of a running scheduler, or None for a local cluster.
        workers: processes of the local cluster (ignored with ``scheduler``).
        timeout: seconds to wait for a remote scheduler before giving up.
        log_file: where Dask's own log goes while the client is open (None: the terminal).
    """
    with dask_log(log_file):
        try:
            yield from _client(scheduler, workers, timeout, log_file)
        except SchedulerLostError as exc:  # say where Dask's account of it is
            if log_file is None or exc.log:
                raise
            raise SchedulerLostError(exc.address, str(log_file)) from None


def _client(scheduler: str | None, workers: int, timeout: float,
            log_file: str | Path | None = None) -> Iterator[Any]:  # fmt: skip
    from distributed import Client, LocalCluster

    if scheduler is None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise InvalidInputError(f"workers must be a whole number >= 1, got {workers!r}")
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            host="127.0.0.1",
            env=dict(WORKER_ENV),
            # the scheduler's HTTP server (health and metrics routes) on a free loopback port:
            # its default 8787 is taken by any other cluster, and Dask then warns on stderr
            scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
        )
        client = Client(cluster)
        try:
            if log_file is not None:
                from cgactl.studies.dask_worker_log import WorkerLogFile

                client.register_plugin(WorkerLogFile(str(Path(log_file).resolve())))
            yield client
        finally:
            client.close()
            cluster.close()
        return
    if not isinstance(scheduler, str) or "://" not in scheduler:
        raise InvalidInputError(
            f"scheduler must be an address such as 'tcp://host:8786', got {scheduler!r}"
        )
    try:
        client = Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        raise SchedulerUnreachableError(scheduler, timeout, str(exc)) from exc
    try:
        yield client
    finally:
        client.close()
