"""Tests of cgactl.SerialChain on synthetic chains: the compiled motor-coefficient path against
the generic Multivector path, closed-form motions, finite differences, casadi autodiff of the
CGA expressions, the conformal J_x (ERRATA), batching and bad input."""

from __future__ import annotations

import dataclasses

import casadi
import numpy as np
import pytest

from cgactl.chain import kernels as ck
from cgactl.chain.serial_chain import SerialChain
from cgactl.conformal import down, einf, up
from cgactl.entities.line import blades_to_plucker, plucker_multivector
from cgactl.errors import DegenerateGeometryError, InvalidInputError, NonFiniteError, ShapeError
from cgactl.motors import motor_multivector

KINDS = ["revolute", "prismatic", "revolute", "revolute", "prismatic", "revolute", "revolute"]
FIELDS = ("pose", "position", "line", "J_x", "J_L", "J_w")


def random_pose(rng: np.random.Generator) -> np.ndarray:
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    pose = np.eye(4)
    pose[:3, :3] = q
    pose[:3, 3] = rng.normal(size=3)
    return pose


def random_chain(seed: int = 0) -> SerialChain:
    rng = np.random.default_rng(seed)
    lines = []
    for _ in KINDS:
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        lines.append(np.r_[n, np.cross(rng.normal(size=3), n)])
    ee_n = rng.normal(size=3)
    ee_n /= np.linalg.norm(ee_n)
    return SerialChain(
        lines, KINDS, random_pose(rng), joint_names=[f"j{i}" for i in range(len(KINDS))],
        ee_point=rng.normal(size=3), ee_line=np.r_[ee_n, np.cross(rng.normal(size=3), ee_n)],
    )  # fmt: skip


@pytest.fixture(scope="module")
def chain() -> SerialChain:
    return random_chain()


@pytest.fixture(scope="module")
def configurations() -> np.ndarray:
    return np.random.default_rng(1).uniform(-3, 3, size=(40, len(KINDS)))


def test_fast_path_equals_multivector_path(chain, configurations):
    for q in configurations:
        fast, generic = chain.kinematics(q), chain.multivector_kinematics(q)
        for field in FIELDS:
            np.testing.assert_allclose(getattr(fast, field), getattr(generic, field), atol=1e-13)
        lines = chain.joint_lines(q)
        for j, lj in enumerate(chain.joint_lines_multivector(q)):
            np.testing.assert_allclose(lines[j], blades_to_plucker(lj.coefficients), atol=1e-13)


def test_batch_equals_single_calls(chain, configurations):
    batch = chain.kinematics(configurations)
    poses = chain.pose(configurations)
    assert batch.J_L.shape == (len(configurations), 6, chain.dof)
    for i, q in enumerate(configurations):
        one = chain.kinematics(q)
        # same algebra, but the compiled single and batch loops may fuse operations differently
        np.testing.assert_allclose(poses[i], chain.pose(q), atol=1e-14)
        np.testing.assert_allclose(poses[i], one.pose, atol=1e-14)
        for field in FIELDS:
            np.testing.assert_allclose(getattr(batch, field)[i], getattr(one, field), atol=1e-14)
    np.testing.assert_array_equal(chain.position_jacobian(configurations), batch.J_x)
    np.testing.assert_array_equal(chain.line_jacobian(configurations), batch.J_L)
    np.testing.assert_allclose(
        chain.joint_lines(configurations)[3], chain.joint_lines(configurations[3]), atol=0
    )


