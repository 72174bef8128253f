"""Rigid motions against 4×4 homogeneous matrices (Rodrigues' formula, matrix products)."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import E, Multivector, down, e0, e1, e2, einf, up
from cgactl.entities import (
    circle_center_radius_normal,
    circle_through,
    line,
    line_plucker,
    plane,
    plane_normal_distance,
    point_pair,
    point_pair_points,
    sphere,
    sphere_center_radius,
)
from cgactl.errors import InvalidInputError, NonFiniteError, ShapeError
from cgactl.motors import (
    apply,
    compose,
    motor_exp,
    motor_from_line,
    motor_from_matrix,
    motor_log,
    motor_to_matrix,
    rotor,
    screw_motor,
    translator,
)

TOL = 1e-12


def skew(n: np.ndarray) -> np.ndarray:
    return np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])


def rodrigues(n: np.ndarray, q: float) -> np.ndarray:
    K = skew(n)
    return np.eye(3) + np.sin(q) * K + (1 - np.cos(q)) * K @ K


def screw_matrix(p: np.ndarray, n: np.ndarray, q: float, pitch: float = 0.0) -> np.ndarray:
    """Rotation by q about the axis through p along unit n, then pitch·q along n."""
    H = np.eye(4)
    R = rodrigues(n, q)
    H[:3, :3] = R
    H[:3, 3] = p - R @ p + pitch * q * n
    return H


def random_axis(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    n = rng.normal(size=3)
    return rng.normal(size=3), n / np.linalg.norm(n)


def random_motor(rng: np.random.Generator) -> tuple[Multivector, np.ndarray]:
    p, n = random_axis(rng)
    q, pitch = float(rng.uniform(-3.0, 3.0)), float(rng.normal())
    return screw_motor(line(p, n), q, pitch), screw_matrix(p, n, q, pitch)


def test_translator_moves_by_plus_a() -> None:
    a, x = np.array([0.3, -1.0, 2.0]), np.array([1.0, 1.0, 1.0])
    T = translator(a)
    assert T.isclose(1.0 - (Multivector.vector(a) * einf) * 0.5)
    assert np.allclose(apply(T, x), x + a, atol=TOL)
    assert np.allclose(down(T * up(x) * ~T), x + a, atol=TOL)


def test_rotor_is_right_handed_and_matches_rodrigues() -> None:
    R = rotor([0, 0, 1], np.pi / 2)
    assert R.sandwich(e1).isclose(e2, atol=1e-15)  # +90° about +z takes x to y
    rng = np.random.default_rng(0)
    for _ in range(10):
        _, n = random_axis(rng)
        q = float(rng.uniform(-np.pi, np.pi))
        H = motor_to_matrix(rotor(n * 3.0, q))  # the axis is normalised
        assert np.allclose(H[:3, :3], rodrigues(n, q), atol=TOL) and np.allclose(H[:3, 3], 0)
        assert rotor(n, q).isclose(motor_from_line(line(np.zeros(3), n), q), atol=TOL)


def test_line_motor_matches_rodrigues_about_a_shifted_axis() -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        p, n = random_axis(rng)
        q = float(rng.uniform(-6.0, 6.0))
        L = line(p, n)
        M = motor_from_line(L, q)
        assert np.allclose(motor_to_matrix(M), screw_matrix(p, n, q), atol=TOL, rtol=0)
        assert M.isclose(np.cos(q / 2) - L * np.sin(q / 2), atol=TOL)  # eq. 22
        T, R = translator(p), rotor(n, q)
        assert M.isclose(T * R * ~T, atol=TOL)  # M = T R T̃
        assert (~M).isclose(T * ~R * ~T, atol=TOL)  # M̃ = T R̃ T̃ (eq. 21 corrected)
        assert motor_exp(L * (-q / 2)).isclose(M, atol=TOL)  # closed-form exp, unit line
        assert motor_from_line(np.concatenate(line_plucker(L)), q).isclose(M, atol=TOL)
        x = rng.normal(size=3)
        assert np.allclose(apply(M, x), screw_matrix(p, n, q)[:3] @ np.append(x, 1), atol=TOL)


def test_screw_motor_with_pitch() -> None:
    rng = np.random.default_rng(2)
    for _ in range(20):
        p, n = random_axis(rng)
        q, pitch = float(rng.uniform(-3, 3)), float(rng.normal())
        L = line(p, n)
        S = screw_motor(L, q, pitch)
        assert np.allclose(motor_to_matrix(S), screw_matrix(p, n, q, pitch), atol=TOL)
        bivector = (L * q + (Multivector.vector(n) ^ einf) * (pitch * q)) * -0.5
        assert motor_exp(bivector).isclose(S, atol=TOL)
    pure = screw_motor(line(np.zeros(3), [0, 0, 1]), 2.0, 0.25)
    assert np.allclose(apply(pure, np.zeros(3)), [0, 0, 0.5], atol=TOL)


def test_composition_is_the_matrix_product() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        (A, HA), (B, HB) = random_motor(rng), random_motor(rng)
        assert np.allclose(motor_to_matrix(compose(A, B)), HA @ HB, atol=TOL, rtol=0)
    pairs = [random_motor(rng) for _ in range(6)]
    H6 = np.linalg.multi_dot([h for _, h in pairs])
    assert np.allclose(motor_to_matrix(compose(*[m for m, _ in pairs])), H6, atol=TOL, rtol=0)
    with pytest.raises(InvalidInputError):
        compose()


def test_matrix_round_trips_including_half_turns() -> None:
    rng = np.random.default_rng(4)
    angles = [*rng.uniform(-np.pi, np.pi, 10), np.pi, -np.pi + 1e-9, 1e-12, 0.0]
    for q in angles:
        p, n = random_axis(rng)
        H = screw_matrix(p, n, float(q), float(rng.normal()))
        M = motor_from_matrix(H)
        assert M.coefficients[0] >= 0.0
        assert np.allclose(motor_to_matrix(M), H, atol=TOL, rtol=0)
        assert (M * ~M).isclose(1.0, atol=TOL)
    M, _ = random_motor(rng)
    back = motor_from_matrix(motor_to_matrix(M))
    assert back.isclose(M, atol=TOL) or back.isclose(-M, atol=TOL)


def test_exp_log_round_trip() -> None:
    rng = np.random.default_rng(5)
    for _ in range(30):
        M, _ = random_motor(rng)
        M = M if M.coefficients[0] >= 0 else -M
        B = motor_log(M)
        assert B.grades() == (2,)
        assert motor_exp(B).isclose(M, atol=TOL)
    L = line(np.array([1.0, 2.0, 0.5]), [1.0, -1.0, 2.0])
    for q in (1e-10, 1e-4, 0.3, 2.0, np.pi - 1e-6):
        assert motor_log(motor_from_line(L, q)).isclose(L * (-q / 2), atol=1e-10)
    t = np.array([0.5, -2.0, 1.0])  # pure translation: log = -½ t e∞
    assert motor_log(translator(t)).isclose((Multivector.vector(t) ^ einf) * -0.5, atol=TOL)
    assert motor_log(-translator(t)).isclose(motor_log(translator(t)), atol=TOL)
    assert motor_log(translator(t) * 3.0).isclose(motor_log(translator(t)), atol=TOL)


def test_apply_moves_every_entity_like_the_matrix() -> None:
    rng = np.random.default_rng(6)
    M, H = random_motor(rng)
    R, t = H[:3, :3], H[:3, 3]

    def move(x: np.ndarray) -> np.ndarray:
        return R @ x + t

    c, rho = rng.normal(size=3), 0.8
    c2, rho2 = sphere_center_radius(apply(M, sphere(c, rho)))
    assert np.allclose(c2, move(c), atol=TOL) and rho2 == pytest.approx(rho, abs=TOL)
    n = np.array([0.0, 0.6, 0.8])
    n2, d2 = plane_normal_distance(apply(M, plane(n, 1.5)))
    assert np.allclose(n2, R @ n, atol=TOL) and d2 == pytest.approx((R @ n) @ move(1.5 * n))
    p, direction = random_axis(rng)
    n3, m3 = line_plucker(apply(M, line(p, direction)))
    assert np.allclose(n3, R @ direction, atol=TOL)
    assert np.allclose(m3, np.cross(move(p), R @ direction), atol=TOL)
    pts = rng.normal(size=(3, 3))
    cc, rr, nn = circle_center_radius_normal(circle_through(*pts))
    cc2, rr2, nn2 = circle_center_radius_normal(apply(M, circle_through(*pts)))
    assert np.allclose(cc2, move(cc), atol=1e-10) and rr2 == pytest.approx(rr, abs=1e-10)
    assert np.allclose(nn2, R @ nn, atol=1e-10)
    a, b = point_pair_points(apply(M, point_pair(pts[0], pts[1])))
    assert np.allclose(a, move(pts[0]), atol=1e-10) and np.allclose(b, move(pts[1]), atol=1e-10)
    many = rng.normal(size=(5, 3))
    assert np.allclose(apply(M, many), many @ R.T + t, atol=TOL)
    assert np.allclose(apply(M, many[0]), move(many[0]), atol=TOL)
    assert np.allclose(down(apply(M, e0)), t, atol=TOL)


def test_symbolic_angles_give_the_numeric_motors() -> None:
    import casadi as ca

    q = ca.SX.sym("q")
    L = line(np.array([0.2, -0.1, 0.4]), [0.0, 1.0, 1.0])
    built = {
        "line": (motor_from_line(L, q), lambda v: motor_from_line(L, v)),
        "rotor": (rotor([1.0, 2.0, 3.0], q), lambda v: rotor([1.0, 2.0, 3.0], v)),
        "screw": (screw_motor(L, q, 0.3), lambda v: screw_motor(L, v, 0.3)),
        "translator": (translator(ca.vertcat(q, 2 * q, 0)), lambda v: translator([v, 2 * v, 0])),
    }
    for name, (symbolic, numeric) in built.items():
        fn = ca.Function("f", [q], [ca.vertcat(*[ca.SX(c) for c in symbolic.coefficients])])
        for value in (0.4, -2.1):
            got = np.asarray(fn(value)).ravel()
            assert np.max(np.abs(got - numeric(value).coefficients)) < TOL, name
    x = np.array([0.5, -0.3, 0.9])
    moved = apply(built["screw"][0], x)
    g = ca.Function("g", [q], [ca.vertcat(*[moved[i] for i in range(3)])])
    assert np.allclose(np.asarray(g(0.8)).ravel(), apply(screw_motor(L, 0.8, 0.3), x), atol=TOL)


def test_bad_motor_inputs() -> None:
    with pytest.raises(InvalidInputError, match="rigid-motion bivector"):
        motor_exp(E)  # a dilation generator
    with pytest.raises(InvalidInputError, match="bivector"):
        motor_exp(e1 + (e1 ^ e2))
    with pytest.raises(InvalidInputError, match="not a motor"):
        motor_log(e1 + 1.0)  # M M̃ = 2 + 2 e1
    with pytest.raises(InvalidInputError, match="odd"):
        motor_to_matrix(e1)  # a versor (e1 ẽ1 = 1) but a reflection
    with pytest.raises(InvalidInputError, match="rigid"):
        motor_log(np.cosh(0.2) + E * np.sinh(0.2))  # a dilator: D D̃ = 1 but D e∞ D̃ ≠ e∞
    with pytest.raises(InvalidInputError, match="rigid transform"):
        motor_from_matrix(np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(ShapeError):
        motor_from_matrix(np.eye(3))
    bad = np.eye(4)
    bad[0, 3] = np.nan
    with pytest.raises(NonFiniteError):
        motor_from_matrix(bad)
    with pytest.raises(NonFiniteError):
        rotor([0, 0, 1], float("inf"))
    with pytest.raises(ShapeError):
        motor_from_line(np.zeros(5), 0.1)
    with pytest.raises(ShapeError):
        apply(translator(np.zeros(3)), np.zeros((2, 2)))


def test_apply_a_reflection_to_many_points_as_to_one() -> None:
    pts = np.array([[1.0, 2.0, 3.0], [-0.5, 0.25, 4.0]])
    mirrored = apply(e1, pts)  # e1 reflects in the plane x = 0
    assert np.allclose(mirrored, pts * [-1.0, 1.0, 1.0], rtol=0.0, atol=1e-15)
    assert np.allclose(mirrored[1], apply(e1, pts[1]), rtol=0.0, atol=1e-15)


def test_motor_functions_reject_non_motors_strings_and_overflow() -> None:
    L = line([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    with pytest.raises(InvalidInputError, match="compose argument 0"):
        compose(e1, motor_from_line(L, 0.3))
    with pytest.raises(InvalidInputError, match="compose argument 1"):
        compose(motor_from_line(L, 0.3), 3)  # type: ignore[arg-type]
    with pytest.raises(NonFiniteError, match="too large"):
        motor_exp(L * 1e300)
    for call in (
        lambda: up(["a", "b", "c"]),
        lambda: translator(["a", "b", "c"]),
        lambda: rotor([0.0, 0.0, 1.0], "a"),
        lambda: screw_motor(L, 1.0, "a"),
        lambda: motor_from_line(L, "a"),
        lambda: apply(motor_from_line(L, 0.3), "abc"),
        lambda: apply([1.0], np.zeros(3)),
    ):
        with pytest.raises(InvalidInputError):
            call()
    # valid input unchanged: compose of rigid motors is their product
    A, B = motor_from_line(L, 0.3), translator([1.0, 2.0, 3.0])
    assert compose(A, B).isclose(A * B)
