"""Compiled serial-chain kinematics on motor coefficients (numba).

The motor products are those of :mod:`cgactl.chain.motor_algebra` (the geometric product of
G(4,1) restricted to motors and lines); here they run over a chain: the joint motors
``exp(-q G/2)`` (eq. 23), their accumulated product, the current joint lines (eq. 27) and the
Jacobians (eqs. 25-26).

Chain data are packed into one float64 array (see :func:`pack_chain`) so that a call from
Python crosses the numba boundary with few arguments.

numba's on-disk cache keys a compiled function by its own file, not by the functions it inlines
from other modules; the entry points are therefore built by :func:`_entry_points` as closures
over the SHA-256 of :mod:`cgactl.chain.motor_algebra` (a closure value is part of the key), so
a change there compiles them afresh instead of loading a stale version.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl.chain import motor_algebra
from cgactl.chain.motor_algebra import (
    FASTMATH,
    Motor,
    even_mul,
    map_line,
    motor_from_pose,
    motor_mul,
    motor_mul_joint,
    motor_reverse,
    motor_translation,
    rigid_map,
    sandwich_line,
    screw_term,
    write_pose,
    write_rigid,
)

__all__ = [
    "HELICAL",
    "JOINT_STRIDE",
    "PRISMATIC",
    "REVOLUTE",
    "Motor",
    "even_mul",
    "first_non_finite",
    "joint_lines_batch",
    "joint_motor",
    "kinematics_batch",
    "kinematics_one",
    "kinematics_packed",
    "map_line",
    "motor_from_pose",
    "motor_mul",
    "motor_mul_joint",
    "motor_reverse",
    "motor_translation",
    "pack_chain",
    "packed_size",
    "pose_batch",
    "pose_one",
    "rigid_map",
    "sandwich_line",
    "screw_term",
    "write_pose",
    "write_rigid",
]

FloatArray = NDArray[np.float64]

REVOLUTE = 0.0
PRISMATIC = 1.0
HELICAL = 2.0
# Layout of the packed chain array: [dof, (type, generator n1 n2 n3 m1 m2 m3) * dof,
#  home motor (8), end-effector point (3) and line (n, m) (6) in the tip frame]. A helical
#  joint's generator is its twist (n, m + h n), h its pitch [m/rad] = n·(m + h n).
JOINT_STRIDE = 7


def pack_chain(
    generators: FloatArray, types: FloatArray, home_motor: FloatArray, ee_point: FloatArray,
    ee_line: FloatArray,
) -> FloatArray:  # fmt: skip
    """Pack joint generators ``(dof, 6)`` (unit line (n, m) of a revolute joint, (0, d) of a
    prismatic one, twist (n, m + h n) of a helical one), joint types ``(dof,)`` (0 revolute,
    1 prismatic, 2 helical), the home motor (8) and the end-effector point (3) and line (6) in
    the tip frame into one array."""
    dof = generators.shape[0]
    joints = np.concatenate([types[:, None], generators], axis=1).ravel()
    return np.concatenate([[float(dof)], joints, home_motor, ee_point, ee_line])


@njit(cache=True, inline="always", fastmath=FASTMATH)
def joint_motor(
    kind: float, n1: float, n2: float, n3: float, m1: float, m2: float, m3: float, q: float
) -> Motor:  # pragma: no cover
    """``exp(-q G/2)`` of a joint generator G = (n, m): ``cos(q/2) - sin(q/2) G`` for a
    revolute joint (G its unit line), ``1 - ½ q G = 1 - ½ q d e∞`` for a prismatic joint
    (G = (0, d), G² = 0), and for a helical joint (G = (n, m + h n)) the screw motor
    ``(cos(q/2) - sin(q/2) L)(1 - ½ q h n e∞)`` (L = (n, m) its axis; the factors commute),
    the only joint motor with an e123∞ part."""
    if kind == PRISMATIC:
        h = -0.5 * q
        return (1.0, 0.0, 0.0, 0.0, h * m1, h * m2, h * m3, 0.0)
    c = math.cos(0.5 * q)
    s = -math.sin(0.5 * q)
    if kind == HELICAL:
        pitch = n1 * m1 + n2 * m2 + n3 * m3
        a1, a2, a3 = m1 - pitch * n1, m2 - pitch * n2, m3 - pitch * n3
        t = -0.5 * q * pitch
        return motor_mul(
            (c, s * n1, s * n2, s * n3, s * a1, s * a2, s * a3, 0.0),
            (1.0, 0.0, 0.0, 0.0, t * n1, t * n2, t * n3, 0.0),
        )
    return (c, s * n1, s * n2, s * n3, s * m1, s * m2, s * m3, 0.0)


@njit(cache=True, inline="always", fastmath=FASTMATH)
def read_motor(data: FloatArray, start: int) -> Motor:  # pragma: no cover
    return (
        data[start], data[start + 1], data[start + 2], data[start + 3],
        data[start + 4], data[start + 5], data[start + 6], data[start + 7],
    )  # fmt: skip


@njit(cache=True, fastmath=FASTMATH)
def first_non_finite(q: FloatArray) -> int:  # pragma: no cover - compiled
    """Flat index of the first NaN/inf entry of q, or -1."""
    flat = q.ravel()
    for i in range(flat.shape[0]):
        if not math.isfinite(flat[i]):
            return i
    return -1


@njit(cache=True, inline="always", fastmath=FASTMATH)
def chain_motor(data: FloatArray, q: FloatArray) -> Motor:  # pragma: no cover
    dof = int(data[0])
    acc = joint_motor(data[1], data[2], data[3], data[4], data[5], data[6], data[7], q[0])
    for j in range(1, dof):
        o = 1 + JOINT_STRIDE * j
        mj = joint_motor(
            data[o], data[o + 1], data[o + 2], data[o + 3], data[o + 4], data[o + 5],
            data[o + 6], q[j],
        )  # fmt: skip
        prev = acc
        acc = motor_mul_joint(prev, mj)
        if data[o] == HELICAL:
            acc = screw_term(acc, prev, mj[7])
    return acc


@njit(cache=True, inline="always", fastmath=FASTMATH)
def _kinematics(
    data: FloatArray, q: FloatArray, pose: FloatArray, point_line: FloatArray, J_L: FloatArray,
    J_xw: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """Forward and differential kinematics (eqs. 23-27) for one configuration.

    Writes ``pose (4, 4)``, ``point_line (9,)`` = (x', n, m), ``J_L (6, dof)`` and
    ``J_xw (6, dof)`` = [J_x; J_w]. The current joint lines L'_j = S_{j-1} L_j ~S_{j-1}
    (S_{j-1} = M_1…M_{j-1}) are built while the motor product is accumulated and parked in the
    columns of J_L. With L'_j = (a, b) and the end-effector point x' and line L' = (n, m):
    - J_x column = x'·L'_j = ½(x' L'_j - L'_j x'), Euclidean part a × x' + b (ERRATA: x' on
      the left; the other order gives -J);
    - J_L column = L' ×̄ L'_j = ½(L' L'_j - L'_j L'), Plücker part (a × n, a × m + b × n)
      (ERRATA: eq. 26 with the ½, on the six Plücker coordinates);
    - J_w column = a (zero for a prismatic joint, whose generator is (0, d)).
    """
    dof = int(data[0])
    for k in range(6):
        J_L[k, 0] = data[2 + k]  # L'_1 = L_1
    acc = joint_motor(data[1], data[2], data[3], data[4], data[5], data[6], data[7], q[0])
    for j in range(1, dof):
        o = 1 + JOINT_STRIDE * j
        lj = map_line(
            rigid_map(acc), data[o + 1], data[o + 2], data[o + 3], data[o + 4], data[o + 5],
            data[o + 6],
        )  # fmt: skip
        for k in range(6):
            J_L[k, j] = lj[k]
        mj = joint_motor(
            data[o], data[o + 1], data[o + 2], data[o + 3], data[o + 4], data[o + 5],
            data[o + 6], q[j],
        )  # fmt: skip
        prev = acc
        acc = motor_mul_joint(prev, mj)
        if data[o] == HELICAL:
            acc = screw_term(acc, prev, mj[7])
    base = 1 + JOINT_STRIDE * dof
    g = rigid_map(motor_mul(acc, read_motor(data, base)))  # M = M_1 … M_n M_home
    write_rigid(g, pose)
    p1, p2, p3 = data[base + 8], data[base + 9], data[base + 10]
    x = (
        g[0] * p1 + g[1] * p2 + g[2] * p3 + g[9],
        g[3] * p1 + g[4] * p2 + g[5] * p3 + g[10],
        g[6] * p1 + g[7] * p2 + g[8] * p3 + g[11],
    )  # x' = M up(p) ~M, as the rigid map of M applied to p
    h = base + 11
    ln = map_line(g, data[h], data[h + 1], data[h + 2], data[h + 3], data[h + 4], data[h + 5])
    for k in range(3):
        point_line[k] = x[k]
    for k in range(6):
        point_line[3 + k] = ln[k]
    n1, n2, n3, m1, m2, m3 = ln
    for j in range(dof):
        a1, a2, a3 = J_L[0, j], J_L[1, j], J_L[2, j]
        b1, b2, b3 = J_L[3, j], J_L[4, j], J_L[5, j]
        J_xw[0, j] = a2 * x[2] - a3 * x[1] + b1
        J_xw[1, j] = a3 * x[0] - a1 * x[2] + b2
        J_xw[2, j] = a1 * x[1] - a2 * x[0] + b3
        J_xw[3, j] = a1
        J_xw[4, j] = a2
        J_xw[5, j] = a3
        J_L[0, j] = a2 * n3 - a3 * n2
        J_L[1, j] = a3 * n1 - a1 * n3
        J_L[2, j] = a1 * n2 - a2 * n1
        J_L[3, j] = a2 * m3 - a3 * m2 + b2 * n3 - b3 * n2
        J_L[4, j] = a3 * m1 - a1 * m3 + b3 * n1 - b1 * n3
        J_L[5, j] = a1 * m2 - a2 * m1 + b1 * n2 - b2 * n1


def _entry_points(stamp: str) -> tuple[Any, ...]:
    """The compiled entry points, closures over ``stamp`` (see the module docstring)."""

    @njit(cache=True, fastmath=FASTMATH)
    def pose_one(data: FloatArray, q: FloatArray, pose: FloatArray) -> int:  # pragma: no cover
        """End-effector pose (eq. 23) for one configuration; returns the index of a non-finite q
        entry (nothing written) or -1."""
        _ = stamp  # part of numba's cache key (module docstring)
        dof = int(data[0])
        for j in range(dof):
            if not math.isfinite(q[j]):
                return j
        base = 1 + JOINT_STRIDE * dof
        write_pose(motor_mul(chain_motor(data, q), read_motor(data, base)), pose)
        return -1

    @njit(cache=True, fastmath=FASTMATH)
    def pose_batch(data: FloatArray, q: FloatArray, pose: FloatArray) -> int:  # pragma: no cover
        """:func:`pose_one` over the rows of q ``(N, dof)``; returns a flat bad index or -1."""
        _ = stamp  # part of numba's cache key (module docstring)
        bad = first_non_finite(q)
        if bad >= 0:
            return bad
        base = 1 + JOINT_STRIDE * int(data[0])
        home = read_motor(data, base)
        for i in range(q.shape[0]):
            write_pose(motor_mul(chain_motor(data, q[i]), home), pose[i])
        return -1

    @njit(cache=True, fastmath=FASTMATH)
    def kinematics_one(
        data: FloatArray, q: FloatArray, pose: FloatArray, point_line: FloatArray, J_L: FloatArray,
        J_xw: FloatArray,
    ) -> int:  # fmt: skip  # pragma: no cover - compiled
        """All outputs for one configuration; returns the index of a non-finite q entry or -1."""
        _ = stamp  # part of numba's cache key (module docstring)
        for j in range(q.shape[0]):
            if not math.isfinite(q[j]):
                return j
        _kinematics(data, q, pose, point_line, J_L, J_xw)
        return -1

    @njit(cache=True, fastmath=FASTMATH)
    def kinematics_batch(
        data: FloatArray, q: FloatArray, pose: FloatArray, point_line: FloatArray, J_L: FloatArray,
        J_xw: FloatArray,
    ) -> int:  # fmt: skip  # pragma: no cover - compiled
        """:func:`kinematics_one` over the rows of q ``(N, dof)`` in one compiled loop."""
        _ = stamp  # part of numba's cache key (module docstring)
        bad = first_non_finite(q)
        if bad >= 0:
            return bad
        for i in range(q.shape[0]):
            _kinematics(data, q[i], pose[i], point_line[i], J_L[i], J_xw[i])
        return -1

    @njit(cache=True, fastmath=FASTMATH)
    def joint_lines_batch(
        data: FloatArray, q: FloatArray, lines: FloatArray
    ) -> int:  # pragma: no cover
        """Current joint generators L'_j (eq. 27) ``(N, dof, 6)`` for q ``(N, dof)``."""
        _ = stamp  # part of numba's cache key (module docstring)
        bad = first_non_finite(q)
        if bad >= 0:
            return bad
        dof = int(data[0])
        for i in range(q.shape[0]):
            acc = (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            for j in range(dof):
                o = 1 + JOINT_STRIDE * j
                lj = map_line(
                    rigid_map(acc), data[o + 1], data[o + 2], data[o + 3], data[o + 4], data[o + 5],
                    data[o + 6],
                )  # fmt: skip
                for k in range(6):
                    lines[i, j, k] = lj[k]
                mj = joint_motor(
                    data[o], data[o + 1], data[o + 2], data[o + 3], data[o + 4], data[o + 5],
                    data[o + 6], q[i, j],
                )  # fmt: skip
                acc = motor_mul(acc, mj)
        return -1

    @njit(cache=True, fastmath=FASTMATH)
    def kinematics_packed(
        data: FloatArray, q: FloatArray, buffer: FloatArray
    ) -> int:  # pragma: no cover - compiled
        """:func:`kinematics_one` into one flat buffer of :func:`packed_size` entries: pose (16,
        row-major), point_line (9), J_xw (6·dof) = [J_x; J_w], J_L (6·dof), each row-major."""
        _ = stamp  # part of numba's cache key (module docstring)
        for j in range(q.shape[0]):
            if not math.isfinite(q[j]):
                return j
        dof = q.shape[0]
        split = 25 + 6 * dof
        J_L = buffer[split:].reshape((6, dof))
        J_xw = buffer[25:split].reshape((6, dof))
        _kinematics(data, q, buffer[:16].reshape((4, 4)), buffer[16:25], J_L, J_xw)
        return -1

    return (
        pose_one,
        pose_batch,
        kinematics_one,
        kinematics_batch,
        joint_lines_batch,
        kinematics_packed,
    )


#: SHA-256 of the motor algebra the entry points inline (part of their numba cache key).
ALGEBRA_STAMP = hashlib.sha256(Path(motor_algebra.__file__).read_bytes()).hexdigest()
(
    pose_one,
    pose_batch,
    kinematics_one,
    kinematics_batch,
    joint_lines_batch,
    kinematics_packed,
) = _entry_points(ALGEBRA_STAMP)


def packed_size(dof: int) -> int:
    """Length of the flat buffer of :func:`kinematics_packed` for ``dof`` joints."""
    return 25 + 12 * dof
