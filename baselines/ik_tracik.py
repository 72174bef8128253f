"""TRAC-IK (pytracik, the ``ik-peers`` extra) as an IK method: Speed mode, its own random
restarts until the wall-time ``timeout_s``, the given joint limits. Its result depends on the
wall time (and so on the machine's load): a slower or busier machine gets fewer restarts.

TRAC-IK reports neither its iterations nor its restarts: both are recorded as ``-1``. Its ε
test is looser than a per-axis bound on ``(p_t − p, log(R_t Rᵀ))`` (it passes errors up to
~1.4 ε on some axis), hence the default ε of half the benchmark's tolerance."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines.ik_peers import import_peer, kinematic_urdf
from cgactl.errors import InvalidInputError
from cgactl.ik import IKResult

FloatArray = NDArray[np.float64]
#: Recorded for the counts TRAC-IK does not report.
NOT_REPORTED = -1


class TracIKSolver:
    """TRAC-IK from ``base_link`` to ``tip_link`` of a URDF file.

    Args:
        urdf: URDF file; ``base_link``/``tip_link`` link names.
        lower, upper: ``(dof,)`` finite joint limits [rad or m] (TRAC-IK samples its restarts
            in them).
        timeout_s: wall-time budget per solve [s]; epsilon: TRAC-IK's ε [m, rad].
    """

    def __init__(
        self,
        urdf: Path | str,
        base_link: str,
        tip_link: str,
        lower: Any,
        upper: Any,
        timeout_s: float = 5e-3,
        epsilon: float = 5e-6,
    ) -> None:
        trac_ik = import_peer("trac_ik", "pytracik")
        with kinematic_urdf(urdf) as path:
            self._solver = trac_ik.TracIK(
                base_link, tip_link, str(path), timeout_s, epsilon, "Speed"
            )
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self.dof = int(self._solver.dof)
        if self.lower.shape != (self.dof,) or self.upper.shape != (self.dof,):
            raise InvalidInputError(
                f"TRAC-IK's chain {base_link} → {tip_link} has {self.dof} joints, the limits "
                f"{self.lower.shape[0]}"
            )
        if not (np.isfinite(self.lower).all() and np.isfinite(self.upper).all()):
            raise InvalidInputError("TRAC-IK needs finite joint limits")
        self._solver.joint_limits = (self.lower.tolist(), self.upper.tolist())

    def forward(self, q: Any) -> FloatArray:
        """TRAC-IK's (KDL's) base → tip 4×4 pose at q."""
        position, rotation = self._solver.fk(np.asarray(q, dtype=np.float64))
        pose = np.eye(4)
        pose[:3, :3] = rotation
        pose[:3, 3] = position
        return pose

    def solve(self, target: Any, seed: Any, restarts: Any) -> IKResult:
        """Solve for the 4×4 base → tip ``target`` from ``seed``; ``restarts`` is unused
        (TRAC-IK restarts from its own random draws until the timeout)."""
        target = np.ascontiguousarray(target, dtype=np.float64)
        seed = np.asarray(seed, dtype=np.float64)
        q = self._solver.ik(target[:3, 3], np.ascontiguousarray(target[:3, :3]), seed)
        if q is None:
            return IKResult(seed.copy(), False, NOT_REPORTED, NOT_REPORTED)
        return IKResult(np.asarray(q, dtype=np.float64), True, NOT_REPORTED, NOT_REPORTED)
