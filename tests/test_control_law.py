"""TaskLaw: the task (J, v) and the four combinations against their defining equations, on the
analytic POE arm (independent of the CGA chain)."""

from __future__ import annotations

import numpy as np
import pytest
from test_control_fixtures import paper_arm_poe

from cgactl.control import PlainPinv, ReferenceSample, TaskLaw
from cgactl.control.law import tangent_basis
from cgactl.control.task_errors import (
    euclidean_part,
    orientation_error_cga,
    position_error_cga,
    position_lyapunov_cga,
)
from cgactl.errors import InvalidInputError, ShapeError, UnknownNameError

ARM = paper_arm_poe()
Q = np.array([0.3, 0.4, -0.2, 0.1, 0.5, -0.3])
KIN = ARM.kinematics(Q)
REF = ReferenceSample(
    0.0,
    KIN.position + np.array([0.02, -0.03, 0.01]),
    np.array([0.1, -0.2, 0.05]),
    np.array([0.1, 0.0, -1.0]) / np.linalg.norm([0.1, 0.0, -1.0]),
    np.array([0.0, 0.3, 0.0]),
)


def test_stacked_direction_task_is_exact_on_position_and_tangent_orientation() -> None:
    law = TaskLaw(k1=1.5, k2=2.5)
    qdot, info = law.solve(KIN, REF)
    task = info.task
    np.testing.assert_allclose(task.e_p, KIN.position - REF.position, atol=1e-15)
    np.testing.assert_allclose(task.e_o, KIN.direction - REF.direction, atol=1e-15)
    np.testing.assert_allclose(task.v_p, REF.velocity - 1.5 * task.e_p, atol=1e-15)
    np.testing.assert_allclose(task.v_o, REF.direction_rate - 2.5 * task.e_o, atol=1e-15)
    assert task.J.shape == (6, 6)
    assert info.alpha == 0.0
    # closed loop ε̇_p = −k₁ε_p exactly; the direction moves by (I − nnᵀ) v_o (ERRATA eq. 41/42)
    np.testing.assert_allclose(KIN.J_x @ qdot, task.v_p, atol=1e-12)
    n = KIN.direction
    np.testing.assert_allclose(KIN.J_n @ qdot, (np.eye(3) - np.outer(n, n)) @ task.v_o, atol=1e-12)
    assert task.V_p == pytest.approx(0.5 * task.e_p @ task.e_p, rel=1e-15)
    assert task.V_o == pytest.approx(0.5 * task.e_o @ task.e_o, rel=1e-15)


def test_priority_puts_orientation_in_the_position_null_space() -> None:
    law = TaskLaw(k1=1.0, k2=2.0, combination="priority")
    qdot, info = law.solve(KIN, REF)
    task = info.task
    np.testing.assert_allclose(KIN.J_x @ qdot, task.v_p, atol=1e-12)
    # independent: minimum-norm minimiser of |J_o q̇ − v_o| over {q̇ : J_x q̇ = v_p}
    q_p = np.linalg.lstsq(KIN.J_x, task.v_p, rcond=None)[0]
    Vt = np.linalg.svd(KIN.J_x)[2]
    Z = Vt[3:].T  # null-space basis of J_x
    z = np.linalg.lstsq(task.J_o @ Z, task.v_o - task.J_o @ q_p, rcond=1e-10)[0]
    np.testing.assert_allclose(qdot, q_p + Z @ z, atol=1e-10)


def test_position_only_and_orientation_only() -> None:
    qdot, info = TaskLaw(k1=2.0, combination="position").solve(KIN, REF)
    np.testing.assert_allclose(qdot, np.linalg.pinv(KIN.J_x) @ info.task.v_p, atol=1e-12)
    qdot, info = TaskLaw(k2=2.0, combination="orientation").solve(KIN, REF)
    np.testing.assert_allclose(
        qdot, np.linalg.pinv(KIN.J_n, rcond=1e-10) @ info.task.v_o, atol=1e-12
    )
    assert info.task.J_independent.shape == (2, 6)


def test_line_mode_uses_six_plucker_rows_and_line_rate() -> None:
    law = TaskLaw(k1=1.0, k2=3.0, orientation_mode="line")
    task = law.task(KIN, REF)
    np.testing.assert_allclose(task.e_o, KIN.line - REF.line, atol=1e-15)
    np.testing.assert_allclose(task.v_o, REF.line_rate - 3.0 * task.e_o, atol=1e-15)
    np.testing.assert_array_equal(task.J_o, KIN.J_L)
    assert task.J.shape == (9, 6)
    # the line of a moving x_ref has a non-zero rate even with a constant direction (ERRATA)
    assert np.linalg.norm(REF.line_rate[3:] - np.cross(REF.position, REF.direction_rate)) > 0.05