def test_revolute_motor_turns_right_handed_and_prismatic_translates():
    # joint 1: about the vertical line through (1, 0, 0); joint 2: slide along y
    lines = [[0, 0, 1, *np.cross([1, 0, 0], [0, 0, 1])], [0, 1, 0, 0, 0, 0]]
    chain = SerialChain(lines, ["revolute", "prismatic"], np.eye(4), joint_names=["r", "p"])
    q = 0.7
    pose = chain.pose([q, 0.0])
    # the tip origin (0,0,0) turns by +q about z around (1, 0, 0)
    np.testing.assert_allclose(pose[:3, 3], [1 - np.cos(q), -np.sin(q), 0], atol=1e-15)
    rz = np.array([[np.cos(q), -np.sin(q), 0], [np.sin(q), np.cos(q), 0], [0, 0, 1]])
    np.testing.assert_allclose(pose[:3, :3], rz, atol=1e-15)
    np.testing.assert_allclose(chain.pose([0.0, 0.25])[:3, 3], [0, 0.25, 0], atol=1e-15)
    # the prismatic generator is (0, d) and carries no rotation
    np.testing.assert_allclose(chain.joint_lines([q, 0.3])[1], [0, 0, 0, *rz[:, 1]], atol=1e-15)
    np.testing.assert_allclose(chain.kinematics([q, 0.3]).J_w[:, 1], 0.0, atol=0)


def test_home_pose_and_motor_round_trip(chain):
    np.testing.assert_allclose(chain.pose(np.zeros(chain.dof)), chain.tip_home, atol=1e-14)
    rng = np.random.default_rng(5)
    for _ in range(20):
        pose = random_pose(rng)
        probe = SerialChain([[0, 0, 1, 0, 0, 0]], ["revolute"], pose, joint_names=["a"])
        np.testing.assert_allclose(probe.pose([0.0]), pose, atol=1e-14)
        m = ck.motor_from_pose(pose)
        assert abs(sum(c * c for c in m[:4]) - 1.0) < 1e-14


def test_carry_moves_points_as_the_pose(chain, configurations):
    x = np.array([0.3, -0.2, 0.5])
    for q in configurations[:10]:
        pose = chain.pose(q)
        carried = chain.carry(up(x), q)
        np.testing.assert_allclose(down(carried), pose[:3, :3] @ x + pose[:3, 3], atol=1e-13)
        # null: still a normalised point
        assert abs(float((carried | einf)["1"]) + 1.0) < 1e-13


def test_jacobians_match_central_finite_differences(chain, configurations):
    eps = 1e-6
    kin = chain.kinematics(configurations)
    for j in range(chain.dof):
        step = np.zeros(chain.dof)
        step[j] = eps
        plus, minus = (
            chain.kinematics(configurations + step),
            chain.kinematics(configurations - step),
        )
        fd_x = (plus.position - minus.position) / (2 * eps)
        fd_l = (plus.line - minus.line) / (2 * eps)
        np.testing.assert_allclose(kin.J_x[:, :, j], fd_x, atol=1e-6)
        np.testing.assert_allclose(kin.J_L[:, :, j], fd_l, atol=1e-6)


def test_casadi_autodiff_of_cga_expressions(chain, configurations):
    q = casadi.SX.sym("q", chain.dof)
    point = casadi.vertcat(*chain.symbolic_point(q))
    line = casadi.vertcat(*chain.symbolic_line(q))
    f = casadi.Function(
        "f", [q], [point, line, casadi.jacobian(point, q), casadi.jacobian(line, q)]
    )
    for qv in configurations[:8]:
        x, ln, jx, jl = (np.array(v) for v in f(qv))
        kin = chain.kinematics(qv)
        np.testing.assert_allclose(x.ravel(), kin.position, atol=1e-12)
        np.testing.assert_allclose(ln.ravel(), kin.line, atol=1e-12)
        np.testing.assert_allclose(jx, kin.J_x, atol=1e-12)
        np.testing.assert_allclose(jl, kin.J_L, atol=1e-12)


def test_conformal_position_jacobian_rows(chain, configurations):
    for q in configurations[:10]:
        kin = chain.kinematics(q)
        conf = chain.position_jacobian_conformal(q)
        assert conf.shape == (5, chain.dof)
        np.testing.assert_allclose(conf[:3], kin.J_x, atol=1e-13)
        np.testing.assert_allclose(conf[3], kin.position @ kin.J_x, atol=1e-12)
        np.testing.assert_allclose(conf[4], 0.0, atol=1e-13)
        # ERRATA: reversing the order gives -J; the symmetric part has no vector part (it is
        # the trivector x ∧ L'_j), so it gives a zero Jacobian
        x = chain.carry(up(chain.ee_point), q)
        for j, lj in enumerate(chain.joint_lines_multivector(q)):
            rev = (lj * x - x * lj) * 0.5
            sym = (x * lj + lj * x) * 0.5
            np.testing.assert_allclose(rev.coefficients[1:4], -kin.J_x[:, j], atol=1e-13)
            np.testing.assert_allclose(sym.grade(1).coefficients, 0.0, atol=1e-12)
            assert np.abs(sym.grade(3).coefficients).max() > 1e-6


