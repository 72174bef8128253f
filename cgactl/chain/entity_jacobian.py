"""The derivative of any carried entity with respect to the joints: ``d(M X M̃)/dq`` (compiled).

For the chain motor ``M = M_1(q_1) … M_n(q_n) M_home`` with ``M_j = exp(-q_j G_j / 2)``,
``dM/dq_j = -½ L'_j M`` where ``L'_j = S_{j-1} G_j S̃_{j-1}`` is the current joint generator
(eq. 27; S_{j-1} = M_1…M_{j-1}). So for any entity X given in the tip frame,

    d(M X M̃)/dq_j = ½ (X' L'_j − L'_j X') = X' ×̄ L'_j,        X' = M X M̃,

the commutator of the carried entity with the current joint generator: for a point its e1..e3
rows are J_x (eq. 25), for a line its Plücker rows are J_L (eq. 26). Nothing here depends on the
joint type: a revolute generator is its unit line (n, m), a prismatic one (0, d), and a screw
with pitch h (ω, p × ω + h ω) — any generator whose two parts commute, so that
``d exp(-qG/2)/dq = -½ G exp(-qG/2)`` — goes through the same formula.

The kernel reads the packed chain of :mod:`cgactl.chain.kernels` through its own building
blocks (:func:`~cgactl.chain.kernels.joint_lines_batch` for L'_j and the chain motor product),
and runs the geometric product tables of :mod:`cgactl.basis` restricted to the motor
subalgebra's blades on the 32 coefficients of the entity, so it serves points, lines, planes,
spheres, circles and point pairs alike.
"""

from __future__ import annotations

import functools
import hashlib
import math
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cgactl import basis
from cgactl.basis import NAME_TO_INDEX, TABLES
from cgactl.chain import kernels as ck
from cgactl.chain import motor_algebra
from cgactl.errors import InvalidInputError
from cgactl.kernel_entry import entry_point
from cgactl.multivector import Multivector
from cgactl.validation import real_array

FloatArray = NDArray[np.float64]

# Blades of the motor subalgebra (1, e23, e31, e12, e1∞, e2∞, e3∞, e123∞) in the e1..e5 basis:
# slot k of a motor 8-tuple adds sign × value to each listed blade (e_i∞ = e_i4 + e_i5). A joint
# generator (n, m) fills slots 1..6.
_SLOTS = (
    (("1", 1.0),),
    (("e23", 1.0),),
    (("e13", -1.0),),
    (("e12", 1.0),),
    (("e14", 1.0), ("e15", 1.0)),
    (("e24", 1.0), ("e25", 1.0)),
    (("e34", 1.0), ("e35", 1.0)),
    (("e1234", 1.0), ("e1235", 1.0)),
)
_BLADE = np.array([NAME_TO_INDEX[n] for slot in _SLOTS for n, _ in slot], dtype=np.int64)
_SLOT = np.array([k for k, slot in enumerate(_SLOTS) for _ in slot], dtype=np.int64)
_SIGN = np.array([v for slot in _SLOTS for _, v in slot])
_REVERSE_SIGN = np.array([1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, 1.0])
_GP_INDEX, _GP_SIGN = TABLES["gp"]
# gp restricted to a motor-subalgebra blade on the left / right, and the commutator
# ½(X G − G X) with a generator blade G on the right, for every blade of X: ``[b, i]``.
_LEFT_INDEX = np.ascontiguousarray(_GP_INDEX[_BLADE, :])
_LEFT_SIGN = np.ascontiguousarray(_GP_SIGN[_BLADE, :])
_RIGHT_INDEX = np.ascontiguousarray(_GP_INDEX[:, _BLADE].T)
_RIGHT_SIGN = np.ascontiguousarray(_GP_SIGN[:, _BLADE].T)
_COMMUTATOR_SIGN = np.ascontiguousarray(0.5 * (_GP_SIGN[:, _BLADE] - _GP_SIGN[_BLADE, :].T).T)


