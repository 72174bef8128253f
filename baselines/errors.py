"""Errors raised by the baselines (subclasses of :class:`cgactl.errors.CgaError`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from cgactl.errors import CgaError, InvalidInputError, SolverError


class QPSolveError(SolverError):
    """A quadratic program of the QP differential-IK baseline could not be solved."""


class JointLimitError(InvalidInputError):
    """A configuration lies outside the joint limits where a method needs it inside.

    Attributes: ``joints`` (names or indices) outside, ``q`` the configuration.
    """

    def __init__(self, joints: Sequence[str], q: Any = None, detail: str = "") -> None:
        self.joints = list(joints)
        self.q = q
        extra = f"; {detail}" if detail else ""
        super().__init__(
            f"configuration outside the joint limits at {', '.join(self.joints)}{extra}"
        )


class MissingDependencyError(CgaError, ImportError):
    """An optional package a method needs is not installed.

    Attributes: ``module`` that failed to import, ``package`` to install, ``extra`` of cgactl
    that brings it.
    """

    def __init__(self, module: str, package: str, extra: str) -> None:
        self.module = module
        self.package = package
        self.extra = extra
        super().__init__(
            f"{module} is not installed: pip install 'cgactl[{extra}]' (it brings {package}; "
            f"in a clone of the repository: pip install -e '.[{extra}]')"
        )


class ChainNotSupportedError(CgaError, ValueError):
    """An IK method cannot handle a chain (its cells of the benchmark are "n/a").

    Attributes: ``method`` name and ``reason``.
    """

    def __init__(self, method: str, reason: str) -> None:
        self.method = method
        self.reason = reason
        super().__init__(f"{method} cannot solve this chain: {reason}")


class PeerKinematicsError(CgaError, ValueError):
    """A peer solver's forward kinematics differs from Pinocchio's on a chain.

    Attributes: ``method``, ``chain`` name, ``max_difference`` over the checked poses [m or
    rad, the larger of position and rotation-matrix entries], ``tolerance``.
    """

    def __init__(self, method: str, chain: str, max_difference: float, tolerance: float) -> None:
        self.method = method
        self.chain = chain
        self.max_difference = max_difference
        self.tolerance = tolerance
        super().__init__(
            f"{method}'s forward kinematics of chain {chain!r} differs from Pinocchio's by "
            f"{max_difference:.3g} (tolerance {tolerance:g}): refused"
        )