def test_line_multivector_conventions():
    p, n = np.array([0.1, 0.4, -0.3]), np.array([0.0, 0.6, 0.8])
    line = plucker_multivector(np.r_[n, np.cross(p, n)])
    # the line passes through up(p): x·L = 0 there, not elsewhere
    assert np.abs((up(p) | line).coefficients).max() < 1e-15
    assert np.abs((up(p + np.array([1.0, 0.0, 0.0])) | line).coefficients).max() > 0.1
    np.testing.assert_allclose(
        blades_to_plucker(line.coefficients), np.r_[n, np.cross(p, n)], atol=1e-15
    )


def test_bad_q_raises_before_computation(chain):
    with pytest.raises(ShapeError):
        chain.pose(np.zeros(chain.dof + 1))
    with pytest.raises(ShapeError):
        chain.kinematics(np.zeros((2, 3, chain.dof)))
    with pytest.raises(ShapeError):
        chain.kinematics(np.zeros((4, chain.dof - 1)))
    q = np.zeros(chain.dof)
    q[2] = np.nan
    with pytest.raises(NonFiniteError) as info:
        chain.kinematics(q)
    assert info.value.index == (2,)
    batch = np.zeros((3, chain.dof))
    batch[1, 4] = np.inf
    with pytest.raises(NonFiniteError) as info:
        chain.pose(batch)
    assert info.value.index == (1, 4)
    with pytest.raises(NonFiniteError):
        chain.kinematics(batch)
    with pytest.raises(NonFiniteError):
        chain.motor(q)
    with pytest.raises(InvalidInputError):
        chain.carry(np.zeros(32), np.zeros(chain.dof))


def test_bad_chain_definition_raises():
    with pytest.raises(DegenerateGeometryError):
        SerialChain([[0, 0, 2, 0, 0, 0]], ["revolute"], np.eye(4), joint_names=["a"])
    with pytest.raises(DegenerateGeometryError):  # moment not orthogonal to the direction
        SerialChain([[0, 0, 1, 0, 0, 1]], ["revolute"], np.eye(4), joint_names=["a"])
    with pytest.raises(InvalidInputError):
        SerialChain([[0, 0, 1, 0, 0, 0]], ["spherical"], np.eye(4), joint_names=["a"])
    with pytest.raises(InvalidInputError):  # a pitch on a revolute joint
        SerialChain([[0, 0, 1, 0, 0, 0]], ["revolute"], np.eye(4), joint_names=["a"], pitch=[0.1])
    with pytest.raises(InvalidInputError):
        SerialChain([[0, 0, 1, 0, 0, 0]], ["revolute"], np.eye(4), joint_names=["a", "b"])
    with pytest.raises(ShapeError):
        SerialChain([[0, 0, 1, 0, 0]], ["revolute"], np.eye(4), joint_names=["a"])
    with pytest.raises(NonFiniteError):
        SerialChain([[0, 0, 1, 0, 0, 0]], ["revolute"], np.full((4, 4), np.nan), joint_names=["a"])
    with pytest.raises(InvalidInputError):  # no Pinocchio mapping on a hand-built chain
        SerialChain(
            [[0, 0, 1, 0, 0, 0]], ["revolute"], np.eye(4), joint_names=["a"]
        ).to_pinocchio_q([0.0])


