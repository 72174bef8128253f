"""The benchmark's primitive target families (``--targets primitives``): IK to a plane, a line
or a sphere instead of a full pose, their tasks, and the judge.

For each sample, q is drawn uniform in the limits with the sample's own generator, then three
targets are built through the chain's pose at that q (tool point x, tool axis n; Pinocchio's
forward kinematics), each with one random free parameter from the same generator:

- ``pen``: the tool point on the plane through x with normal n, the tool axis along n
  (``PointOnPlane`` + ``DirectionTask``); the plane's anchor point is x moved within the plane
  by up to 0.1 m;
- ``look_at``: the tool axis through the point P = x + d n, the tool point on the sphere of
  radius d around P (``AxisThroughPoint`` + ``PointOnSphere``), d uniform in [0.1, 0.5] m;
- ``peg``: the tool line on the line through x along n (``AxisOnLine``), anchored at x + s n,
  s uniform in [-0.1, 0.1] m.

Success (:func:`judge`): every residual row within 1e-6 in its unit, computed in the Euclidean
twins' forms (distances and cross products, numpy) from Pinocchio's base → tip pose at the
returned q, and q inside the limits. :func:`primitive_pose` is the hook of a full-pose method
(a TRAC-IK user's workaround): it fills the free parameters at random to make a pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.random import Generator
from numpy.typing import NDArray

from cgactl.control.tasks import (
    AxisOnLine,
    AxisThroughPoint,
    DirectionTask,
    PointOnPlane,
    PointOnSphere,
)
from cgactl.errors import UnknownNameError
from cgactl.ik import TASK_TOLERANCE
from cgactl.studies.ik_benchmark.chains import IKChain
from cgactl.studies.ik_benchmark.protocol import sample_generator

FloatArray = NDArray[np.float64]
FAMILIES = ("pen", "look_at", "peg")
#: per family, which residual rows are lengths [m] (the others are unitless direction rows).
METRE_ROWS = {
    "pen": np.array([True, False, False, False]),
    "look_at": np.array([True, True, True, True]),
    "peg": np.array([False, False, False, True, True, True]),
}
#: ``--targets`` values: the pose protocol, or the three primitive families.
TARGET_KINDS = ("pose", "primitives")


@dataclass(frozen=True)
class PrimitiveTarget:
    """One primitive target (see the module docstring).

    Attributes:
        family: ``pen``, ``look_at`` or ``peg``.
        point: [m] pen: the plane's anchor point; look_at: the looked-at point P; peg: the
            line's anchor point.
        direction: unit; pen: the plane's normal (the tool axis); look_at: the tool axis at the
            drawn q (where the anchor pose looks from); peg: the line's direction.
        radius: [m] look_at: the sphere's radius d (0 otherwise).
    """

    family: str
    point: FloatArray
    direction: FloatArray
    radius: float = 0.0

    def tasks(self) -> list[Any]:
        """The target as tasks of :mod:`cgactl.control.tasks`."""
        p, n = self.point, self.direction
        if self.family == "pen":
            return [PointOnPlane(normal=n, offset=float(n @ p)), DirectionTask(n)]
        if self.family == "look_at":
            return [AxisThroughPoint(p), PointOnSphere(centre=p, radius=self.radius)]
        return [AxisOnLine(point=p, direction=n)]


def tool(chain: IKChain, pose: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Tool point x [m], unit tool axis n and the axis' point c [m] closest to the tip origin,
    of the chain at a base → tip ``pose``."""
    line = np.asarray(chain.chain.ee_line, dtype=np.float64)
    R, t = pose[:3, :3], pose[:3, 3]
    x = R @ np.asarray(chain.chain.ee_point, dtype=np.float64) + t
    return x, R @ line[:3], R @ np.cross(line[:3], line[3:]) + t


