"""The benchmark protocol (TRAC-IK's), fixed here and printed in the report.

- Targets: per chain, a ``numpy.random.Generator(PCG64(seed))`` draws q uniform in the joint
  limits (continuous joints in [-π, π]), ``dof`` doubles per sample in sample order; the target
  is Pinocchio's base → tip pose at q. Sample i's q is read by advancing the generator by
  ``i · dof`` draws, so any range of samples is drawn without the ones before it.
- Seeds: ``mid`` = mid-range of the limits (TRAC-IK's fixed seed), ``random`` = the first draw
  of the sample's own generator ``Generator(PCG64(SeedSequence(seed, spawn_key=(chain key,
  sample))))``; the restart configurations are its next draws, the same rows for every method
  (a method with a budget of R restarts uses the first R).
- Success: every position axis within 1e-5 m and every rotation axis within 1e-5 rad of the
  pose error ``(p_t − p, log(R_t Rᵀ))`` in the base frame, evaluated by Pinocchio's forward
  kinematics on the returned q, and the q inside the limits. Each solve stops on its method's
  deterministic budget (iterations per attempt, restarts), so success never depends on the
  load of the machine; ``within_timeout`` = success and a wall time ≤ the timeout T.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.random import PCG64, Generator, SeedSequence
from numpy.typing import NDArray

from cgactl.ik import DEFAULT_TOLERANCE, pose_error
from cgactl.studies.ik_benchmark.chains import IKChain

FloatArray = NDArray[np.float64]
#: Bumped whenever a change of the protocol changes results (part of every chunk fingerprint).
PROTOCOL_VERSION = 1
SEED_KINDS = ("mid", "random")
TOLERANCE = DEFAULT_TOLERANCE
#: Columns of ik_results.parquet, in order.
COLUMNS = (
    "robot",
    "chain",
    "dof",
    "method",
    "seed_kind",
    "sample",
    "success",
    "iterations",
    "restarts",
    "time_s",
    "within_timeout",
    "pos_err_max",
    "rot_err_max",
    "within_limits",
)


def chain_key(name: str) -> int:
    """A stable integer for a chain name (CRC-32), part of its samples' seed sequences."""
    return zlib.crc32(name.encode("utf-8"))


def target_configurations(chain: IKChain, seed: int, start: int, stop: int) -> FloatArray:
    """``(stop − start, dof)`` target configurations of samples start..stop−1."""
    bits = PCG64(seed)
    bits.advance(start * chain.dof)  # one 64-bit draw per double
    u = Generator(bits).random((stop - start, chain.dof))
    q: FloatArray = chain.sample_lower + (chain.sample_upper - chain.sample_lower) * u
    return q


def sample_generator(chain: IKChain, seed: int, sample: int) -> Generator:
    """The sample's own generator (random seed, then restart configurations)."""
    return Generator(PCG64(SeedSequence(seed, spawn_key=(chain_key(chain.name), sample))))


def sample_starts(
    chain: IKChain, seed: int, sample: int, restarts: int
) -> tuple[FloatArray, FloatArray]:
    """``(random seed (dof,), restart configurations (restarts, dof))`` of a sample."""
    u = sample_generator(chain, seed, sample).random((1 + restarts, chain.dof))
    q = chain.sample_lower + (chain.sample_upper - chain.sample_lower) * u
    return q[0], q[1:]


@dataclass(frozen=True)
class Verdict:
    """The protocol's judgement of one returned configuration (see the module docstring)."""

    success: bool
    pos_err_max: float
    rot_err_max: float
    within_limits: bool


def judge(chain: IKChain, target: FloatArray, q: Any) -> Verdict:
    """Pose error by Pinocchio at q against ``target``, the tolerance and the limits."""
    q = np.asarray(q, dtype=np.float64)
    if q.shape != (chain.dof,) or not np.isfinite(q).all():
        return Verdict(False, math.inf, math.inf, False)
    pos, rot = pose_error(target, chain.reference_pose(q))
    inside = bool(((q >= chain.sample_lower) & (q <= chain.sample_upper)).all())
    p, r = float(np.abs(pos).max()), float(np.abs(rot).max())
    return Verdict(p <= TOLERANCE and r <= TOLERANCE and inside, p, r, inside)


def protocol_text(seed: int, timeout_s: float) -> list[str]:
    """The protocol as printed in the report."""
    return [
        f"targets: q uniform in the joint limits (continuous joints in [-π, π]) from "
        f"numpy.random.Generator(PCG64({seed})) per chain; target = Pinocchio's base → tip "
        "pose at q",
        "seeds: mid-range of the limits (TRAC-IK's), and a random configuration from the "
        "sample's own generator; restarts: its next draws, the same for every method",
        f"success: every position axis within {TOLERANCE:g} m and every rotation axis within "
        f"{TOLERANCE:g} rad (log of the rotation error, base frame; Pinocchio forward "
        "kinematics of the returned q), and q inside the limits",
        "each solve stops on its method's deterministic budget (iterations per attempt, "
        "restarts), so success does not depend on the machine's load",
        f"within timeout: solved in at most {timeout_s * 1e3:g} ms of wall time (load-"
        "sensitive: the machine is shared); BLAS one thread per worker",
    ]