@njit(cache=True, inline="always")
def _motor_times(
    m: Any, x: FloatArray, reverse: bool, motor_left: bool
) -> FloatArray:  # pragma: no cover - compiled
    """``M X`` (motor_left) or ``X M`` with M a motor 8-tuple (or its reverse)."""
    out = np.zeros(32)
    for b in range(_BLADE.shape[0]):
        k = _SLOT[b]
        value = _SIGN[b] * m[k] * (_REVERSE_SIGN[k] if reverse else 1.0)
        if value == 0.0:
            continue
        for i in range(32):
            xi = x[i]
            if xi != 0.0:
                if motor_left:
                    out[_LEFT_INDEX[b, i]] += _LEFT_SIGN[b, i] * value * xi
                else:
                    out[_RIGHT_INDEX[b, i]] += _RIGHT_SIGN[b, i] * xi * value
    return out


def _kernel(stamp: str) -> Any:
    """The compiled kernel, as a closure over ``stamp``: numba's on-disk cache keys a function
    by its own file and bytecode (and closure values), not by the functions it inlines from
    other modules, so the SHA-256 of those modules (the chain kernels, the product tables) is
    part of the key and a change there compiles this kernel afresh instead of loading a stale
    one."""

    @njit(cache=True)
    def entity_jacobian_one(
        data: FloatArray, q: FloatArray, entity: FloatArray, carried: FloatArray, jac: FloatArray
    ) -> int:  # pragma: no cover - compiled
        """Write ``X' = M X M̃`` (32,) and ``dX'/dq`` (32, dof) for one configuration q.

        Returns the index of a non-finite q entry (nothing written) or -1."""
        _ = stamp  # part of numba's cache key (see _kernel)
        dof = int(data[0])
        for j in range(dof):
            if not np.isfinite(q[j]):
                return j
        lines = np.empty((1, dof, 6))
        ck.joint_lines_batch(data, q.reshape((1, dof)), lines)
        base = 1 + ck.JOINT_STRIDE * dof
        motor = ck.motor_mul(ck.chain_motor(data, q), ck.read_motor(data, base))
        x = _motor_times(motor, _motor_times(motor, entity, False, True), True, False)
        nonzero = np.empty(32, dtype=np.int64)
        count = 0
        for k in range(32):
            carried[k] = x[k]
            if x[k] != 0.0:
                nonzero[count] = k
                count += 1
            for j in range(dof):
                jac[k, j] = 0.0
        for j in range(dof):
            for b in range(1, 10):  # the generator's blades: slots 1..6
                value = _SIGN[b] * lines[0, j, _SLOT[b] - 1]
                if value == 0.0:
                    continue
                for n in range(count):
                    i = nonzero[n]
                    jac[_RIGHT_INDEX[b, i], j] += _COMMUTATOR_SIGN[b, i] * x[i] * value
        return -1

    return entity_jacobian_one


#: SHA-256 of the source this kernel inlines or freezes (cgactl/chain/kernels.py and
#: motor_algebra.py, cgactl/basis.py).
SOURCE_STAMP = hashlib.sha256(
    b"".join(
        Path(module.__file__).read_bytes()
        for module in (ck, motor_algebra, basis)
        if module.__file__
    )
).hexdigest()
entity_jacobian_one = _kernel(SOURCE_STAMP)


_SIG = "int64(float64[::1], float64[::1], float64[::1], float64[::1], float64[:, ::1])"


@functools.cache
def compiled() -> Any:
    """The kernel compiled for its one signature (or loaded from numba's cache)."""
    return entry_point(entity_jacobian_one, _SIG)


def entity_coefficients(entity: Any) -> FloatArray:
    """The 32 float64 coefficients of a numeric Multivector or of a (32,) array (finite)."""
    if isinstance(entity, Multivector):
        if entity.is_symbolic:
            raise InvalidInputError("entity has symbolic coefficients; entity_jacobian is numeric")
        entity = entity.coefficients
    fast = type(entity) is np.ndarray and entity.dtype == np.float64 and entity.shape == (32,)
    if fast and entity.flags.c_contiguous and math.isfinite(float(entity.sum())):
        checked: FloatArray = entity
        return checked
    arr = real_array(entity, "entity", (32,), expected="(32,) blade coefficients")
    return np.ascontiguousarray(arr)
