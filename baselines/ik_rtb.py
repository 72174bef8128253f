"""The Robotics Toolbox's C++ Levenberg–Marquardt IK (``ETS.ik_LM``, roboticstoolbox-python from
the ``ik-peers`` extra) as an IK method, made deterministic: one ``ik_LM`` search
(``slimit=1``) from the seed, then one from each restart row in order, until a search reports
success (its ``tol`` bounds E = ½ eᵀe of its own pose error; 5e-11 keeps every axis ≤ 1e-5).
The chain is the ETS of the URDF's ``base_link`` → ``tip_link`` (read without its visual and
collision elements), started at the link after ``base_link`` (``Robot.ets(start=base_link)``
would include the base link's own joint); its limits are replaced by the given ones."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.baselines.ik_peers import import_peer, kinematic_urdf
from cgactl.errors import InvalidInputError
from cgactl.ik import IKResult

FloatArray = NDArray[np.float64]


def _first_link(robot: Any, base_link: str, tip_link: str) -> Any:
    """The link after ``base_link`` on the way to ``tip_link``: ``Robot.ets(start=link)``
    begins with that link's own transform and joint, so the ETS base → tip starts there."""
    links = {link.name: link for link in robot.links}
    if tip_link not in links or base_link not in links:
        missing = tip_link if tip_link not in links else base_link
        raise InvalidInputError(f"the URDF has no link {missing!r}")
    link = links[tip_link]
    while link.parent is not None and link.parent.name != base_link:
        link = link.parent
    if link.parent is None:
        raise InvalidInputError(f"link {tip_link!r} does not descend from {base_link!r}")
    return link


def _indexed_from_zero(rtb: Any, ets: Any) -> Any:
    """``ets`` with its joints are numbered 0..n-1 along it. ``Robot.ets`` keeps the
    robot's own joint numbers (``jindex`` 5..11 for an arm in a tree): ``eval`` maps q through
    them, but ``ik_LM`` then searches the wrong coordinates and never converges."""
    elements = list(ets)  # the robot is local to the solver: renumbering in place is safe
    index = 0
    for et in elements:
        if et.isjoint:
            et.jindex = index
            index += 1
    return rtb.ETS(elements)


class RtbIK:
    """``ik_LM(method="chan")`` from ``base_link`` to ``tip_link`` of a URDF file.

    Args:
        urdf: URDF file; ``base_link``/``tip_link`` link names.
        lower, upper: ``(dof,)`` finite joint limits [rad or m] (``joint_limits=True``: a
            search whose result leaves them fails).
        iterations: ``ilimit`` per search; tolerance: ``tol`` on ½‖e‖²; damping: ``k``.
    """

    def __init__(
        self,
        urdf: Path | str,
        base_link: str,
        tip_link: str,
        lower: Any,
        upper: Any,
        iterations: int = 30,
        tolerance: float = 5e-11,
        damping: float = 0.1,
    ) -> None:
        rtb = import_peer("roboticstoolbox", "roboticstoolbox-python")
        from roboticstoolbox.models.URDF.URDFRobot import URDF_read

        with kinematic_urdf(urdf) as path:
            links, name, _ = URDF_read(str(path))
        robot = rtb.Robot(links, name=name)
        self.ets = _indexed_from_zero(
            rtb, robot.ets(start=_first_link(robot, base_link, tip_link), end=tip_link)
        )
        self.dof = int(self.ets.n)
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        if self.lower.shape != (self.dof,) or self.upper.shape != (self.dof,):
            raise InvalidInputError(
                f"the ETS {base_link} → {tip_link} has {self.dof} joints, the limits "
                f"{self.lower.shape[0]}"
            )
        self.ets.qlim = np.vstack([self.lower, self.upper])
        self.iterations = int(iterations)
        self.tolerance = float(tolerance)
        self.damping = float(damping)

    def forward(self, q: Any) -> FloatArray:
        """The ETS's base → tip 4×4 pose at q."""
        pose: FloatArray = np.asarray(self.ets.eval(np.asarray(q, dtype=np.float64)))
        return pose

    def solve(self, target: Any, seed: Any, restarts: Any) -> IKResult:
        """Solve for the 4×4 base → tip ``target`` from ``seed``, then the ``restarts`` rows."""
        target = np.ascontiguousarray(target, dtype=np.float64)
        rows = np.asarray(restarts, dtype=np.float64).reshape(-1, self.dof)
        starts = np.vstack([np.asarray(seed, dtype=np.float64).reshape(1, self.dof), rows])
        iterations = 0
        q = starts[0]
        for k, start in enumerate(starts):
            found = self.ets.ik_LM(
                target,
                q0=start,
                ilimit=self.iterations,
                slimit=1,
                tol=self.tolerance,
                joint_limits=True,
                k=self.damping,
                method="chan",
            )
            iterations += int(found.iterations)
            q = np.asarray(found.q, dtype=np.float64)
            if found.success:
                return IKResult(q, True, iterations, k)
        return IKResult(q, False, iterations, len(starts) - 1)
