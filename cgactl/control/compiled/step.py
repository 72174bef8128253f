"""The compiled control step of :class:`~cgactl.control.TrackingController` with a
:class:`~cgactl.control.TaskLaw` over a :class:`~cgactl.SerialChain` (numba).

One call does what ``controller.step`` does in Python: the chain's kinematics kernel, the
errors e_p = x'_p − x_ref and e_o (eq. 38, direction or line mode), the task velocities
``feed-forward − K e``, the task rows of the combination, h and the adaptive damping α
(eq. 43), the stacked or priority solve and the diagnostics (V_p, V_o, α, h, manipulability,
σ_min and condition of the independent rows). Arrays come from :func:`.layout.workspace`; the law's
numbers from :mod:`.layout`; :func:`flat_law_step` is :func:`law_step` on arrays held in one
buffer (:mod:`.views`). :func:`law_on_kinematics` is everything after the kinematics,
for kinematics a provider wrote into the workspace (:mod:`.feed`). A non-zero return code
says what failed (see ``layout.FAIL_*``); the caller then replays the step on the Python
path, which raises the specific error.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.views as views
from cgactl.chain.kernels import kinematics_one
from cgactl.control.compiled.linalg import (
    manipulability,
    pinv,
    pinv_warm,
    sigma_range,
    singular_values,
)

FloatArray = NDArray[np.float64]


@njit(cache=True)
def _tangent_rows(n1: float, n2: float, n3: float, B: FloatArray) -> None:  # pragma: no cover
    """``B[:3]``, ``B[3:]``: the orthonormal basis b1, b2 of the plane ⟂ n (law.tangent_basis)."""
    a1, a2, a3 = (1.0, 0.0, 0.0) if abs(n1) < 0.9 else (0.0, 1.0, 0.0)
    d = a1 * n1 + a2 * n2 + a3 * n3
    b1, b2, b3 = a1 - d * n1, a2 - d * n2, a3 - d * n3
    norm = math.sqrt(b1 * b1 + b2 * b2 + b3 * b3)
    b1, b2, b3 = b1 / norm, b2 / norm, b3 / norm
    B[0], B[1], B[2] = b1, b2, b3
    B[3], B[4], B[5] = n2 * b3 - n3 * b2, n3 * b1 - n1 * b3, n1 * b2 - n2 * b1


@njit(cache=True)
def _finite(A: FloatArray, rows: int) -> bool:  # pragma: no cover
    for i in range(rows):
        for j in range(A.shape[1]):
            if not math.isfinite(A[i, j]):
                return False
    return True


@njit(cache=True)
def task_rows(
    law: FloatArray, ref: FloatArray, pl: FloatArray, JL: FloatArray, Jxw: FloatArray,
    e: FloatArray, rate: FloatArray, v: FloatArray, B: FloatArray, J: FloatArray,
    Jind: FloatArray, full_J: bool,
) -> tuple[float, float, int, int, int]:  # fmt: skip  # pragma: no cover - compiled
    """The task of ``law.TaskLaw.task`` on the tool point and line ``pl``: errors ``e``,
    task velocities ``v`` (the feed-forward ``rate`` minus the gains times the errors), the
    rows J = [J_x; J_o] (written in line mode or with ``full_J``) and the independent rows
    ``Jind`` of the combination. Returns (V_p, V_o) before the ½, and (m, ni, row0): the
    combination's rows in J, its independent rows and its first row in J."""
    dof = JL.shape[1]
    line_mode = law[lay.L_MODE] == 1.0
    combination = law[lay.L_COMB]
    # ---- errors and task velocities (law.TaskLaw.task)
    x1, x2, x3 = ref[lay.R_POS], ref[lay.R_POS + 1], ref[lay.R_POS + 2]
    u1, u2, u3 = ref[lay.R_VEL], ref[lay.R_VEL + 1], ref[lay.R_VEL + 2]
    r1, r2, r3 = ref[lay.R_DIR], ref[lay.R_DIR + 1], ref[lay.R_DIR + 2]
    w1, w2, w3 = ref[lay.R_RATE], ref[lay.R_RATE + 1], ref[lay.R_RATE + 2]
    n_o = 6 if line_mode else 3
    for k in range(3):
        e[k] = pl[k] - ref[lay.R_POS + k]
        e[3 + k] = pl[3 + k] - ref[lay.R_DIR + k]
        rate[k] = ref[lay.R_RATE + k]
    if line_mode:  # L_ref = (n_ref, x_ref × n_ref), its rate (ṅ, ẋ × n + x × ṅ)
        e[6] = pl[6] - (x2 * r3 - x3 * r2)
        e[7] = pl[7] - (x3 * r1 - x1 * r3)
        e[8] = pl[8] - (x1 * r2 - x2 * r1)
        rate[3] = (u2 * r3 - u3 * r2) + (x2 * w3 - x3 * w2)
        rate[4] = (u3 * r1 - u1 * r3) + (x3 * w1 - x1 * w3)
        rate[5] = (u1 * r2 - u2 * r1) + (x1 * w2 - x2 * w1)
    V_p = 0.0
    V_o = 0.0
    for k in range(3):
        v[k] = ref[lay.R_VEL + k] - law[lay.L_K1 + k] * e[k]
        V_p += e[k] * e[k]
    for k in range(n_o):
        v[3 + k] = rate[k] - law[lay.L_K2 + k] * e[3 + k]
        V_o += e[3 + k] * e[3 + k]
    # ---- task rows: J = [J_x; J_o] (by combination), Jind = independent rows
    _tangent_rows(pl[3], pl[4], pl[5], B)
    if combination == lay.POSITION:
        m, ni, row0 = 3, 3, 0
    elif combination == lay.ORIENTATION:
        m, ni, row0 = n_o, (4 if line_mode else 2), 3
    else:
        m, ni, row0 = 3 + n_o, 5, 0
    for j in range(dof):
        if full_J or line_mode:
            for k in range(3):
                J[k, j] = Jxw[k, j]
            for k in range(n_o):
                J[3 + k, j] = JL[k, j]
        d1 = B[0] * JL[0, j] + B[1] * JL[1, j] + B[2] * JL[2, j]
        d2 = B[3] * JL[0, j] + B[4] * JL[1, j] + B[5] * JL[2, j]
        if combination == lay.POSITION:
            for k in range(3):
                Jind[k, j] = Jxw[k, j]
        elif combination == lay.ORIENTATION:
            Jind[0, j], Jind[1, j] = d1, d2
            if line_mode:  # closest point c = n × m moves ⟂ n: J_c = a × m + n × b
                a1, a2, a3 = JL[0, j], JL[1, j], JL[2, j]
                b1, b2, b3 = JL[3, j], JL[4, j], JL[5, j]
                c1 = (a2 * pl[8] - a3 * pl[7]) + (pl[4] * b3 - pl[5] * b2)
                c2 = (a3 * pl[6] - a1 * pl[8]) + (pl[5] * b1 - pl[3] * b3)
                c3 = (a1 * pl[7] - a2 * pl[6]) + (pl[3] * b2 - pl[4] * b1)
                Jind[2, j] = B[0] * c1 + B[1] * c2 + B[2] * c3
                Jind[3, j] = B[3] * c1 + B[4] * c2 + B[5] * c3
        else:
            for k in range(3):
                Jind[k, j] = Jxw[k, j]
            Jind[3, j], Jind[4, j] = d1, d2
    return V_p, V_o, m, ni, row0


