"""Benchmark chains built from :mod:`studies.ik_benchmark.arms`: a reduced Pinocchio model per
arm (every joint off the chain locked), its :class:`cgactl.SerialChain`, the sampling limits of
the protocol and Pinocchio forward kinematics, the reference every method is judged by.

Two operational frames, ``ik_base`` and ``ik_tip``, are added at the arm's BODY frames (found
by name and type), so that the chain is built from unique frame names even on models that repeat
a name (z1's ``gripperStator``, so100's ``gripper``); then the frames with a repeated name are
renamed ``<name>#<type>``, because Pinocchio's ``buildReducedModel`` refuses repeated names.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.chain.from_pinocchio import chain_path, frame_id
from cgactl.chain.serial_chain import SerialChain
from cgactl.errors import FrameNotFoundError, InvalidInputError, UnknownNameError
from cgactl.studies.ik_benchmark.arms import ARMS, ArmSpec

FloatArray = NDArray[np.float64]
BASE_FRAME = "ik_base"
TIP_FRAME = "ik_tip"


def arm_names() -> list[str]:
    """Every benchmark chain name, in table order."""
    return [arm.name for arm in ARMS]


def arm_spec(name: str) -> ArmSpec:
    """The :class:`ArmSpec` called ``name`` (UnknownNameError listing the valid names)."""
    for arm in ARMS:
        if arm.name == name:
            return arm
    raise UnknownNameError("robot", name, arm_names())


@dataclass(frozen=True, eq=False)
class IKChain:
    """A benchmark chain, ready for every method.

    Attributes:
        name: chain name; ``robot`` the model it came from.
        model: reduced Pinocchio model (only the chain's joints move; base frame fixed).
        chain: the :class:`cgactl.SerialChain` ``ik_base`` → ``ik_tip``.
        lower, upper: ``(dof,)`` joint limits of the solvers [rad or m] (±inf: continuous).
        sample_lower, sample_upper: ``(dof,)`` the protocol's sampling box (continuous joints
            in [-π, π]); ``mid`` = its centre, the fixed seed.
    """

    name: str
    robot: str
    model: Any
    chain: SerialChain
    lower: FloatArray
    upper: FloatArray
    sample_lower: FloatArray
    sample_upper: FloatArray

    @property
    def dof(self) -> int:
        return int(self.chain.dof)

    @property
    def mid(self) -> FloatArray:
        """Mid-range seed configuration (TRAC-IK's)."""
        return np.asarray(0.5 * (self.sample_lower + self.sample_upper))

    @functools.cached_property
    def _fk(self) -> tuple[Any, Any, int, Any]:
        import pinocchio as pin

        data = self.model.createData()
        tip = frame_id(self.model, TIP_FRAME)
        pin.framesForwardKinematics(self.model, data, pin.neutral(self.model))
        base_inv = data.oMf[frame_id(self.model, BASE_FRAME)].inverse()
        return pin, data, tip, base_inv

    def reference_pose(self, q: Any) -> FloatArray:
        """Base → tip 4×4 pose at chain coordinates q by Pinocchio (frame placements)."""
        pin, data, tip, base_inv = self._fk
        pin.framesForwardKinematics(self.model, data, self.chain.to_pinocchio_q(q))
        return np.ascontiguousarray((base_inv * data.oMf[tip]).homogeneous)


def _source_model(spec: ArmSpec) -> Any:
    import pinocchio as pin

    kind, _, where = spec.model.partition(":")
    if kind == "robots":
        from cgactl import robots

        return robots.load(where).model.copy()
    from cgactl.robots.erd import robots_dir

    return pin.buildModelFromUrdf(str(robots_dir() / where))


def _body_frame(model: Any, name: str) -> int:
    import pinocchio as pin

    for k, frame in enumerate(model.frames):
        if frame.name == name and frame.type == pin.FrameType.BODY:
            return k
    raise FrameNotFoundError(name, sorted({f.name for f in model.frames}))


def _rename_repeated_frames(model: Any) -> None:
    """Rename ``<name>#<type>`` every non-JOINT frame whose name another frame or a joint also
    has: Pinocchio's buildReducedModel refuses repeated names, and a locked joint becomes a
    frame of its own name."""
    names = [f.name for f in model.frames]
    joints = set(model.names)
    for k, frame in enumerate(model.frames):
        if str(frame.type) != "JOINT" and (names.count(frame.name) > 1 or frame.name in joints):
            renamed = frame.copy()
            renamed.name = f"{frame.name}#{frame.type}"
            model.frames[k] = renamed


def _add_frame(model: Any, name: str, at: int) -> None:
    import pinocchio as pin

    frame = model.frames[at]
    model.addFrame(pin.Frame(name, frame.parentJoint, at, frame.placement, pin.FrameType.OP_FRAME))


@functools.cache
def load_chain(name: str) -> IKChain:
    """The benchmark chain called ``name`` (built once per process)."""
    import pinocchio as pin

    spec = arm_spec(name)
    model = _source_model(spec)
    _add_frame(model, BASE_FRAME, _body_frame(model, spec.base))
    _add_frame(model, TIP_FRAME, _body_frame(model, spec.tip))
    _rename_repeated_frames(model)
    keep = {j.joint_id for j in chain_path(model, TIP_FRAME, BASE_FRAME).joints}
    locked = [j for j in range(1, model.njoints) if j not in keep]
    reduced = pin.buildReducedModel(model, locked, pin.neutral(model)) if locked else model
    chain = SerialChain.from_pinocchio(reduced, TIP_FRAME, BASE_FRAME)
    if not isinstance(chain, SerialChain):  # a mimic joint on the path: not a serial chain
        raise InvalidInputError(f"benchmark chain {name!r} has coupled joints: {chain!r}")
    lower, upper = chain.lower.copy(), chain.upper.copy()
    continuous = np.isinf(lower) & np.isinf(upper)
    sample_lower = np.where(continuous, -math.pi, lower)
    sample_upper = np.where(continuous, math.pi, upper)
    return IKChain(name, spec.model, reduced, chain, lower, upper, sample_lower, sample_upper)
