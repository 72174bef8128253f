"""The worker side of a run's Dask log: each local worker process writes Dask's records to the
run's log file (see :mod:`studies.dask_cluster`). Imported only when a local cluster starts,
as it needs ``distributed``."""

from __future__ import annotations

import logging
from typing import Any

from distributed.diagnostics.plugin import WorkerPlugin

from cgactl.studies.dask_logs import route_dask_logs

#: A worker's records, with its process id (the client's carry none).
FORMAT = "%(asctime)s - worker %(process)d - %(name)s - %(levelname)s - %(message)s"


class WorkerLogFile(WorkerPlugin):  # type: ignore[misc]
    """A Dask worker plugin: in each worker process, the records of Dask's loggers
    (:data:`studies.dask_logs.DASK_LOGGERS`) are appended to ``path`` (the run's log, shared
    with the client) instead of the terminal the process inherited. For local clusters only: a
    remote worker has no such path."""

    name = "cgactl-log-file"

    def __init__(self, path: str) -> None:
        self.path = path

    def setup(self, worker: Any) -> None:
        """Move every Dask logger of this process to the file."""
        handler = logging.FileHandler(self.path, encoding="utf-8")
        handler.setFormatter(logging.Formatter(FORMAT))
        route_dask_logs(handler)

    def teardown(self, worker: Any) -> None:
        """Nothing to undo: the process ends with its worker."""
