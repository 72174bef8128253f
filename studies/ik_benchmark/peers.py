"""The benchmark's peer methods (TRAC-IK, the Robotics Toolbox's ``ik_LM``, EAIK; the
``ik-peers`` extra): builders for a benchmark chain, the check of each peer's forward
kinematics against Pinocchio's (the judge's) before it is used, and the n/a test of a chain a
peer cannot handle.

Every peer solves the chain's URDF (or, for EAIK, its axes read from the reduced model) with
the protocol's sampling limits (continuous joints in [-π, π]), so a peer's answer is inside the
box the judge accepts."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.random import PCG64, Generator

from cgactl.baselines.errors import ChainNotSupportedError, PeerKinematicsError
from cgactl.baselines.ik_peers import import_peer
from cgactl.ik import IKResult
from cgactl.studies.ik_benchmark.chains import BASE_FRAME, TIP_FRAME, IKChain, arm_spec, load_chain

#: The peers' methods, in table order.
PEERS = ("tracik", "rtb", "eaik")
#: Their packages: method → (module, PyPI package).
PACKAGES = {
    "tracik": ("trac_ik", "pytracik"),
    "rtb": ("roboticstoolbox", "roboticstoolbox-python"),
    "eaik": ("eaik", "eaik"),
}
#: Configurations of the forward-kinematics check and its tolerance [m; rotation-matrix entries].
FK_SAMPLES = 8
FK_TOLERANCE = 1e-9


def require(method: str) -> None:
    """Import the method's package: MissingDependencyError naming the extra if it is absent."""
    import_peer(*PACKAGES[method])


def chain_urdf(chain: IKChain) -> Path:
    """The URDF file the chain's model was read from."""
    kind, _, where = chain.robot.partition(":")
    if kind == "robots":
        from cgactl import robots

        path = robots.load(where).urdf_path
        if path is None:  # pragma: no cover - every benchmark robot is a URDF
            raise ChainNotSupportedError("urdf", f"robot {where!r} has no URDF file")
        return Path(path)
    from cgactl.robots.erd import robots_dir

    return robots_dir() / where


def check_forward_kinematics(method: str, chain: IKChain, solver: Any) -> None:
    """``solver.forward(q)`` against Pinocchio's base → tip pose at FK_SAMPLES configurations
    uniform in the sampling box (a fixed generator): PeerKinematicsError naming the chain and
    the largest difference if it exceeds FK_TOLERANCE."""
    span = chain.sample_upper - chain.sample_lower
    q_all = chain.sample_lower + span * Generator(PCG64(20240)).random((FK_SAMPLES, chain.dof))
    worst = 0.0
    for q in q_all:
        peer = np.asarray(solver.forward(q), dtype=np.float64)
        if peer.shape != (4, 4) or not np.isfinite(peer).all():
            raise PeerKinematicsError(method, chain.name, float("inf"), FK_TOLERANCE)
        worst = max(worst, float(np.abs(peer - chain.reference_pose(q)).max()))
    if worst > FK_TOLERANCE:
        raise PeerKinematicsError(method, chain.name, worst, FK_TOLERANCE)


def _links(chain: IKChain) -> tuple[str, str]:
    spec = arm_spec(chain.name)
    return spec.base, spec.tip


def build_tracik(chain: IKChain, options: Mapping[str, Any]) -> Any:
    """TRAC-IK on the chain (Speed mode, ``timeout_ms``, ``epsilon``), its FK checked."""
    from cgactl.baselines.ik_tracik import TracIKSolver

    solver = TracIKSolver(
        chain_urdf(chain),
        *_links(chain),
        chain.sample_lower,
        chain.sample_upper,
        timeout_s=float(options["timeout_ms"]) * 1e-3,
        epsilon=float(options["epsilon"]),
    )
    check_forward_kinematics("tracik", chain, solver)
    return solver