def test_per_axis_gains_and_stacked_gains() -> None:
    law = TaskLaw.with_stacked_gains([1.9, 1.9, 1.9, 3.2, 3.2, 3.2])
    np.testing.assert_array_equal(law.k1, [1.9] * 3)
    np.testing.assert_array_equal(law.k2, [3.2] * 3)
    per_axis = TaskLaw(k1=[1.0, 2.0, 3.0], k2=[1.0, 1.0, 4.0])
    task = per_axis.task(KIN, REF)
    np.testing.assert_allclose(task.v_p, REF.velocity - [1.0, 2.0, 3.0] * task.e_p, atol=1e-15)
    np.testing.assert_allclose(task.v_o, REF.direction_rate - [1.0, 1.0, 4.0] * task.e_o)


def test_both_error_paths_equal_the_multivector_evaluation_of_eqs_29_and_38() -> None:
    """The law's errors against eqs. 29 and 38 evaluated with Multivector objects (the
    readable algebra of task_errors, not the task kernels) and against the plain differences."""
    e_p = euclidean_part(position_error_cga(KIN.position, REF.position))
    np.testing.assert_allclose(e_p, KIN.position - REF.position, atol=1e-15)
    V_p = position_lyapunov_cga(KIN.position, REF.position)
    ref_lines = {"direction": np.concatenate([REF.direction, np.zeros(3)]), "line": REF.line}
    for mode in ("direction", "line"):
        e_o = orientation_error_cga(mode, KIN.line, ref_lines[mode])
        commands = []
        for path in ("numpy", "cga"):
            qdot, info = TaskLaw(orientation_mode=mode, error_path=path).solve(KIN, REF)
            np.testing.assert_allclose(info.task.e_p, e_p, rtol=0, atol=1e-15)
            np.testing.assert_allclose(info.task.e_o, e_o, rtol=0, atol=1e-15)
            assert info.task.V_p == pytest.approx(V_p, rel=1e-13)
            commands.append(qdot)
        np.testing.assert_allclose(commands[0], commands[1], rtol=0, atol=1e-12)
    with pytest.raises(UnknownNameError, match="error path"):
        TaskLaw(error_path="quaternion")


def test_independent_rows_carry_the_stacked_singular_values() -> None:
    """[J_x; J_n] = blockdiag(I, B)[J_x; BᵀJ_n]: same singular values plus one structural 0."""
    task = TaskLaw().task(KIN, REF)
    s_stacked = np.linalg.svd(task.J, compute_uv=False)
    s_ind = np.linalg.svd(task.J_independent, compute_uv=False)
    np.testing.assert_allclose(s_stacked[:5], s_ind, atol=1e-12)
    assert s_stacked[5] < 1e-12
    B = tangent_basis(KIN.direction)
    np.testing.assert_allclose(B.T @ B, np.eye(2), atol=1e-15)
    np.testing.assert_allclose(B.T @ KIN.direction, 0.0, atol=1e-15)


def test_plain_pinv_gives_the_same_answer_away_from_singularities() -> None:
    a = TaskLaw(pinv=PlainPinv()).solve(KIN, REF)[0]
    b = TaskLaw(pinv="plain").solve(KIN, REF)[0]
    c = TaskLaw().solve(KIN, REF)[0]
    np.testing.assert_allclose(a, c, atol=1e-12)
    np.testing.assert_array_equal(a, b)


def test_invalid_configuration() -> None:
    with pytest.raises(UnknownNameError, match="combination"):
        TaskLaw(combination="sum")
    with pytest.raises(UnknownNameError, match="orientation mode"):
        TaskLaw(orientation_mode="quaternion")
    with pytest.raises(InvalidInputError, match="k > 0"):
        TaskLaw(k1=-1.0)  # ERRATA: stable for k > 0 (not k > 1), negative gains diverge
    with pytest.raises(ShapeError):
        TaskLaw(k1=[1.0, 2.0])
    with pytest.raises(UnknownNameError, match="pseudo-inverse"):
        TaskLaw(pinv="svd-ish")


@pytest.mark.parametrize("bad", ["a", [1.0, "b", 2.0], 1.0 + 2.0j])
def test_gains_must_be_real_numbers(bad: object) -> None:
    with pytest.raises(InvalidInputError, match="k1 must be a real gain"):
        TaskLaw(k1=bad)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="k2 must be a real gain"):
        TaskLaw(k2=bad)  # type: ignore[arg-type]
