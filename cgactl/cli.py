"""The ``cgactl`` command: its sub-commands come from the entry-point group ``cgactl.commands``.

Each entry point names a ``main(argv: list[str]) -> int`` function. cgactl declares its own
(``check``, ``demo``) and the study side declares the rest (``study``, ``robot``,
``ik-benchmark``) in pyproject.toml, so this module names none of them; another installed
package can add a sub-command the same way. A sub-command's module is imported only when it
runs (``import cgactl`` stays numpy + numba only).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from importlib.metadata import entry_points

from cgactl.errors import CgaError
from cgactl.registry import Registry

Command = Callable[[list[str]], int]
COMMANDS: Registry[Command] = Registry("command", "cgactl.commands")


def _summary(name: str) -> str:
    """First line of a sub-command's module docstring (or of the function's)."""
    try:
        command = COMMANDS.get(name)
    except CgaError as exc:
        return f"(unavailable: {exc})"
    doc = sys.modules[command.__module__].__doc__ or command.__doc__ or ""
    first = doc.strip().splitlines()[0] if doc.strip() else ""
    return first.replace("``", "")  # plain text, not reST


def usage() -> str:
    """The usage text: every registered sub-command with its one-line summary."""
    names = COMMANDS.names()
    width = max((len(n) for n in names), default=0)
    lines = [f"  {name:<{width}}  {_summary(name)}" for name in names]
    return (
        "usage: cgactl <command> [options]\n\ncommands:\n"
        + "\n".join(lines)
        + "\n\nrun 'cgactl <command> --help' for the options of a command."
    )


def _extras(name: str) -> list[str]:
    """The extras a sub-command's entry point declares (``main [study]`` → ``["study"]``)."""
    points = [p for p in entry_points(group=COMMANDS.group or "") if p.name == name]
    return list(points[0].extras) if points else []


def missing_package(name: str, exc: BaseException) -> str | None:
    """One line for a sub-command that needs a package that is not installed, naming the extra
    that brings it; None when ``exc`` is not that (a missing module of cgactl itself is a bug)."""
    cause = exc if isinstance(exc, ModuleNotFoundError) else exc.__cause__
    if not isinstance(cause, ModuleNotFoundError) or not cause.name:
        return None
    if cause.name.partition(".")[0] == "cgactl":
        return None
    extras = _extras(name)
    install = f"pip install 'cgactl[{','.join(extras)}]'" if extras else "install it"
    return (
        f"cgactl {name}: needs the Python package {cause.name.partition('.')[0]!r}, which is "
        f"not installed: {install}"
    )


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code (2: usage error)."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(usage())
        return 0
    name, rest = args[0], args[1:]
    if name not in COMMANDS:
        print(f"cgactl: unknown command {name!r}\n\n{usage()}", file=sys.stderr)
        return 2
    try:
        command = COMMANDS.get(name)
    except CgaError as exc:
        print(missing_package(name, exc) or f"cgactl: {exc}", file=sys.stderr)
        return 2
    try:
        return int(command(rest))
    except ModuleNotFoundError as exc:
        line = missing_package(name, exc)
        if line is None:
            raise
        print(line, file=sys.stderr)
        return 2
    except BrokenPipeError:  # the output was piped into a command that stopped reading
        sys.stderr.close()
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
