"""The compiled step of a :class:`~cgactl.control.tasks.TaskController` over a
:class:`~cgactl.SerialChain` (numba): what ``controller.step`` does in Python, in one call.

The chain's kinematics kernel, the carried tool point and line with their entity Jacobians
(:mod:`cgactl.chain.entity_jacobian`) when a task reads them, every task and monitor
(:mod:`.task_eval`), then the levels' solve and the diagnostics of
:func:`.stack_solve.solve_stack` (the same routine as the step over a kinematics feed).
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.linalg as linalg
import cgactl.control.compiled.stack_solve as stack_solve
import cgactl.control.compiled.task_eval as task_eval
import cgactl.control.compiled.task_layout as tl
from cgactl import basis, conformal, kernels
from cgactl.chain import entity_jacobian, motor_algebra
from cgactl.chain import kernels as ck
from cgactl.chain.entity_jacobian import entity_jacobian_one
from cgactl.chain.kernels import kinematics_one
from cgactl.control.compiled.linalg import finite_rows
from cgactl.control.compiled.stack_solve import solve_stack
from cgactl.control.tasks import products

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True)
def carry_entity(
    chain: FloatArray, q: FloatArray, home: FloatArray, x: FloatArray, dx: FloatArray,
    out: FloatArray,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """``out = [X' | dX'/dq]`` of the tip-frame entity ``home``."""
    entity_jacobian_one(chain, q, home, x, dx)
    for i in range(32):
        out[i, 0] = x[i]
        for j in range(q.shape[0]):
            out[i, 1 + j] = dx[i, j]


def _entry_point(stamp: str) -> Any:
    """The compiled step as a closure over ``stamp``: numba's on-disk cache keys a function by
    its own file and closure values, not by the functions it calls from other modules, so the
    SHA-256 of those modules is part of the key and a change there compiles the step afresh
    instead of loading a stale one (as :mod:`cgactl.chain.kernels` does)."""

    @njit(cache=True)
    def stack_step(
        chain: FloatArray, stack: FloatArray, rows: FloatArray, order: IntArray, starts: IntArray,
        measured: IntArray, homes: FloatArray, q: FloatArray, t: float, ref: FloatArray,
        mats: tuple[FloatArray, ...], cubes: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...],
        qdot: FloatArray, diag: FloatArray, want_diag: bool,
    ) -> int:  # fmt: skip  # pragma: no cover - compiled
        """q̇ [rad/s] into ``qdot``, every task's residual into ``mats[M_RES]``, e_p and e_o into
        ``vecs[V_E]`` and (``want_diag``) the diagnostics into ``diag`` (task_layout D_*). Rows of
        ``rows`` are the tasks then the monitors; ``order[starts[l]:starts[l+1]]`` are level l's
        tasks, ``measured`` the tasks of h (task measure), σ_min and the rank. Returns OK or a
        layout.FAIL_* code."""
        _ = stamp  # part of numba's cache key (see _entry_point)
        dof = q.shape[0]
        for j in range(dof):
            if not math.isfinite(q[j]):
                return lay.FAIL_Q
        pose, JL, Jxw = mats[tl.M_POSE], mats[tl.M_JL], mats[tl.M_JXW]
        pl = vecs[tl.V_PL]
        kinematics_one(chain, q, pose, pl, JL, Jxw)
        for k in range(9):
            if not math.isfinite(pl[k]):
                return lay.FAIL_KIN
        if not (finite_rows(Jxw, 3) and finite_rows(JL, 6)):
            return lay.FAIL_KIN
        if stack[tl.S_POINT] == 1.0:
            carry_entity(chain, q, homes[0], vecs[tl.V_X], mats[tl.M_DX], mats[tl.M_XS])
        if stack[tl.S_LINE] == 1.0:
            carry_entity(chain, q, homes[1], vecs[tl.V_L], mats[tl.M_DL], mats[tl.M_LS])
        # ---- every task and monitor (TaskController.velocity)
        code: int = task_eval.evaluate_rows(rows, q, t, ref, mats, cubes, vecs)
        if code != lay.OK:
            return code
        # ---- the levels' solve and the diagnostics (stack_solve.solve_stack)
        return solve_stack(stack, rows, order, starts, measured, ref, mats, cubes, vecs, qdot,
                           diag, want_diag)  # fmt: skip

    return stack_step


def source_stamp(*modules: ModuleType) -> str:
    """SHA-256 of the source files of ``modules``."""
    return hashlib.sha256(
        b"".join(Path(m.__file__).read_bytes() for m in modules if m.__file__)
    ).hexdigest()


#: SHA-256 of the modules the step calls into.
SOURCE_STAMP = task_eval.STAMP + source_stamp(stack_solve, linalg, products, kernels, ck,
                            motor_algebra, entity_jacobian, basis, conformal, lay, tl)  # fmt: skip
stack_step = _entry_point(SOURCE_STAMP)
