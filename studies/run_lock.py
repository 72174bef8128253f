"""The output directory of a study run: checked before anything runs, and locked while it runs.

:func:`prepare_output_dir` creates ``--out`` (and its parents) and raises
:class:`studies.errors.OutputDirError` with a plain reason when it is a file, lies under a
file or cannot be written. :func:`output_lock` holds an advisory ``fcntl.flock`` on
``<out>/.cgactl-run.lock`` for the whole run (cases and report): a second run into the same
directory **waits** for the first to finish (saying once which process it waits for), then
reuses its finished cases. The lock is re-entrant within a process and released by the
kernel when the holder dies, so a killed run never leaves the directory locked.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import sys
from collections.abc import Iterator
from pathlib import Path

from cgactl.studies.errors import OutputDirError

LOCK_NAME = ".cgactl-run.lock"
_held: dict[Path, tuple[int, int]] = {}  # resolved directory -> (fd, depth)


def _reason(exc: OSError) -> str:
    if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return "it is not writable"
    if exc.errno == errno.ENOTDIR:
        return "a part of the path is a file, not a directory"
    if exc.errno == errno.EEXIST:
        return "it is a file, not a directory"
    if exc.errno == errno.ENOSPC:
        return "the disk is full"
    return exc.strerror or str(exc)


def prepare_output_dir(out_dir: str | Path) -> Path:
    """Create ``out_dir`` if needed and check that it is a writable directory."""
    path = Path(out_dir)
    if path.exists() and not path.is_dir():
        raise OutputDirError(str(path), "it is a file, not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".cgactl-write-probe-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise OutputDirError(str(path), _reason(exc)) from exc
    return path


def _holder(fd: int) -> str:
    with contextlib.suppress(OSError, ValueError):
        text = os.pread(fd, 64, 0).decode().strip()
        if text:
            return f"pid {int(text)}"
    return "another process"


@contextlib.contextmanager
def output_lock(out_dir: str | Path, *, wait: bool = True) -> Iterator[Path]:
    """Hold the run lock of ``out_dir`` (created if needed) for the duration of the block.

    ``wait=False`` raises :class:`OutputDirError` at once when another run holds it.
    """
    path = prepare_output_dir(out_dir).resolve()
    if path in _held:
        fd, depth = _held[path]
        _held[path] = (fd, depth + 1)
        try:
            yield path
        finally:
            fd, depth = _held[path]
            _held[path] = (fd, depth - 1)
        return
    try:
        fd = os.open(path / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise OutputDirError(str(path), _reason(exc)) from exc
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            if not wait:
                raise OutputDirError(
                    str(path), f"another run ({_holder(fd)}) is writing into it"
                ) from None
            print(
                f"waiting for the run ({_holder(fd)}) writing into {path} to finish",
                file=sys.stderr,
                flush=True,
            )
            fcntl.flock(fd, fcntl.LOCK_EX)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        _held[path] = (fd, 1)
        try:
            yield path
        finally:
            del _held[path]
    finally:
        os.close(fd)  # releases the flock
