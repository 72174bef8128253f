"""A hint for names written before the project's modules moved under ``cgactl``."""

from __future__ import annotations

MOVED_PACKAGES = ("baselines", "robots", "studies", "reports")


def moved_hint(module: str) -> str:
    """``"; it is now cgactl.<module>"`` when ``module`` is one of the project's packages under
    its old top-level name (``robots.special`` → ``cgactl.robots.special``), else ``""``."""
    if module.partition(".")[0] in MOVED_PACKAGES:
        return f"; it is now 'cgactl.{module}'"
    return ""
