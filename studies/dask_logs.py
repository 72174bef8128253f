"""Which loggers Dask writes to, and moving them to one handler: the client's side
(:func:`studies.dask_cluster.dask_log`) and each local worker process's
(:class:`studies.dask_worker_log.WorkerLogFile`) route Dask's records the same way."""

from __future__ import annotations

import logging

#: The loggers Dask writes to (and their children: ``distributed.client``, ...).
DASK_LOGGERS = ("distributed", "tornado", "bokeh", "asyncio")

#: What :func:`route_dask_logs` replaced: each logger, its handlers and its propagation.
SavedLoggers = list[tuple[logging.Logger, list[logging.Handler], bool]]


def dask_logger_names() -> set[str]:
    """:data:`DASK_LOGGERS` and every child logger created so far."""
    return set(DASK_LOGGERS) | {
        name for name in logging.root.manager.loggerDict
        if any(name.startswith(f"{root}.") for root in DASK_LOGGERS)
    }  # fmt: skip


def route_dask_logs(handler: logging.Handler) -> SavedLoggers:
    """Make ``handler`` the only handler of Dask's records: each root of :data:`DASK_LOGGERS`
    gets it and stops propagating, every child loses its own handlers and propagates to its
    root. Returns what was there, for :func:`restore_dask_logs`."""
    saved: SavedLoggers = []
    for name in sorted(dask_logger_names()):
        logger = logging.getLogger(name)
        saved.append((logger, list(logger.handlers), logger.propagate))
        for old in list(logger.handlers):
            logger.removeHandler(old)
        if name in DASK_LOGGERS:
            logger.addHandler(handler)
        logger.propagate = name not in DASK_LOGGERS  # children: up to their root's handler
    return saved


def restore_dask_logs(saved: SavedLoggers, handler: logging.Handler) -> None:
    """Put back each logger's handlers and propagation; close ``handler``."""
    for logger, handlers, propagate in saved:
        for current in list(logger.handlers):
            logger.removeHandler(current)
        for old in handlers:
            logger.addHandler(old)
        logger.propagate = propagate
    handler.close()
