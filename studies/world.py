"""A study's world: its reference object, start configuration, joint limits and a reach bound.

References (built by their registry entry, :mod:`studies.references`) live in the world frame
of the robot entry (``frame = "world"``) or in a chain's base frame (``frame = "base"``,
mapped to the world by ``base_in_world``). Lengths are in the robot's unit, times in s, angles
in rad.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.errors import InvalidInputError, ShapeError, UnknownNameError
from cgactl.studies.errors import UnreachableReferenceError
from cgactl.studies.joint_limits import apply_limits
from cgactl.studies.references import build_reference as build_kind
from cgactl.studies.spec import StudySpec

FloatArray = NDArray[np.float64]
REACH_SAMPLES = 400


def tip_in_world(entry: Any, chain: str, q: FloatArray) -> FloatArray:
    """``(4, 4)`` world placement of the chain's tip at chain coordinates q [rad]."""
    spec = entry.chain(chain)
    chain_q = {chain: q}
    root = entry.root_in_world(chain_q, chain)
    return np.asarray(root @ entry.frame_placement(chain_q, spec.tip_frame, spec.tip_type))


def build_reference(study: StudySpec, entry: Any, chain: str, q0: dict[str, FloatArray]) -> Any:
    """The study's reference in the world frame ("tip" values from the start configuration)."""
    from cgactl.control import transformed

    base = np.asarray(entry.chain(chain).base_in_world)
    tip = tip_in_world(entry, chain, q0[chain])
    if study.reference["frame"] == "base":  # the tip expressed in the base frame
        tip = np.linalg.inv(base) @ tip
    ref = build_kind(study.reference, tip)
    return transformed(ref, base) if study.reference["frame"] == "base" else ref


def solve_start(entry: Any, chain: str, reference: Any, seed: FloatArray) -> FloatArray:
    """Configuration [rad] reaching the reference's start: set-point regulation from ``seed``
    (CGA chain, k1 = k2 = 5, dt = 10 ms, 10 s). ``reference`` is in the chain's base frame."""
    from cgactl.control import SetPoint, TaskLaw, TrackingController, simulate

    start = reference.sample(0.0)
    controller = TrackingController(entry.cga_chain(chain), TaskLaw(k1=5.0, k2=5.0))
    target = SetPoint(start.position, start.direction)
    run = simulate(controller, target, seed, dt=1e-2, duration=10.0)
    if run.position_error[-1] > 1e-6 or run.orientation_angle[-1] > 1e-6:
        raise UnreachableReferenceError(
            f"no start configuration of chain {chain!r} reaches the reference at t = 0 "
            f"(left {run.position_error[-1]:.3g} away after regulation from {seed.tolist()}); "
            "give initial.seed or an explicit initial.q",
            float(run.position_error[-1]),
        )
    return np.asarray(run.q[-1], dtype=float)


def initial_configuration(study: StudySpec, entry: Any, chains: list[str]) -> dict[str, FloatArray]:
    """Start configuration [rad] per chain: nominal, the study's explicit q, or the seed of an
    ``ik`` start (solved later by :func:`solve_start`, once the reference exists)."""
    out = {c: np.array(entry.chain(c).q_nominal, dtype=float) for c in chains}
    if study.initial["configuration"] == "ik" and study.initial.get("seed") is not None:
        seed = np.asarray(study.initial["seed"], dtype=float)
        for chain in chains:
            if seed.shape != out[chain].shape:
                raise ShapeError(f"initial.seed for {chain}", str(out[chain].shape), seed.shape)
            out[chain] = seed.copy()
    if study.initial["configuration"] == "explicit":
        given = dict(study.initial["q"])
        if "*" in given:
            if len(chains) != 1:
                raise InvalidInputError(
                    f"{study.file}: initial.q is one list but the robot has chains {chains}; "
                    "give a table chain → list"
                )
            given = {chains[0]: given.pop("*")}
        for chain, q in given.items():
            if chain not in out:
                raise UnknownNameError(f"chain of robot {study.robot!r}", chain, chains)
            arr = np.asarray(q, dtype=float)
            if arr.shape != out[chain].shape:
                raise ShapeError(f"initial.q[{chain}]", str(out[chain].shape), arr.shape)
            out[chain] = arr
    return out


def chain_limits(study: StudySpec, entry: Any, chain: str) -> tuple[FloatArray, FloatArray]:
    """``(lower, upper)`` [rad] of a chain with the study's ``[limits]`` overrides applied."""
    return apply_limits(study.file, chain, entry.chain(chain), study.limits)


def chain_reach(entry: Any, chain: str) -> tuple[FloatArray, float]:
    """``(origin, reach)``: a point fixed to the base on the first joint axis (world) and an
    upper bound on the tip's distance from it (sum of the joint-to-joint lengths) [length]."""
    import pinocchio as pin

    from cgactl.chain.from_pinocchio import chain_path

    spec = entry.chain(chain)
    model = entry.model
    data = model.createData()
    q_full = entry.configuration({chain: spec.q_nominal})
    pin.framesForwardKinematics(model, data, q_full)
    root = entry.root_in_world({chain: spec.q_nominal}, chain)
    path = chain_path(
        model, spec.tip_frame, spec.base_frame, tip_type=spec.tip_type, base_type=spec.base_type
    )
    joints = list(dict.fromkeys(s.joint_id for s in path.screws))  # each joint once, in order
    points = [np.asarray(data.oMi[j].translation) for j in joints]
    points.append(np.asarray(data.oMf[path.tip].translation))
    world = [root[:3, :3] @ p + root[:3, 3] for p in points]
    reach = sum(float(np.linalg.norm(b - a)) for a, b in itertools.pairwise(world))
    return world[0], reach


def reach_check(study: StudySpec, entry: Any, chain: str, reference: Any) -> None:
    """Raise UnreachableReferenceError if the reference leaves the chain's reach bound."""
    origin, reach = chain_reach(entry, chain)
    times = np.linspace(0.0, study.duration, REACH_SAMPLES)
    dist = np.array([np.linalg.norm(reference.sample(t).position - origin) for t in times])
    limit = reach + float(study.reference["reach_margin"])
    worst = int(np.argmax(dist))
    if dist[worst] > limit:
        raise UnreachableReferenceError(
            f"{study.robot} chain {chain!r} reaches at most {reach:.4g} from its first joint at "
            f"{np.round(origin, 4).tolist()}, but the reference is {dist[worst]:.4g} away at "
            f"t = {times[worst]:.3g} s; move or shrink the reference (reference.centre, radius)",
            float(dist[worst] - reach),
        )
