"""The ``cgactl`` command: ``cgactl check …`` and ``cgactl study run …``.

Sub-commands import their (heavier) modules only when called, so ``import cgactl`` stays
numpy-only.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable

USAGE = """usage: cgactl <command> [options]

commands:
  check URDF --tip FRAME [--base FRAME]   cross-validate the CGA model of a robot against Pinocchio
  study run paper | studies/<file>.toml   run studies and write the report (reports/out/index.html)
  demo                                    print a short tour of the algebra

run 'cgactl <command> --help' for the options of a command."""

COMMANDS = {
    "check": "cgactl.check",
    "study": "studies.cli",
    "demo": "cgactl.demo",
}


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(USAGE)
        return 0
    command, rest = args[0], args[1:]
    module_name = COMMANDS.get(command)
    if module_name is None:
        print(f"cgactl: unknown command {command!r}\n\n{USAGE}", file=sys.stderr)
        return 2
    module = importlib.import_module(module_name)
    run: Callable[[list[str]], int] = module.main
    return int(run(rest))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