@njit(cache=True)
def law_step(
    chain: FloatArray, law: FloatArray, q: FloatArray, ref: FloatArray,
    mats: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...], qdot: FloatArray,
    diag: FloatArray, want_diag: bool,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """q̇ [rad/s] into ``qdot`` and (``want_diag``) the diagnostics into ``diag`` (layout.D_*)
    for configuration q and the reference sample ``ref`` (layout.R_*). Returns layout.OK or a
    FAIL_* code."""
    for j in range(q.shape[0]):
        if not math.isfinite(q[j]):
            return lay.FAIL_Q
    kinematics_one(chain, q, mats[lay.M_POSE], vecs[lay.V_PL], mats[lay.M_JL], mats[lay.M_JXW])
    return law_on_kinematics(law, ref, mats, vecs, qdot, diag, want_diag)


#: View-table rows of :func:`flat_law_step` after the workspace's: chain, law, ref, q̇, diag.
FLAT_CHAIN, FLAT_LAW, FLAT_REF, FLAT_QDOT, FLAT_DIAG = range(
    views.AFTER_WORKSPACE, views.AFTER_WORKSPACE + 5
)


@njit(cache=True)
def flat_law_step(
    q: FloatArray, work: FloatArray, table: NDArray[np.int64], want_diag: bool
) -> int:  # pragma: no cover - compiled
    """:func:`law_step` on arrays held in one buffer (:mod:`.views`): rows 0-20 of ``table``
    the workspace, then the chain data, the law, the reference sample, q̇ and the diagnostics
    (rows ``FLAT_*``). Three array arguments instead of 21 (numba unboxes each one)."""
    mats, vecs = views.workspace(work, table)
    return law_step(
        views.vector(work, table, FLAT_CHAIN), views.vector(work, table, FLAT_LAW), q,
        views.vector(work, table, FLAT_REF), mats, vecs, views.vector(work, table, FLAT_QDOT),
        views.vector(work, table, FLAT_DIAG), want_diag,
    )  # fmt: skip


