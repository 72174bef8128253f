"""Study side of cgactl: TOML study specifications, the case runner and its command line.

``studies.spec.load_study(path)`` reads and validates one ``studies/*.toml`` file,
``studies.runner.run_study(...)`` runs its cases in parallel with atomic, resumable writes,
and ``studies.cli.main(argv)`` is ``cgactl study run paper | studies/<file>.toml`` (and
``study list``, ``study show``: :mod:`studies.study_commands`).
"""

from pathlib import Path

STUDIES_DIR = Path(__file__).resolve().parent
"""Directory holding the shipped study files (``studies/*.toml``)."""


def shipped_study_files() -> list[Path]:
    """The shipped study files, sorted: what ``paper`` runs and ``cgactl study list`` lists."""
    return sorted(STUDIES_DIR.glob("*.toml"))
