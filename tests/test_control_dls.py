"""Adaptive DLS (eq. 43) against its closed form, the damping schedules, and the ERRATA rank
point: h on the line Jacobian is identically zero, on J_x it is not."""

from __future__ import annotations

import numpy as np
import pytest
from test_control_fixtures import paper_arm_poe

from cgactl.control import DampedPinv, PlainPinv, manipulability
from cgactl.errors import InvalidInputError, NonFiniteError, ShapeError, UnknownNameError

RNG = np.random.default_rng(7)


def test_damped_inverse_is_eq43_closed_form() -> None:
    J = RNG.normal(size=(3, 6))
    dls = DampedPinv(alpha0=0.3, h_s=1e6)  # always damped
    res = dls(J)
    h = np.sqrt(np.linalg.det(J @ J.T))
    alpha = 0.3 * (1 - h / 1e6)
    assert res.h == pytest.approx(h, rel=1e-12)
    assert res.alpha == pytest.approx(alpha, rel=1e-12)
    np.testing.assert_allclose(
        res.matrix, J.T @ np.linalg.inv(J @ J.T + alpha * np.eye(3)), rtol=0, atol=1e-12
    )


def test_undamped_equals_moore_penrose_even_with_a_dependent_row() -> None:
    J = RNG.normal(size=(5, 6))
    J = np.vstack([J, J[0] + 2 * J[1]])  # 6 rows, rank 5
    res = DampedPinv(h_s=1e-9)(J, measure=J[:3])
    assert res.alpha == 0.0
    np.testing.assert_allclose(res.matrix, np.linalg.pinv(J, rcond=1e-10), atol=1e-10)
    np.testing.assert_allclose(PlainPinv()(J).matrix, np.linalg.pinv(J, rcond=1e-10), atol=1e-10)


@pytest.mark.parametrize(
    ("schedule", "expected"), [("linear", 0.5 * 0.25), ("squared", 0.5 * 0.0625)]
)
def test_schedules(schedule: str, expected: float) -> None:
    dls = DampedPinv(alpha0=0.5, h_s=0.2, schedule=schedule)  # type: ignore[arg-type]
    assert dls.damping(0.15) == pytest.approx(expected, rel=1e-15)
    assert dls.damping(0.0) == 0.5
    assert dls.damping(0.2) == 0.0
    assert dls.damping(3.0) == 0.0


def test_h_on_line_jacobian_is_zero_but_not_on_position_jacobian() -> None:
    """ERRATA Rank: det(J_L J_Lᵀ) ≡ 0 (rank ≤ 4), direction rows rank ≤ 2; J_x is full rank."""
    arm = paper_arm_poe()
    for seed in range(5):
        kin = arm.kinematics(np.random.default_rng(seed).uniform(-1, 1, 6))
        assert np.linalg.matrix_rank(kin.J_L, tol=1e-9) <= 4
        assert np.linalg.matrix_rank(kin.J_L[:3], tol=1e-9) == 2
        assert manipulability(kin.J_L) < 1e-6
        assert manipulability(kin.J_x) > 1e-3
        # so a DLS measured on J_L would always damp, one measured on J_x does not here
        assert DampedPinv(h_s=1e-4)(kin.J_L).alpha > 0
        assert DampedPinv(h_s=1e-4)(kin.J_x).alpha == 0.0


def test_damping_bounds_the_gain_near_a_singularity() -> None:
    J = np.diag([1.0, 1.0, 1e-7]) @ RNG.normal(size=(3, 6))
    plain = np.linalg.norm(PlainPinv()(J).matrix, 2)
    damped = DampedPinv(alpha0=1e-2, h_s=0.1)(J)
    assert damped.alpha == pytest.approx(1e-2 * (1 - damped.h / 0.1), rel=1e-12)
    assert np.linalg.norm(damped.matrix, 2) <= 1 / (2 * np.sqrt(damped.alpha)) + 1e-12
    assert plain > 1e5


def test_invalid_parameters() -> None:
    with pytest.raises(UnknownNameError, match="schedule"):
        DampedPinv(schedule="cubic")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError):
        DampedPinv(alpha0=-1.0)


@pytest.mark.parametrize("rtol", [float("nan"), -1.0, 1.0, float("inf"), "1e-10"])
def test_rtol_must_be_a_cut_off_in_zero_one(rtol: float) -> None:
    with pytest.raises(InvalidInputError, match="rtol"):
        PlainPinv(rtol=rtol)
    with pytest.raises(InvalidInputError, match="rtol"):
        DampedPinv(rtol=rtol)


def test_valid_rtol_still_inverts_and_nan_jacobian_is_rejected() -> None:
    J = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    expected = np.array([[1.0, 0.0], [0.0, 0.5], [0.0, 0.0]])  # closed-form pseudo-inverse
    assert np.allclose(PlainPinv(rtol=0.0)(J).matrix, expected, rtol=0.0, atol=1e-15)
    assert np.allclose(DampedPinv(rtol=0.4)(J).matrix, expected, rtol=0.0, atol=1e-15)
    with pytest.raises(NonFiniteError):
        manipulability(np.full((3, 6), np.nan))
    with pytest.raises(NonFiniteError):
        DampedPinv()(np.array([[1.0, np.inf], [0.0, 1.0]]))
    with pytest.raises(ShapeError):
        manipulability(np.zeros(6))
    with pytest.raises(InvalidInputError, match="real numbers"):
        DampedPinv(alpha0="a")  # type: ignore[arg-type]
