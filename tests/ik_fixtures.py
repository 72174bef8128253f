"""Shared helpers of the IK tests: Pinocchio's base → tip pose (the independent reference) and
uniform configurations of a benchmark chain."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from cgactl.ik import DEFAULT_TOLERANCE
from cgactl.studies.ik_benchmark.chains import BASE_FRAME, TIP_FRAME, IKChain


def pinocchio_pose(chain: IKChain, q: Any) -> Any:
    """Base → tip pose at chain coordinates q, by Pinocchio from the reduced model."""
    model = chain.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, chain.chain.to_pinocchio_q(q))
    base = data.oMf[model.getFrameId(BASE_FRAME)]
    tip = data.oMf[model.getFrameId(TIP_FRAME)]
    return (base.inverse() * tip).homogeneous


def uniform(chain: IKChain, rng: np.random.Generator, n: int) -> Any:
    span = chain.sample_upper - chain.sample_lower
    return chain.sample_lower + span * rng.random((n, chain.dof))


def assert_reaches(chain: IKChain, target: Any, q: Any) -> None:
    """q reaches target within the TRAC-IK tolerance on every axis (by Pinocchio, pin.log3)
    and lies inside the limits."""
    reached = pinocchio_pose(chain, q)
    assert np.abs(reached[:3, 3] - target[:3, 3]).max() <= DEFAULT_TOLERANCE
    assert np.abs(pin.log3(target[:3, :3] @ reached[:3, :3].T)).max() <= DEFAULT_TOLERANCE
    assert np.all(q >= chain.sample_lower) and np.all(q <= chain.sample_upper)
