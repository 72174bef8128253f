"""Serial-chain kinematics by motors (paper section 5, eqs. 23-27, with ERRATA's signs).

Each joint j has a generator G_j at the home configuration: its unit line
``L_j = n1 e23 + n2 e31 + n3 e12 + m1 e1∞ + m2 e2∞ + m3 e3∞`` (Plücker ``(n, m)``, m = p × n)
for a revolute joint, ``(0, d)`` = d e∞ for a prismatic joint along the unit direction d, and
the twist ``(n, m + h n)`` (= L_j + h n e∞) for a helical joint of pitch h [m/rad]. The joint
motor is ``M_j = exp(-q_j G_j / 2)`` (``cos(q/2) - sin(q/2) L_j``, right-handed by +q;
``1 - ½ q d e∞`` for a prismatic joint; the screw motor ``(cos(q/2) - sin(q/2) L_j)(1 - ½ q h n
e∞)`` for a helical one) and the end effector moves by
``M(q) = M_1 … M_n M_home`` (eq. 23). Jacobians follow eqs. 25-27: J_x column ``x'·L'_j``,
J_L column ``L' ×̄ L'_j`` with ``L'_j = M_1…M_{j-1} L_j M̃_{j-1}…M̃_1``.

Two evaluations of the same algebra: the compiled fast path on motor coefficients
(:mod:`cgactl.chain.kernels`, used by ``pose``/``kinematics``) and the generic
:class:`~cgactl.Multivector` path (``motor``, ``carry``, ``position_jacobian_conformal``,
``multivector_kinematics``, and ``symbolic_*`` on casadi SX symbols).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cgactl.chain import kernels as ck
from cgactl.chain.coordinates import PinocchioMapped
from cgactl.chain.entity_jacobian import compiled as entity_jacobian_kernel
from cgactl.chain.entity_jacobian import entity_coefficients
from cgactl.chain.entry_points import compiled_kernels
from cgactl.chain.model_chain import ModelChain
from cgactl.chain.multivector_path import (
    joint_motor_multivector,
    null_vector_rows,
    stack_columns,
)
from cgactl.chain.result import ChainKinematics, PackedKinematics
from cgactl.chain.validation import end_effector_line, end_effector_point, unit_generator
from cgactl.conformal import up
from cgactl.entities.line import blades_to_plucker, plucker_multivector
from cgactl.errors import InvalidInputError, NonFiniteError, ShapeError
from cgactl.motors import motor_multivector, motor_to_matrix
from cgactl.multivector import Multivector
from cgactl.validation import bounds, ordered_bounds, real_array, rigid_transform

FloatArray = NDArray[np.float64]

#: Hook: the builder behind :meth:`SerialChain.from_pinocchio`
#: (:func:`cgactl.chain.from_pinocchio.chain_from_pinocchio`), set when :mod:`cgactl.chain`
#: imports that module (it builds SerialChains and the CoupledChains that wrap them, so it
#: builds on this module, not the other way round).
FROM_PINOCCHIO: list[Callable[..., ModelChain]] = []
_F64 = np.dtype(np.float64)
_TYPES = {"revolute": ck.REVOLUTE, "prismatic": ck.PRISMATIC, "helical": ck.HELICAL}


_new = object.__new__
_empty = np.empty
_ND = np.ndarray
_S44 = (4, 4)


class SerialChain(PinocchioMapped):
    """Kinematics of a serial chain from its home joint lines (see the module docstring).

    Args:
        lines_home: ``(dof, 6)`` Plücker ``(n, m)`` of each joint axis at q = 0 in the base
            frame; unit n [1], moment m = p × n [m] (ignored for a prismatic joint, which slides
            along n).
        joint_types: ``"revolute"``, ``"prismatic"`` or ``"helical"`` per joint.
        tip_home: ``(4, 4)`` base → tip pose at q = 0.
        joint_names: one name per joint.
        ee_point: end-effector point in the tip frame [m] (default its origin).
        ee_line: end-effector line ``(n, m)`` in the tip frame (default its z axis).
        lower: lower joint limits [rad or m] (default -inf).
        upper: upper joint limits [rad or m] (default +inf).
        pitch: ``(dof,)`` pitch h [m/rad] of each helical joint (translation h·q along its axis
            with the rotation q; 0 for the other joints).
    """

    def __init__(
        self,
        lines_home: Any,
        joint_types: Sequence[str],
        tip_home: Any,
        *,
        joint_names: Sequence[str],
        ee_point: Any = None,
        ee_line: Any = None,
        lower: Any = None,
        upper: Any = None,
        pitch: Any = None,
    ) -> None:
        lines = np.array(real_array(lines_home, "lines_home"))
        if lines.ndim != 2 or lines.shape[1] != 6 or lines.shape[0] == 0:
            raise ShapeError("lines_home", "(dof, 6) with dof >= 1", tuple(lines.shape))
        dof = lines.shape[0]
        if len(joint_types) != dof or len(joint_names) != dof:
            raise InvalidInputError(
                f"need one joint type and one joint name per line ({dof}), got "
                f"{len(joint_types)} types and {len(joint_names)} names"
            )
        kinds = np.empty(dof)
        generators = np.zeros((dof, 6))
        pitches = np.zeros(dof) if pitch is None else real_array(pitch, "pitch", (dof,))
        for j, (kind, line) in enumerate(zip(joint_types, lines, strict=True)):
            if kind not in _TYPES:
                raise InvalidInputError(
                    f"joint {joint_names[j]!r}: type {kind!r} is not one of {sorted(_TYPES)}"
                )
            if pitches[j] != 0.0 and kind != "helical":
                raise InvalidInputError(
                    f"joint {joint_names[j]!r}: a pitch is only for helical joints, not {kind}"
                )
            kinds[j] = _TYPES[kind]
            generators[j] = unit_generator(line, kind, str(joint_names[j]), float(pitches[j]))
        pose0 = rigid_transform(tip_home, "tip_home")
        point = np.zeros(3) if ee_point is None else end_effector_point(ee_point)
        tip_line = (
            np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
            if ee_line is None
            else end_effector_line(ee_line)
        )
        self.dof = dof
        self.joint_names: tuple[str, ...] = tuple(str(n) for n in joint_names)
        self.joint_types: tuple[str, ...] = tuple(joint_types)
        self.generators = generators
        self.pitch = pitches
        self.tip_home = pose0
        self.ee_point = point
        self.ee_line = tip_line
        self.lower = bounds(-np.inf if lower is None else lower, "lower limits", dof)
        self.upper = bounds(np.inf if upper is None else upper, "upper limits", dof)
        ordered_bounds(self.lower, self.upper, self.joint_names)
        home = ck.motor_from_pose(pose0)
        self._home = home
        self._data = ck.pack_chain(generators, kinds, np.array(home), point, tip_line)
        self._shape = (dof,)
        kernels = compiled_kernels()
        self._pose_one = kernels["pose_one"]
        self._pose_batch = kernels["pose_batch"]
        self._kin_batch = kernels["kin_batch"]
        self._kin_packed = kernels["kin_packed"]
        self._packed_size = ck.packed_size(dof)
        self._lines_batch = kernels["lines_batch"]
        self.pinocchio_map: Any = None  # set by from_pinocchio (see cgactl.chain.from_pinocchio)

    @classmethod
    def from_pinocchio(
        cls, model: Any, tip_frame: str, base_frame: str | None = None, **options: Any
    ) -> ModelChain:
        """Chain from a Pinocchio model, base frame (default the root) → tip frame: a
        SerialChain, or a :class:`~cgactl.chain.coupled.CoupledChain` when a mimic joint is on
        the path. Options: ``tip_type``/``base_type`` (frame types for names that several
        frames share), ``ee_point``, ``ee_line``.

        See :func:`cgactl.chain.from_pinocchio.chain_from_pinocchio` (imports pinocchio)."""
        return FROM_PINOCCHIO[-1](model, tip_frame, base_frame, **options)

    # ----------------------------------------------------------------- fast path
    @property
    def packed(self) -> FloatArray:
        """The packed chain array the compiled kernels read (the same object for the chain's
        life: do not write into it)."""
        return self._data

    def _q(self, q: Any) -> FloatArray:
        """q as a float64 array of shape (dof,) or (N, dof) (finiteness is checked in the
        compiled kernels before they compute anything)."""
        arr = real_array(q, "q", finite=False)
        if arr.ndim not in (1, 2) or arr.shape[-1] != self.dof:
            raise ShapeError("q", f"({self.dof},) or (N, {self.dof})", tuple(arr.shape))
        return arr

    def pose(self, q: Any, out: FloatArray | None = None) -> FloatArray:
        """``(…, 4, 4)`` base → tip pose at q ``(dof,)`` or ``(N, dof)`` [rad, m] (eq. 23).

        ``out``: optional C-contiguous float64 array of that shape, overwritten and returned."""
        if type(q) is not _ND or q.shape != self._shape or q.dtype is not _F64:
            q = self._q(q)
        one = q.ndim == 1
        if out is None:
            out = _empty(_S44 if one else (q.shape[0], 4, 4))
        elif (
            type(out) is not _ND
            or out.shape != ((4, 4) if one else (q.shape[0], 4, 4))
            or out.dtype is not _F64
            or not out.flags.c_contiguous
        ):
            raise ShapeError("out", "C-contiguous float64 (…, 4, 4)", getattr(out, "shape", "?"))
        kernel = self._pose_one if one else self._pose_batch
        bad = kernel(self._data, q, out)
        if bad >= 0:
            raise NonFiniteError("q", np.unravel_index(bad, q.shape), "before any computation")
        return out

    def kinematics(self, q: Any, out: ChainKinematics | None = None) -> ChainKinematics:
        """Pose, end-effector point and line, J_x, J_L and J_w at q ``(dof,)`` or ``(N, dof)``
        in one compiled call (eqs. 23-27).

        One configuration gives a :class:`~cgactl.chain.result.PackedKinematics` (six views of
        one buffer of its own: results of several calls never alias). ``out``: a result of an
        earlier call of this chain for as many configurations, overwritten in place and
        returned (like Pinocchio's ``Data``), which saves the allocation."""
        if type(q) is not _ND or q.shape != self._shape or q.dtype is not _F64:
            q = self._q(q)
            if q.ndim == 2:
                return self._kinematics_batch(q, out)
        buffer: Any
        if out is None:
            buffer = _empty(self._packed_size)
            out = _new(PackedKinematics)
            d = out.__dict__
            d["_packed"] = buffer
            d["_owner"] = self._data
        else:
            d = out.__dict__
            buffer = d.get("_packed")
            if buffer is None or d["_owner"] is not self._data:
                raise InvalidInputError(
                    "out must be a ChainKinematics returned by this chain's kinematics() for "
                    "one configuration"
                )
        bad = self._kin_packed(self._data, q, buffer)
        if bad >= 0:
            raise NonFiniteError("q", (bad,), "before any computation")
        return out

    def _kinematics_batch(self, q: FloatArray, out: ChainKinematics | None) -> ChainKinematics:
        """:meth:`kinematics` for q ``(N, dof)``."""
        if out is None:
            out = self._allocate(q.shape[:-1])
        d = out.__dict__
        tag = d.get("_buffers")
        if tag is None or tag[0] is not self or tag[1].shape[:-1] != q.shape[:-1]:
            raise InvalidInputError(
                "out must be a ChainKinematics returned by this chain's kinematics() for the "
                "same number of configurations"
            )
        bad = self._kin_batch(self._data, q, d["pose"], tag[1], d["J_L"], tag[2])
        if bad >= 0:
            raise NonFiniteError("q", np.unravel_index(bad, q.shape), "before any computation")
        return out

    def _allocate(self, lead: tuple[int, ...]) -> ChainKinematics:
        """Uninitialised batch result (dataclass filled without __init__); position and line
        view one (N, 9) array, J_x and J_w one (N, 6, dof); ``_buffers`` serves out=."""
        result = _new(ChainKinematics)
        d = result.__dict__
        point_line = _empty((*lead, 9))
        J_xw = _empty((*lead, 6, self.dof))
        d["pose"] = _empty((*lead, 4, 4))
        d["position"] = point_line[..., :3]
        d["line"] = point_line[..., 3:]
        d["J_x"] = J_xw[..., :3, :]
        d["J_L"] = _empty((*lead, 6, self.dof))
        d["J_w"] = J_xw[..., 3:, :]
        d["_buffers"] = (self, point_line, J_xw)
        return result

    def position_jacobian(self, q: Any) -> FloatArray:
        """``(…, 3, dof)`` d x'/d q (Euclidean rows of x'·L'_j, eq. 25)."""
        return self.kinematics(q).J_x

    def line_jacobian(self, q: Any) -> FloatArray:
        """``(…, 6, dof)`` d(n, m)/d q of the end-effector line (L' ×̄ L'_j, eq. 26)."""
        return self.kinematics(q).J_L

    def joint_lines(self, q: Any) -> FloatArray:
        """``(…, dof, 6)`` current joint generators L'_j (eq. 27) as Plücker ``(n, m)``:
        the joint's line for a revolute joint, ``(0, d')`` for a prismatic one, the twist
        ``(n', m' + h n')`` for a helical one."""
        q = self._q(q)
        batch = q if q.ndim == 2 else q[None, :]
        lines = np.empty((batch.shape[0], self.dof, 6))
        bad = self._lines_batch(self._data, batch, lines)
        if bad >= 0:
            raise NonFiniteError("q", np.unravel_index(bad, q.shape), "before any computation")
        return lines if q.ndim == 2 else lines[0]

    def entity_jacobian(self, entity: Any, q: Any) -> FloatArray:
        """``(32, dof)`` derivative of the coefficients of ``carry(entity, q)`` (order
        ``cgactl.basis.BLADE_NAMES``): column j is the commutator ``X' ×̄ L'_j`` of the carried
        entity with the current joint generator (:mod:`cgactl.chain.entity_jacobian`).

        ``entity``: a :class:`~cgactl.Multivector` or 32 coefficients, in the tip frame."""
        return self.carry_and_jacobian(entity, q)[1]

    def carry_and_jacobian(self, entity: Any, q: Any) -> tuple[FloatArray, FloatArray]:
        """``(X', dX'/dq)``: the carried entity's 32 coefficients and its ``(32, dof)``
        Jacobian in one compiled call (see :meth:`entity_jacobian`)."""
        coefficients = entity_coefficients(entity)
        if type(q) is not _ND or q.shape != self._shape or q.dtype is not _F64:
            q = real_array(q, "q", self._shape, expected=f"({self.dof},)", finite=False)
        carried = _empty(32)
        jac = _empty((32, self.dof))
        bad = entity_jacobian_kernel()(self._data, np.ascontiguousarray(q), coefficients,
                                    carried, jac)  # fmt: skip
        if bad >= 0:
            raise NonFiniteError("q", bad, "before any computation")
        return carried, jac

    # ----------------------------------------------------------------- Multivector path
    def _check_one(self, q: Any) -> Any:
        """One configuration: a float64 (dof,) array, or an object array / casadi SX column
        of symbols (returned as an object array)."""
        if type(q).__module__.startswith("casadi"):
            if q.shape not in ((self.dof, 1), (1, self.dof)):
                raise ShapeError("q", f"({self.dof},)", tuple(q.shape))
            arr = np.empty(self.dof, dtype=object)
            for j in range(self.dof):
                arr[j] = q[j]
            return arr
        arr = np.asarray(q)
        if arr.shape != self._shape:
            raise ShapeError("q", f"({self.dof},)", tuple(arr.shape))
        if arr.dtype == object:
            return arr
        return real_array(arr, "q", self._shape)

    def _chain_motors(self, q: Any) -> list[Multivector]:
        """Partial products S_0 = 1, S_j = M_1 … M_j as Multivectors."""
        qv = self._check_one(q)
        partial = [Multivector.scalar(1.0)]
        for j in range(self.dof):
            mj = joint_motor_multivector(
                self.generators[j], self.joint_types[j], qv[j], float(self.pitch[j])
            )
            partial.append(partial[-1] * mj)
        return partial

    def motor(self, q: Any) -> Multivector:
        """End-effector motor ``M_1 … M_n M_home`` (eq. 23); q may hold casadi symbols."""
        return self._chain_motors(q)[-1] * motor_multivector(self._home)

    def carry(self, entity: Multivector, q: Any) -> Multivector:
        """``M X M̃``: a point, line, plane, circle or sphere given in the tip frame, carried by
        the end effector at q into the base frame (eq. 23)."""
        if not isinstance(entity, Multivector):
            raise InvalidInputError(f"entity must be a Multivector, got {type(entity).__name__}")
        return self.motor(q).sandwich(entity)

    def joint_lines_multivector(self, q: Any) -> list[Multivector]:
        """Current joint generators L'_j = S_{j-1} L_j S̃_{j-1} (eq. 27) as Multivectors."""
        partial = self._chain_motors(q)
        return [partial[j].sandwich(plucker_multivector(self.generators[j])) for j in
                range(self.dof)]  # fmt: skip

    def _point_and_line(self, q: Any) -> tuple[Multivector, Multivector, list[Multivector]]:
        motor = self.motor(q)
        point = motor.sandwich(up(self.ee_point))
        line = motor.sandwich(plucker_multivector(self.ee_line))
        return point, line, self.joint_lines_multivector(q)

    def position_jacobian_conformal(self, q: Any) -> Any:
        """``(5, dof)`` columns x'·L'_j = ½(x' L'_j - L'_j x') (eq. 25) on the rows
        (e1, e2, e3, e∞, e0): d x'/d q, then x'·(d x'/d q), then the identically zero e0 row."""
        point, _, lines = self._point_and_line(q)
        columns = [(point * lj - lj * point) * 0.5 for lj in lines]
        return stack_columns([null_vector_rows(c) for c in columns])

    def multivector_kinematics(self, q: Any) -> ChainKinematics:
        """:meth:`kinematics` at one configuration computed by generic Multivector products."""
        point, line, lines = self._point_and_line(q)
        x = np.array(point.coefficients[1:4] / -(point.coefficients[4] - point.coefficients[5]))
        J_x = np.array([(point * lj - lj * point).coefficients[1:4] * 0.5 for lj in lines]).T
        J_L = np.array([blades_to_plucker(line.commutator(lj).coefficients) for lj in lines]).T
        J_w = np.array([blades_to_plucker(lj.coefficients)[:3] for lj in lines]).T
        pose = motor_to_matrix(self.motor(q))
        tool_line = np.array(blades_to_plucker(line.coefficients), dtype=float)
        return ChainKinematics(pose, x.astype(np.float64), tool_line, J_x.astype(float),
                               J_L.astype(float), J_w.astype(float))  # fmt: skip

    def symbolic_point(self, q: Any) -> Any:
        """End-effector point x' as a ``(3,)`` object array of casadi expressions of q."""
        point = self.motor(q).sandwich(up(self.ee_point))
        c = point.coefficients
        weight = -(c[4] - c[5])  # -x'·e∞
        out = np.empty(3, dtype=object)
        for k in range(3):
            out[k] = c[1 + k] / weight
        return out

    def symbolic_line(self, q: Any) -> Any:
        """End-effector line L' = M L M̃ as ``(6,)`` Plücker object array of expressions of q."""
        return blades_to_plucker(
            self.motor(q).sandwich(plucker_multivector(self.ee_line)).coefficients
        )

    def __repr__(self) -> str:
        joints = ", ".join(
            f"{n}:{t[0]}" for n, t in zip(self.joint_names, self.joint_types, strict=True)
        )
        return f"SerialChain(dof={self.dof}, joints=[{joints}])"