def _in_plane(n: FloatArray, rng: Generator, radius: float) -> FloatArray:
    """A point uniform in the disc of ``radius`` [m] across the unit vector n."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b1 = np.cross(n, a)
    b1 /= np.linalg.norm(b1)
    b2 = np.cross(n, b1)
    r, phi = radius * math.sqrt(rng.random()), 2.0 * math.pi * rng.random()
    out: FloatArray = r * (math.cos(phi) * b1 + math.sin(phi) * b2)
    return out


def sample_targets(
    chain: IKChain, seed: int, sample: int
) -> tuple[FloatArray, dict[str, PrimitiveTarget], Generator]:
    """``(q, {family: target}, generator)`` of a sample: q and the free parameters from the
    sample's own generator (whose next draws are the random seed and restarts)."""
    rng = sample_generator(chain, seed, sample)
    q = chain.sample_lower + (chain.sample_upper - chain.sample_lower) * rng.random(chain.dof)
    x, n, _ = tool(chain, chain.reference_pose(q))
    targets = {
        "pen": PrimitiveTarget("pen", x + _in_plane(n, rng, 0.1), n),
        "look_at": PrimitiveTarget("look_at", x + (d := 0.1 + 0.4 * rng.random()) * n, n, d),
        "peg": PrimitiveTarget("peg", x + (0.2 * rng.random() - 0.1) * n, n),
    }
    return q, targets, rng


def residuals(chain: IKChain, target: PrimitiveTarget, pose: FloatArray) -> FloatArray:
    """The target's residual rows at a base → tip ``pose``, in the Euclidean twins' forms
    (:mod:`baselines.twins`): pen (n·x − n·p [m], n' − n), look_at (n' × (P − c')
    [m], |x − P| − d [m]), peg (n' − n, c' × n' − p × n [m]) for the tool point x and the tool
    axis n' through c'."""
    x, axis, c = tool(chain, pose)
    p, n = target.point, target.direction
    if target.family == "pen":
        return np.concatenate([[n @ x - n @ p], axis - n])
    if target.family == "look_at":
        return np.concatenate([np.cross(axis, p - c), [np.linalg.norm(x - p) - target.radius]])
    if target.family == "peg":
        return np.concatenate([axis - n, np.cross(c, axis) - np.cross(p, n)])
    raise UnknownNameError("primitive family", target.family, FAMILIES)


@dataclass(frozen=True)
class PrimitiveVerdict:
    """``success``, the largest residual row ``residual_max``, the largest length row
    ``metres_max`` [m] and unitless row ``unitless_max`` (0 without one), ``within_limits``."""

    success: bool
    residual_max: float
    metres_max: float
    unitless_max: float
    within_limits: bool


def judge(chain: IKChain, target: PrimitiveTarget, q: Any) -> PrimitiveVerdict:
    """Residuals by Pinocchio's forward kinematics at q, the tolerance and the limits."""
    q = np.asarray(q, dtype=np.float64)
    if q.shape != (chain.dof,) or not np.isfinite(q).all():
        return PrimitiveVerdict(False, math.inf, math.inf, math.inf, False)
    rows = np.abs(residuals(chain, target, chain.reference_pose(q)))
    metres = METRE_ROWS[target.family]
    worst = float(rows.max())
    inside = bool(((q >= chain.sample_lower) & (q <= chain.sample_upper)).all())
    unitless = float(rows[~metres].max()) if (~metres).any() else 0.0
    return PrimitiveVerdict(
        worst <= TASK_TOLERANCE and inside, worst, float(rows[metres].max()), unitless, inside
    )


def primitive_pose(target: PrimitiveTarget, rng: Generator) -> FloatArray:
    """A full 4×4 base → tool pose satisfying ``target``, its free parameters filled at random
    from ``rng`` (the hook of a full-pose method): the tool point at the target's anchor (pen,
    peg) or at P − d n (look_at), the tool axis along the target's direction, and the rotation
    about that axis uniform in [0, 2π). The pose is of the tool (point, axis as z): a chain
    whose tool is not the tip frame's origin and z axis maps it through its tool offset."""
    n = target.direction
    point = target.point - target.radius * n if target.family == "look_at" else target.point
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b1 = np.cross(n, a)
    b1 /= np.linalg.norm(b1)
    b2 = np.cross(n, b1)
    phi = 2.0 * math.pi * rng.random()
    x_axis = math.cos(phi) * b1 + math.sin(phi) * b2
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x_axis, np.cross(n, x_axis), n, point
    return pose