def test_out_arguments_are_filled_in_place(chain, configurations):
    q = configurations[0]
    result = chain.kinematics(q)
    again = chain.kinematics(configurations[1], out=result)
    assert again is result
    fresh = chain.kinematics(configurations[1])
    for field in FIELDS:
        np.testing.assert_array_equal(getattr(result, field), getattr(fresh, field))
    batch = chain.kinematics(configurations[:3])
    chain.kinematics(configurations[3:6], out=batch)
    np.testing.assert_allclose(batch.J_L, chain.kinematics(configurations[3:6]).J_L, atol=1e-14)
    pose = np.empty((4, 4))
    assert chain.pose(q, out=pose) is pose
    np.testing.assert_array_equal(pose, chain.pose(q))
    with pytest.raises(InvalidInputError):  # a batch result for one configuration
        chain.kinematics(q, out=batch)
    with pytest.raises(InvalidInputError):  # a result of another chain
        chain.kinematics(q, out=random_chain(seed=4).kinematics(q))
    with pytest.raises(ShapeError):
        chain.pose(q, out=np.empty((4, 4), dtype=np.float32))
    with pytest.raises(ShapeError):
        chain.pose(q, out=np.empty((8, 8))[::2, ::2])


def test_closed_form_line_action_equals_motor_sandwich():
    rng = np.random.default_rng(9)
    for _ in range(50):
        motor = ck.motor_from_pose(random_pose(rng))
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        line = (*n, *np.cross(rng.normal(size=3), n))
        by_products = ck.sandwich_line(motor, *line)  # M L ~M by two motor products
        closed = ck.map_line(ck.rigid_map(motor), *line)
        np.testing.assert_allclose(closed, by_products, atol=1e-14)
        generic = motor_multivector(motor).sandwich(plucker_multivector(line))
        np.testing.assert_allclose(blades_to_plucker(generic.coefficients), by_products, atol=1e-14)


@pytest.mark.parametrize(
    ("tip_home", "what"),
    [
        (np.diag([2.0, 2.0, 2.0, 1.0]), "not orthonormal"),
        (np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [3, 3, 3, 1.0]]), "last row"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "reflection"),
        (np.array([[1, 0.1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]), "orthonormal"),
    ],
)
def test_tip_home_must_be_a_rigid_transform(tip_home: np.ndarray, what: str) -> None:
    with pytest.raises(InvalidInputError, match=what):
        SerialChain([[0, 0, 1, 0, 0, 0]], ["revolute"], tip_home, joint_names=["a"])


def test_rigid_tip_home_is_kept_and_limits_must_be_ordered() -> None:
    rng = np.random.default_rng(3)
    pose = random_pose(rng)
    probe = SerialChain([[0, 0, 1, 0, 0, 0]], ["revolute"], pose, joint_names=["a"])
    assert np.allclose(probe.pose([0.0]), pose, rtol=0.0, atol=1e-14)
    with pytest.raises(InvalidInputError, match=r"joint 'b': lower limit 1.0 > upper limit -1.0"):
        SerialChain(
            [[0, 0, 1, 0, 0, 0]] * 2,
            ["revolute"] * 2,
            np.eye(4),
            joint_names=["a", "b"],
            lower=[0.0, 1.0],
            upper=[0.0, -1.0],
        )
    with pytest.raises(InvalidInputError, match="limits"):
        SerialChain([[0, 0, 1, 0, 0, 0]], ["revolute"], np.eye(4), joint_names=["a"], lower=["x"])


def test_results_of_several_calls_do_not_alias(chain, configurations):
    """Each one-configuration result owns its buffer; out= overwrites only the one passed."""
    kept = [chain.kinematics(q) for q in configurations[:4]]
    batch = chain.kinematics(configurations[:4])
    for i, result in enumerate(kept):
        for field in FIELDS:
            np.testing.assert_array_equal(getattr(result, field), getattr(batch, field)[i])
    J_x = kept[0].J_x  # a view taken before out= overwrites the buffer follows it
    chain.kinematics(configurations[5], out=kept[0])
    np.testing.assert_array_equal(J_x, chain.kinematics(configurations[5]).J_x)
    np.testing.assert_array_equal(kept[1].J_x, batch.J_x[1])
    changed = dataclasses.replace(kept[2], J_x=np.zeros_like(kept[2].J_x))
    np.testing.assert_array_equal(changed.J_L, batch.J_L[2])
    assert not changed.J_x.any()
