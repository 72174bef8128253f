"""Section 7.2: a biped's two legs as two serial chains tracking one world pelvis reference.

Each leg is a chain foot (fixed in the world at ``base_in_world``) → pelvis centre, controlled
independently as in the paper, with the world reference mapped into its base frame. The legs
are not coupled, so the pelvis poses they imply can disagree where the reference leaves the
pelvis free (ERRATA, closed chain): the *closure error* reports that disagreement in the world,
as the distance between the implied pelvis points [length unit] and the angle of the relative
rotation between the implied pelvis frames [rad].
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cgactl.control.controller import Controller
from cgactl.control.references import Reference, in_base_frame
from cgactl.control.simulate import SimulationResult, simulate
from cgactl.errors import InvalidInputError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Leg:
    """One leg: its controller, start configuration q0 [rad] and the foot's world placement.

    ``lower``/``upper`` [rad] are recorded as limit margins; the tip frames of both legs must
    be the same pelvis frame for the closure error to mean something.
    """

    name: str
    controller: Controller
    q0: ArrayLike
    base_in_world: ArrayLike
    lower: ArrayLike | None = None
    upper: ArrayLike | None = None


@dataclass(frozen=True)
class BipedResult:
    """Both legs' runs and the closure error between the pelvis poses they imply.

    Attributes:
        legs: leg name → its :class:`SimulationResult` (in that leg's base frame).
        t: ``(N+1,)`` sample times [s].
        pelvis_in_world: leg name → ``(N+1, 4, 4)`` pelvis pose that leg implies (world).
        closure_position: ``(N+1,)`` distance between the implied pelvis points [length].
        closure_angle: ``(N+1,)`` angle of R_aᵀ R_b between the implied pelvis frames [rad].
    """

    legs: dict[str, SimulationResult]
    t: FloatArray
    pelvis_in_world: dict[str, FloatArray]
    closure_position: FloatArray
    closure_angle: FloatArray


def rotation_angle(R: FloatArray) -> FloatArray:
    """Angle [rad] of rotation matrices ``(..., 3, 3)``, robust near 0 and π."""
    trace = np.trace(R, axis1=-2, axis2=-1)
    skew = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]],
        axis=-1,
    )
    return np.asarray(
        np.arctan2(0.5 * np.linalg.norm(skew, axis=-1), 0.5 * (trace - 1.0)), dtype=np.float64
    )


def simulate_biped(
    legs: Sequence[Leg],
    reference: Reference,
    *,
    dt: float = 1e-3,
    duration: float,
    integrator: str = "zoh",
) -> BipedResult:
    """Run each leg against the world pelvis ``reference`` and measure the closure error.

    Each leg sees ``in_base_frame(reference, leg.base_in_world)``; the simulation conventions
    are those of :func:`cgactl.control.simulate`.
    """
    if len(legs) != 2:
        raise InvalidInputError(f"simulate_biped needs exactly two legs, got {len(legs)}")
    if legs[0].name == legs[1].name:
        raise InvalidInputError(f"the two legs need distinct names, both are {legs[0].name!r}")
    runs: dict[str, SimulationResult] = {}
    pelvis: dict[str, FloatArray] = {}
    for leg in legs:
        base = np.asarray(leg.base_in_world, dtype=np.float64)
        run = simulate(
            leg.controller,
            in_base_frame(reference, base),
            leg.q0,
            dt=dt,
            duration=duration,
            integrator=integrator,
            lower=leg.lower,
            upper=leg.upper,
        )
        runs[leg.name] = run
        pelvis[leg.name] = np.einsum("ij,njk->nik", base, run.pose)
    a, b = (pelvis[leg.name] for leg in legs)
    closure_position = np.linalg.norm(a[:, :3, 3] - b[:, :3, 3], axis=1)
    relative = np.einsum("nji,njk->nik", a[:, :3, :3], b[:, :3, :3])
    return BipedResult(
        legs=runs,
        t=runs[legs[0].name].t,
        pelvis_in_world=pelvis,
        closure_position=np.asarray(closure_position, dtype=np.float64),
        closure_angle=rotation_angle(relative),
    )
