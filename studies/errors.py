"""Errors raised by the study side (subclasses of :class:`cgactl.errors.CgaError`)."""

from __future__ import annotations

from cgactl.errors import CgaError
from cgactl.robots.errors import TableError


class UnreachableReferenceError(CgaError, ValueError):
    """A reference leaves the robot's reachable workspace.

    Attributes: ``reason`` and the worst ``distance`` [m] beyond reach (or None).
    """

    def __init__(self, reason: str, distance: float | None = None) -> None:
        self.reason = reason
        self.distance = distance
        super().__init__(f"unreachable reference: {reason}")


class StudySpecError(TableError):
    """A study file is malformed.

    Attributes: ``file``, ``key`` (dotted path inside the file, or None), ``reason``,
    ``choices`` (valid values where there is a fixed set).
    """


class SchedulerUnreachableError(CgaError, ConnectionError):
    """A Dask scheduler address did not answer.

    Attributes: ``address`` tried, ``timeout`` [s] waited, ``reason`` from the client.
    """

    def __init__(self, address: str, timeout: float, reason: str) -> None:
        self.address = address
        self.timeout = timeout
        self.reason = reason
        super().__init__(
            f"no Dask scheduler answered at {address} within {timeout:g} s ({reason}); start "
            "one with 'dask scheduler' (and workers with cgactl installed), or run without "
            "--scheduler for a local cluster"
        )


class SchedulerLostError(CgaError, ConnectionError):
    """The Dask scheduler went away mid-run. Finished cases (or IK benchmark chunks) are
    kept; the others are left missing, and a rerun computes them.

    Attributes: ``address`` of the scheduler, ``log`` (the file holding Dask's own log, or "").
    """

    def __init__(self, address: str, log: str = "") -> None:
        self.address = address
        self.log = log
        where = f" (Dask's log: {log})" if log else ""
        super().__init__(
            f"lost the Dask scheduler at {address} mid-run{where}; what finished is kept, "
            "rerun the same command to resume"
        )


class ChunkFailedError(CgaError, RuntimeError):
    """A chunk of the IK benchmark could not be computed (it raised, or it killed every worker
    it was given). The partitions written so far stay; a rerun resumes from them.

    Attributes: ``chunk`` name, ``reason``.
    """

    def __init__(self, chunk: str, reason: str) -> None:
        self.chunk = chunk
        self.reason = reason
        super().__init__(
            f"chunk {chunk} failed: {reason}; the finished chunks are kept, rerun the same "
            "command to resume"
        )


class OutputDirError(CgaError, OSError):
    """A run's output directory cannot be used (a file, under a file, not writable, locked).

    Attributes: ``path`` of the directory, ``reason``.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"cannot use the output directory {path!r}: {reason}")

    def __str__(self) -> str:  # OSError would otherwise format its own way
        return str(self.args[0])


class RunTooLargeError(StudySpecError):
    """A study would simulate or store more than its limits allow (``max_steps``,
    ``max_stored_samples``). Attributes as StudySpecError, plus ``steps`` and ``samples`` per
    case and ``estimated_bytes``: the memory one case would need [bytes], roughly."""

    def __init__(
        self, file: str, key: str, reason: str, steps: int, samples: int, estimated_bytes: int
    ) -> None:
        self.steps = steps
        self.samples = samples
        self.estimated_bytes = estimated_bytes
        super().__init__(file, key, reason)


class CaseFunctionError(CgaError, ValueError):
    """``--case-fn`` does not name an importable function ``module:function``.

    Attributes: ``spec`` given, ``reason``.
    """

    def __init__(self, spec: str, reason: str) -> None:
        self.spec = spec
        self.reason = reason
        super().__init__(f"--case-fn {spec!r}: {reason} (expected 'module:function')")