def build_rtb(chain: IKChain, options: Mapping[str, Any]) -> Any:
    """The Robotics Toolbox's ``ik_LM`` on the chain's ETS, its FK checked."""
    from cgactl.baselines.ik_rtb import RtbIK

    solver = RtbIK(
        chain_urdf(chain),
        *_links(chain),
        chain.sample_lower,
        chain.sample_upper,
        iterations=int(options["iterations"]),
        tolerance=float(options["tolerance"]),
        damping=float(options["damping"]),
    )
    check_forward_kinematics("rtb", chain, solver)
    return solver


def build_eaik(chain: IKChain, options: Mapping[str, Any]) -> Any:
    """EAIK's analytic IK of the chain (ChainNotSupportedError if it has no decomposition),
    its FK checked."""
    from cgactl.baselines.ik_eaik import EaikIK

    solver = EaikIK(chain.model, TIP_FRAME, BASE_FRAME, chain.sample_lower, chain.sample_upper)
    check_forward_kinematics("eaik", chain, solver)
    return solver


#: The answers of :func:`not_applicable` so far: (method, chain name) → reason or None.
_NOT_APPLICABLE: dict[tuple[str, str], str | None] = {}


def not_applicable(
    method: str, chain_name: str, build: Callable[[IKChain, Mapping[str, Any]], Any],
    options: Mapping[str, Any],
) -> str | None:  # fmt: skip
    """Why the peer ``method`` cannot solve the chain (None: it can), from building it with its
    registry entry's ``build`` and resolved ``options``: EAIK has no decomposition, or the
    peer's forward kinematics differs from Pinocchio's (the chain is refused). Answered once
    per method and chain in a process."""
    key = (method, chain_name)
    if key not in _NOT_APPLICABLE:
        try:
            build(load_chain(chain_name), options)
            _NOT_APPLICABLE[key] = None
        except ChainNotSupportedError as exc:
            _NOT_APPLICABLE[key] = exc.reason
        except PeerKinematicsError as exc:
            _NOT_APPLICABLE[key] = str(exc)
    return _NOT_APPLICABLE[key]


class FullPoseTasks:
    """A full-pose peer on the primitive targets (a TRAC-IK user's workaround): its task
    solver takes the 4×4 base → tool pose that :func:`studies.ik_benchmark.primitives.
    primitive_pose` filled in at random, maps it to the tip frame through the chain's tool
    offset (the tool point ``ee_point`` [m] and the axis of ``ee_line`` as the tool's origin and
    z axis, the least rotation taking the tip's z to it: none on a chain whose tool is its tip
    frame) and solves that full pose; the judge is the primitive's."""

    def __init__(self, chain: IKChain, solver: Any) -> None:
        line = np.asarray(chain.chain.ee_line, dtype=np.float64)
        d = line[:3] / np.linalg.norm(line[:3])
        v, c = np.cross([0.0, 0.0, 1.0], d), float(d[2])  # the least rotation taking z to d
        k = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
        tool = np.eye(4)
        tool[:3, :3] = (
            np.diag([1.0, -1.0, -1.0])
            if c < -0.5 and not v.any()
            else (np.eye(3) + k + k @ k / (1.0 + c))
        )
        tool[:3, 3] = np.asarray(chain.chain.ee_point, dtype=np.float64)
        self._tip_from_tool = np.linalg.inv(tool)
        self._solver = solver

    def solve_tasks(self, tasks: Any, seed: Any, restarts: Any) -> IKResult:
        """Solve the full base → tool pose ``tasks`` (4×4) from ``seed`` with the peer."""
        tip = np.asarray(tasks, dtype=np.float64) @ self._tip_from_tool
        result: IKResult = self._solver.solve(tip, seed, restarts)
        return result


def build_tracik_tasks(chain: IKChain, options: Mapping[str, Any]) -> FullPoseTasks:
    """TRAC-IK on a random full pose completing each primitive (:class:`FullPoseTasks`), its ε
    scaled by the primitives' tolerance over the pose protocol's (the same fraction of the
    tolerance its successes must meet: 5e-7 by default)."""
    from cgactl.ik import TASK_TOLERANCE
    from cgactl.studies.ik_benchmark.protocol import TOLERANCE

    scaled = {**options, "epsilon": float(options["epsilon"]) * TASK_TOLERANCE / TOLERANCE}
    return FullPoseTasks(chain, build_tracik(chain, scaled))