@njit(cache=True)
def law_on_kinematics(
    law: FloatArray, ref: FloatArray, mats: tuple[FloatArray, ...],
    vecs: tuple[FloatArray, ...], qdot: FloatArray, diag: FloatArray, want_diag: bool,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """The law of :func:`law_step` on kinematics already in the workspace: the tool pose
    ``mats[M_POSE]``, point and line (x', n, m) ``vecs[V_PL]``, J_L ``mats[M_JL]`` and
    [J_x; J_w] ``mats[M_JXW]`` (what ``SerialChain``'s kernel or a provider's
    ``kinematics_feed`` writes). Returns layout.OK or a FAIL_* code."""
    dof = qdot.shape[0]
    JL, Jxw, J, Jind = mats[lay.M_JL], mats[lay.M_JXW], mats[lay.M_J], mats[lay.M_JIND]
    N, Jsec, P, P2 = mats[lay.M_N], mats[lay.M_JSEC], mats[lay.M_P], mats[lay.M_P2]
    W, V, G = mats[lay.M_W], mats[lay.M_V], mats[lay.M_G]
    pl, v, s, e = vecs[lay.V_PL], vecs[lay.V_V], vecs[lay.V_S], vecs[lay.V_E]
    rate, tmp, B, sig = vecs[lay.V_RATE], vecs[lay.V_TMP], vecs[lay.V_B], vecs[lay.V_SIG]
    for k in range(9):
        if not math.isfinite(pl[k]):
            return lay.FAIL_KIN
    if not (_finite(Jxw, 3) and _finite(JL, 6)):
        return lay.FAIL_KIN
    line_mode = law[lay.L_MODE] == 1.0
    combination = law[lay.L_COMB]
    n_o = 6 if line_mode else 3
    V_p, V_o, m, ni, row0 = task_rows(law, ref, pl, JL, Jxw, e, rate, v, B, J, Jind, False)
    # ---- h, α (dls.DampedPinv) and the solve (hierarchy.solve_levels)
    if law[lay.L_HMEAS] == 0.0:
        h = manipulability(Jxw, 3, dof, G)
    else:
        h = manipulability(Jind, ni, dof, G)
    alpha = 0.0
    if law[lay.L_PINV] == 1.0 and h < law[lay.L_HS]:
        ratio = 1.0 - h / law[lay.L_HS]
        alpha = law[lay.L_ALPHA0] * (ratio if law[lay.L_SCHED] == 0.0 else ratio * ratio)
    rtol = law[lay.L_RTOL]
    known = -1  # how many singular values of Jind ``sig`` already holds
    if combination != lay.PRIORITY:
        if not line_mode or combination == lay.POSITION:
            # J = D·Jind with D = diag(I₃, B) (orthonormal columns; the direction rows are
            # tangent to n), so J⁺v = Jind⁺(Dᵀv) and the one SVD also gives the diagnostics.
            m = ni
            if combination == lay.ORIENTATION:
                tmp[0] = B[0] * v[3] + B[1] * v[4] + B[2] * v[5]
                tmp[1] = B[3] * v[3] + B[4] * v[4] + B[5] * v[5]
            else:
                tmp[0], tmp[1], tmp[2] = v[0], v[1], v[2]
                if combination == lay.STACKED:
                    tmp[3] = B[0] * v[3] + B[1] * v[4] + B[2] * v[5]
                    tmp[4] = B[3] * v[3] + B[4] * v[4] + B[5] * v[5]
            known = pinv_warm(Jind, m, dof, alpha, rtol, P, W, V, s, sig, mats[lay.M_WARM])
            if known < 0:
                return lay.FAIL_LINALG
        else:  # line mode: the rows [J_x;] J_L and their velocities as they are
            rows = J
            for k in range(m):
                tmp[k] = v[row0 + k]
            if row0 > 0:  # J_L alone (6 rows)
                rows = Jsec
                for k in range(m):
                    for j in range(dof):
                        Jsec[k, j] = J[row0 + k, j]
            if pinv(rows, m, dof, alpha, rtol, P, W, V, s, sig) < 0:
                return lay.FAIL_LINALG
        for a in range(dof):
            acc = 0.0
            for k in range(m):
                acc += P[a, k] * tmp[k]
            qdot[a] = acc
    else:
        if pinv(Jxw, 3, dof, alpha, rtol, P, W, V, s, sig) < 0:
            return lay.FAIL_LINALG
        for a in range(dof):
            qdot[a] = P[a, 0] * v[0] + P[a, 1] * v[1] + P[a, 2] * v[2]
            for b in range(dof):  # N = I − J_x⁺ J_x
                acc = P[a, 0] * Jxw[0, b] + P[a, 1] * Jxw[1, b] + P[a, 2] * Jxw[2, b]
                N[a, b] = (1.0 if a == b else 0.0) - acc
        for k in range(n_o):  # the orientation residual v_o − J_o q̇ (in tmp[3:])
            acc = 0.0
            for b in range(dof):
                acc += JL[k, b] * qdot[b]
            tmp[3 + k] = v[3 + k] - acc
        # second level (J_o N)⁺: direction mode as (J_dir N)⁺ Bᵀ (J_o = B J_dir, as above)
        n2 = n_o if line_mode else 2
        for k in range(n2):
            for b in range(dof):
                acc = 0.0
                for c in range(dof):
                    acc += (JL[k, c] if line_mode else Jind[3 + k, c]) * N[c, b]
                Jsec[k, b] = acc
        if not line_mode:
            r1 = B[0] * tmp[3] + B[1] * tmp[4] + B[2] * tmp[5]
            r2 = B[3] * tmp[3] + B[4] * tmp[4] + B[5] * tmp[5]
            tmp[3], tmp[4] = r1, r2
        if pinv(Jsec, n2, dof, alpha, rtol, P2, W, V, s, sig) < 0:
            return lay.FAIL_LINALG
        for a in range(dof):
            acc = 0.0
            for k in range(n2):
                acc += P2[a, k] * tmp[3 + k]
            qdot[a] = qdot[a] + acc
    for a in range(dof):
        if not math.isfinite(qdot[a]):
            return lay.FAIL_QDOT
    if want_diag:
        diag[lay.D_VP] = 0.5 * V_p
        diag[lay.D_VO] = 0.5 * V_o
        diag[lay.D_ALPHA] = alpha
        diag[lay.D_H] = h
        diag[lay.D_MANIP] = h if law[lay.L_HMEAS] == 0.0 else manipulability(Jxw, 3, dof, G)
        r = known if known >= 0 else singular_values(Jind, ni, dof, W, V, sig)
        if r < 0:
            return lay.FAIL_LINALG
        diag[lay.D_SMIN], diag[lay.D_COND], _ = sigma_range(sig, r, 0.0)
    return lay.OK
