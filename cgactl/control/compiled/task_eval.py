"""The shipped tasks of :mod:`cgactl.control.tasks` evaluated in compiled code (numba).

One call per task writes its residual, Jacobian, feed-forward, independent rows and (the look-at
task) basis from its row (:mod:`.task_layout`), the reference sample, the chain's kinematics and
the carried tool entities ``[X' | dX'/dq]`` and ``[L' | dL'/dq]``. The arithmetic is the Python
tasks' in the algebra, operation for operation: the same product tables column by column
(:mod:`cgactl.control.tasks.products`), the same translators of a moving target
(:class:`~cgactl.control.tasks.targets.MovingEntity`), eq. 29 as ``(up(x_ref) ∧ X')·e∞`` and the
blade ↔ Plücker reading of :mod:`cgactl.entities.line` (its index tables). A task that cannot be
evaluated (the tool point at a sphere's centre, the tool point off the axis of an axis-in-plane
task) returns ``layout.FAIL_TASK``; the caller replays the step in Python, which raises the
specific error.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

import cgactl.control.compiled.layout as lay
import cgactl.control.compiled.task_layout as tl
from cgactl import kernels
from cgactl.basis import NAME_TO_INDEX
from cgactl.chain.motor_algebra import motor_from_pose
from cgactl.conformal import einf, up_coefficients
from cgactl.control.compiled.linalg import tangent_rows
from cgactl.control.tasks.axis_in_plane import ON_AXIS_TOL
from cgactl.control.tasks.axis_tangent_to_sphere import THROUGH_CENTRE_TOL
from cgactl.control.tasks.products import product_columns
from cgactl.entities.line import DIRECTION_INDEX, DIRECTION_SIGN, MOMENT_E4, MOMENT_E5

FloatArray = NDArray[np.float64]

_EINF = np.ascontiguousarray(einf.coefficients, dtype=np.float64)
_IN = kernels.SPARSE["inner"]
_OUT = kernels.SPARSE["outer"]
IN_PTR, IN_COLS, IN_RES, IN_SIGN = _IN.ptr, _IN.cols, _IN.result, _IN.sign
OUT_PTR, OUT_COLS, OUT_RES, OUT_SIGN = _OUT.ptr, _OUT.cols, _OUT.result, _OUT.sign
N_INDEX = np.array(DIRECTION_INDEX, dtype=np.int64)
N_SIGN = np.array(DIRECTION_SIGN, dtype=np.float64)
M4 = np.array(MOMENT_E4, dtype=np.int64)
M5 = np.array(MOMENT_E5, dtype=np.int64)
E23, E13, E12 = NAME_TO_INDEX["e23"], NAME_TO_INDEX["e13"], NAME_TO_INDEX["e12"]
E123 = NAME_TO_INDEX["e123"]
up_nb = njit(cache=True)(up_coefficients)
motor_from_pose_nb = njit(cache=True)(motor_from_pose)


@njit(cache=True)
def _inner_cols(A: FloatArray, b: FloatArray, tool_left: bool) -> FloatArray:  # pragma: no cover
    return product_columns(A, b, tool_left, IN_PTR, IN_COLS, IN_RES, IN_SIGN)


@njit(cache=True)
def _at(
    row: FloatArray, slot: int, t: float, now: FloatArray, rate: FloatArray
) -> None:  # pragma: no cover - compiled
    """``(E(t), Ė(t))`` of the entity at ``row[slot:slot+32]`` (MovingEntity.at)."""
    entity = row[slot : slot + 32].copy()
    if row[tl.T_MOVING] == 0.0:
        now[:] = entity
        rate[:] = 0.0
        return
    vec = np.zeros(32)
    for k in range(3):
        vec[1 + k] = row[tl.T_VEL + k] * t
    shift = kernels.gp(vec, _EINF)
    T = -0.5 * shift
    T[0] += 1.0
    T_rev = 0.5 * shift
    T_rev[0] += 1.0
    now[:] = kernels.sandwich(T, entity, T_rev)
    gen = row[tl.T_GEN : tl.T_GEN + 32].copy()
    rate[:] = 0.5 * (kernels.gp(now, gen) - kernels.gp(gen, now))


@njit(cache=True)
def _blades(p: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """entities.line.plucker_to_blades of a (6,) Plücker vector."""
    out = np.zeros(32)
    for k in range(3):
        out[N_INDEX[k]] = N_SIGN[k] * p[k]
        out[M4[k]] = p[3 + k]
        out[M5[k]] = p[3 + k]
    return out


@njit(cache=True)
def _plucker(c: FloatArray, col: int, out: FloatArray, o: int) -> None:  # pragma: no cover
    """entities.line.blades_to_plucker of column ``col`` of c (32, n) into out[o:o+6]."""
    for k in range(3):
        out[o + k] = N_SIGN[k] * c[N_INDEX[k], col]
        out[o + 3 + k] = 0.5 * (c[M4[k], col] + c[M5[k], col])


@njit(cache=True)
def _position_error(x: FloatArray, x_ref: FloatArray, out: FloatArray) -> None:  # pragma: no cover
    """Eq. 29 ``(up(x_ref) ∧ up(x'))·e∞``, e1..e3 (task_errors.position_error_cga_fast)."""
    eps = kernels.inner(kernels.outer(up_nb(x_ref), up_nb(x)), _EINF)
    for k in range(3):
        out[k] = eps[1 + k]


@njit(cache=True)
def line_rows(
    line: FloatArray, JL: FloatArray, B: FloatArray, ind: FloatArray
) -> None:  # pragma: no cover - compiled
    """tasks.line.line_independent_rows: ind[:4] of a unit line (n, m) with Plücker rows JL."""
    tangent_rows(line[0], line[1], line[2], B)
    for j in range(JL.shape[1]):
        a1, a2, a3 = JL[0, j], JL[1, j], JL[2, j]
        b1, b2, b3 = JL[3, j], JL[4, j], JL[5, j]
        c1 = (a2 * line[5] - a3 * line[4]) + (line[1] * b3 - line[2] * b2)
        c2 = (a3 * line[3] - a1 * line[5]) + (line[2] * b1 - line[0] * b3)
        c3 = (a1 * line[4] - a2 * line[3]) + (line[0] * b2 - line[1] * b1)
        ind[0, j] = B[0] * a1 + B[1] * a2 + B[2] * a3
        ind[1, j] = B[3] * a1 + B[4] * a2 + B[5] * a3
        ind[2, j] = B[0] * c1 + B[1] * c2 + B[2] * c3
        ind[3, j] = B[3] * c1 + B[4] * c2 + B[5] * c3


@njit(cache=True)
def _point_target(row: FloatArray, t: float, ref: FloatArray, x_ref: FloatArray,
                  rate: FloatArray) -> None:  # fmt: skip  # pragma: no cover
    """PositionTask.target: (x_ref, ẋ_ref) of the reference or of the moving point."""
    for k in range(3):
        if row[tl.T_FOLLOW] == 1.0:
            x_ref[k] = ref[lay.R_POS + k]
            rate[k] = ref[lay.R_VEL + k]
        else:
            x_ref[k] = row[tl.T_POINT + k] + t * row[tl.T_VEL + k]
            rate[k] = row[tl.T_VEL + k]


@njit(cache=True)
def evaluate_task(
    row: FloatArray, q: FloatArray, t: float, ref: FloatArray, pl: FloatArray, JL: FloatArray,
    Jxw: FloatArray, pose: FloatArray, XS: FloatArray, LS: FloatArray, now: FloatArray,
    rate: FloatArray, now2: FloatArray, rate2: FloatArray, B: FloatArray, res: FloatArray,
    jac: FloatArray, ff: FloatArray, ind: FloatArray, bas: FloatArray,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """Residual ``res[:dim]``, Jacobian ``jac[:dim]``, feed-forward ``ff[:dim]``, independent
    rows ``ind[:nind]`` and (axis_through_point) basis ``bas`` of one task; OK or FAIL_TASK."""
    code = row[tl.T_CODE]
    dof = q.shape[0]
    x_ref = np.empty(3)
    v3 = np.empty(3)
    if code == tl.POSITION or code == tl.POSE:
        _point_target(row, t, ref, x_ref, v3)
        if row[tl.T_PLAIN] == 1.0:  # task_errors.position_error
            for k in range(3):
                res[k] = pl[k] - x_ref[k]
        else:
            _position_error(pl[:3].copy(), x_ref, res)
        for k in range(3):
            ff[k] = v3[k]
            for j in range(dof):
                jac[k, j] = Jxw[k, j]
                ind[k, j] = Jxw[k, j]
        if code == tl.POSE:  # tasks.pose.pose_orientation
            m = motor_from_pose_nb(pose)
            rotor = np.zeros(32)
            rotor[0], rotor[E23], rotor[E13], rotor[E12] = m[0], m[1], -m[2], m[3]
            error = kernels.gp(rotor, row[tl.T_ENT2 : tl.T_ENT2 + 32].copy())
            w = error[0]
            v = np.array([-error[E23], error[E13], -error[E12]])
            sign = 1.0 if w >= 0.0 else -1.0
            M = np.array([[w, v[2], -v[1]], [-v[2], w, v[0]], [v[1], -v[0], w]])
            for a in range(3):
                for b in range(3):
                    M[a, b] = sign * M[a, b]
            for a in range(3):
                res[3 + a] = 2.0 * sign * v[a]
                ff[3 + a] = 0.0
                for j in range(dof):
                    acc = M[a, 0] * Jxw[3, j] + M[a, 1] * Jxw[4, j] + M[a, 2] * Jxw[5, j]
                    jac[3 + a, j] = acc
                    ind[3 + a, j] = acc
    elif code == tl.DIRECTION or code == tl.LINE:
        ref_line = np.zeros(6)
        if code == tl.LINE:  # ReferenceSample.line and line_rate
            x1, x2, x3 = ref[lay.R_POS], ref[lay.R_POS + 1], ref[lay.R_POS + 2]
            u1, u2, u3 = ref[lay.R_VEL], ref[lay.R_VEL + 1], ref[lay.R_VEL + 2]
            r1, r2, r3 = ref[lay.R_DIR], ref[lay.R_DIR + 1], ref[lay.R_DIR + 2]
            w1, w2, w3 = ref[lay.R_RATE], ref[lay.R_RATE + 1], ref[lay.R_RATE + 2]
            ref_line[0], ref_line[1], ref_line[2] = r1, r2, r3
            ref_line[3], ref_line[4], ref_line[5] = (
                x2 * r3 - x3 * r2,
                x3 * r1 - x1 * r3,
                x1 * r2 - x2 * r1,
            )
            ff[0], ff[1], ff[2] = w1, w2, w3
            ff[3] = (u2 * r3 - u3 * r2) + (x2 * w3 - x3 * w2)
            ff[4] = (u3 * r1 - u1 * r3) + (x3 * w1 - x1 * w3)
            ff[5] = (u1 * r2 - u2 * r1) + (x1 * w2 - x2 * w1)
        else:
            for k in range(3):
                if row[tl.T_FOLLOW] == 1.0:
                    ref_line[k] = ref[lay.R_DIR + k]
                    ff[k] = ref[lay.R_RATE + k]
                else:
                    ref_line[k] = row[tl.T_POINT + k]
                    ff[k] = 0.0
        diff = np.empty((32, 1))
        diff[:, 0] = _blades(pl[3:9].copy()) - _blades(ref_line)
        e6 = np.empty(6)
        _plucker(diff, 0, e6, 0)
        n = 6 if code == tl.LINE else 3
        for k in range(n):
            res[k] = e6[k]
            for j in range(dof):
                jac[k, j] = JL[k, j]
        if code == tl.LINE:
            line_rows(pl[3:9].copy(), JL, B, ind)
        else:
            tangent_rows(pl[3], pl[4], pl[5], B)
            for j in range(dof):
                ind[0, j] = B[0] * JL[0, j] + B[1] * JL[1, j] + B[2] * JL[2, j]
                ind[1, j] = B[3] * JL[0, j] + B[4] * JL[1, j] + B[5] * JL[2, j]
    elif code == tl.POSTURE:
        for k in range(dof):
            res[k] = q[k] - row[tl.T_GAIN + dof + k]
            ff[k] = 0.0
            for j in range(dof):
                jac[k, j] = 1.0 if k == j else 0.0
                ind[k, j] = jac[k, j]
    elif (code == tl.POINT_ON_PLANE or code == tl.ABOVE_PLANE or code == tl.POINT_ON_SPHERE
          or code == tl.OUTSIDE_SPHERE or code == tl.INSIDE_SPHERE):  # fmt: skip
        _at(row, tl.T_ENT, t, now, rate)
        values = _inner_cols(XS, now, True)
        X = XS[:, 0].copy()
        if code == tl.POINT_ON_PLANE or code == tl.ABOVE_PLANE:  # point_plane_value
            res[0] = values[0, 0]
            for j in range(dof):
                jac[0, j] = values[0, 1 + j]
                ind[0, j] = values[0, 1 + j]
            ff[0] = -kernels.inner(X, rate)[0] if row[tl.T_MOVING] == 1.0 else 0.0
        else:  # point_sphere_value
            r = math.sqrt(max(row[tl.T_RADIUS_SQ] - 2.0 * values[0, 0], 0.0))
            if not r > 0.0:
                return lay.FAIL_TASK
            f = -1.0 / r
            sign = -1.0 if code == tl.INSIDE_SPHERE else 1.0
            res[0] = sign * (r - row[tl.T_RADIUS])
            for j in range(dof):
                jac[0, j] = sign * (values[0, 1 + j] * f)
                ind[0, j] = jac[0, j]
            ff[0] = 0.0
            if row[tl.T_MOVING] == 1.0:
                ff[0] = sign * (kernels.inner(X, rate)[0] / r)
    elif code == tl.POINT_ON_LINE:
        _at(row, tl.T_ENT, t, now, rate)
        values = _inner_cols(XS, now, True)
        X = XS[:, 0].copy()
        moving = row[tl.T_MOVING] == 1.0
        lr = kernels.inner(X, rate)
        for k in range(3):
            res[k] = values[1 + k, 0]
            ff[k] = -lr[1 + k] if moving else 0.0
            for j in range(dof):
                jac[k, j] = values[1 + k, 1 + j]
        for a in range(2):
            c1, c2, c3 = (
                row[tl.T_ACROSS + 3 * a],
                row[tl.T_ACROSS + 3 * a + 1],
                row[tl.T_ACROSS + 3 * a + 2],
            )
            for j in range(dof):
                ind[a, j] = c1 * jac[0, j] + c2 * jac[1, j] + c3 * jac[2, j]
    elif code == tl.POINT_ON_CIRCLE:
        _at(row, tl.T_ENT, t, now, rate)
        _at(row, tl.T_ENT2, t, now2, rate2)
        height = _inner_cols(XS, now, True)
        radial = _inner_cols(XS, now2, True)
        r = math.sqrt(max(row[tl.T_RADIUS_SQ] - 2.0 * radial[0, 0], 0.0))
        if not r > 0.0:
            return lay.FAIL_TASK
        f = -1.0 / r
        for j in range(dof):
            jac[0, j] = height[0, 1 + j]
            jac[1, j] = radial[0, 1 + j] * f
            ind[0, j] = jac[0, j]
            ind[1, j] = jac[1, j]
        ff[0] = 0.0
        ff[1] = 0.0
        if row[tl.T_MOVING] == 1.0:
            X = XS[:, 0].copy()
            ff[0] = -kernels.inner(X, rate)[0]
            ff[1] = kernels.inner(X, rate2)[0] / r
        res[0] = height[0, 0]
        res[1] = r - row[tl.T_RADIUS]
    elif code == tl.AXIS_THROUGH_POINT:
        _at(row, tl.T_ENT, t, now, rate)
        values = _inner_cols(LS, now, False)
        moving = row[tl.T_MOVING] == 1.0
        L = LS[:, 0].copy()
        pr = kernels.inner(rate, L)
        for k in range(3):
            res[k] = values[1 + k, 0]
            ff[k] = -pr[1 + k] if moving else 0.0
            for j in range(dof):
                jac[k, j] = values[1 + k, 1 + j]
        n6 = np.empty(6)
        _plucker(LS, 0, n6, 0)
        tangent_rows(n6[0], n6[1], n6[2], B)
        for a in range(2):
            for k in range(3):
                bas[a, k] = B[3 * a + k]
            for j in range(dof):
                ind[a, j] = (
                    B[3 * a] * jac[0, j] + B[3 * a + 1] * jac[1, j] + B[3 * a + 2] * jac[2, j]
                )
    elif code == tl.AXIS_ON_LINE:
        _at(row, tl.T_ENT, t, now, rate)
        diff = np.empty((32, 1))
        for i in range(32):
            diff[i, 0] = LS[i, 0] - now[i]
        _plucker(diff, 0, res, 0)
        col = np.empty(6)
        for j in range(dof):
            _plucker(LS, 1 + j, col, 0)
            for k in range(6):
                jac[k, j] = col[k]
        if row[tl.T_MOVING] == 1.0:
            rr = np.empty((32, 1))
            rr[:, 0] = rate
            _plucker(rr, 0, ff, 0)
        else:
            for k in range(6):
                ff[k] = 0.0
        line = np.empty(6)
        _plucker(LS, 0, line, 0)
        line_rows(line, jac[:6], B, ind)
    elif code == tl.AXIS_IN_PLANE:
        X = XS[:, 0].copy()
        L = LS[:, 0].copy()
        off = kernels.inner(X, L)
        if math.sqrt(off[1] * off[1] + off[2] * off[2] + off[3] * off[3]) > ON_AXIS_TOL:
            return lay.FAIL_TASK
        _at(row, tl.T_ENT, t, now, rate)
        angle = product_columns(LS, now, True, OUT_PTR, OUT_COLS, OUT_RES, OUT_SIGN)
        height = _inner_cols(XS, now, True)
        moving = row[tl.T_MOVING] == 1.0
        res[0] = angle[E123, 0]
        res[1] = height[0, 0]
        for j in range(dof):
            jac[0, j] = angle[E123, 1 + j]
            jac[1, j] = height[0, 1 + j]
            ind[0, j] = jac[0, j]
            ind[1, j] = jac[1, j]
        ff[0] = -kernels.outer(L, rate)[E123] if moving else 0.0
        ff[1] = -kernels.inner(X, rate)[0] if moving else 0.0
    elif code == tl.AXIS_TANGENT_TO_SPHERE:  # |s·L'| − ρ, e1..e3 part
        _at(row, tl.T_ENT, t, now, rate)
        values = _inner_cols(LS, now, False)
        w1, w2, w3 = values[1, 0], values[2, 0], values[3, 0]
        d = math.sqrt(w1 * w1 + w2 * w2 + w3 * w3)
        if not d > THROUGH_CENTRE_TOL:
            return lay.FAIL_TASK
        res[0] = d - row[tl.T_RADIUS]
        for j in range(dof):
            jac[0, j] = (w1 * values[1, 1 + j] + w2 * values[2, 1 + j]
                         + w3 * values[3, 1 + j]) / d  # fmt: skip
            ind[0, j] = jac[0, j]
        ff[0] = 0.0
        if row[tl.T_MOVING] == 1.0:
            pr = kernels.inner(rate, LS[:, 0].copy())
            ff[0] = -(w1 * pr[1] + w2 * pr[2] + w3 * pr[3]) / d
    else:
        return lay.FAIL_TASK
    return lay.OK


@njit(cache=True)
def evaluate_rows(
    rows: FloatArray, q: FloatArray, t: float, ref: FloatArray, mats: tuple[FloatArray, ...],
    cubes: tuple[FloatArray, ...], vecs: tuple[FloatArray, ...],
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """Every task and monitor of ``rows`` (:func:`evaluate_task`) on the kinematics and carried
    tool entities of the workspace (:func:`.task_layout.workspace`) into its residuals,
    feed-forwards, Jacobians, independent rows and bases; OK or the first FAIL_TASK."""
    pl, JL, Jxw, pose = vecs[tl.V_PL], mats[tl.M_JL], mats[tl.M_JXW], mats[tl.M_POSE]
    XS, LS, RES, FF = mats[tl.M_XS], mats[tl.M_LS], mats[tl.M_RES], mats[tl.M_FF]
    JAC, IND, BAS = cubes[tl.C_JAC], cubes[tl.C_IND], cubes[tl.C_BAS]
    for i in range(rows.shape[0]):
        code = evaluate_task(
            rows[i], q, t, ref, pl, JL, Jxw, pose, XS, LS, vecs[tl.V_E1], vecs[tl.V_R1],
            vecs[tl.V_E2], vecs[tl.V_R2], vecs[tl.V_B], RES[i], JAC[i], FF[i], IND[i], BAS[i],
        )  # fmt: skip
        if code != lay.OK:
            return code
    return lay.OK
