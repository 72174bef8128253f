"""CgaIK.solve_tasks (IK to geometric primitives) and its two baselines, every solved target
judged independently: the residual recomputed in closed form (distance point-plane, offset of
a point from a line, distance to a sphere's centre) in numpy from Pinocchio's frame placement."""

from __future__ import annotations

import numpy as np
import pytest
from ik_fixtures import pinocchio_pose

from cgactl.baselines.ik_loop import LoopSettings
from cgactl.baselines.ik_nlp_tasks import NlpTaskIK
from cgactl.baselines.ik_tasks import PinocchioTaskIK
from cgactl.control.tasks import AbovePlane, DirectionTask, PointOnPlane
from cgactl.errors import InvalidInputError
from cgactl.ik import TASK_TOLERANCE, CgaIK
from cgactl.studies.ik_benchmark.chains import BASE_FRAME, TIP_FRAME, load_chain
from cgactl.studies.ik_benchmark.primitives import FAMILIES, sample_targets


def closed_form(chain, target, q):
    """The target's residual rows by Pinocchio at q (the test's own geometry)."""
    pose = pinocchio_pose(chain, q)
    x = pose[:3, :3] @ chain.chain.ee_point + pose[:3, 3]
    axis = pose[:3, :3] @ np.asarray(chain.chain.ee_line)[:3]
    p, n = target.point, target.direction
    if target.family == "pen":  # signed distance to the plane, axis along the normal
        return np.concatenate([[np.dot(x - p, n)], axis - n])
    if target.family == "look_at":  # P's offset from the tool axis, distance to the sphere
        offset = (p - x) - np.dot(p - x, axis) * axis
        return np.concatenate([offset, [np.sqrt(np.sum((x - p) ** 2)) - target.radius]])
    # peg: the tool axis along the line, the tool point's offset from the line
    offset = (x - p) - np.dot(x - p, n) * n
    return np.concatenate([axis - n, offset])


def _starts(chain, rng, n):
    return chain.sample_lower + (chain.sample_upper - chain.sample_lower) * rng.random(
        (n, chain.dof)
    )


@pytest.mark.parametrize("name", ["ur5", "panda"])
@pytest.mark.parametrize("family", FAMILIES)
def test_every_solved_primitive_holds_by_pinocchio(name, family):
    chain = load_chain(name)
    solver = CgaIK(chain.chain, lower=chain.lower, upper=chain.upper, iterations=40)
    for sample in range(12):
        _, targets, rng = sample_targets(chain, 0, sample)
        target = targets[family]
        result = solver.solve_tasks(target.tasks(), chain.mid, _starts(chain, rng, 50))
        assert result.converged, (sample, result)
        reached = closed_form(chain, target, result.q)
        assert np.abs(reached).max() <= TASK_TOLERANCE
        assert np.abs(result.residual).max() <= TASK_TOLERANCE
        assert np.all(result.q >= chain.sample_lower) and np.all(result.q <= chain.sample_upper)


@pytest.mark.parametrize("family", FAMILIES)
def test_the_baselines_solve_the_same_targets(family):
    chain = load_chain("panda")
    pin_ik = PinocchioTaskIK(
        chain.model, TIP_FRAME, BASE_FRAME, chain.lower, chain.upper,
        LoopSettings(iterations=40, tolerance=TASK_TOLERANCE),
        ee_point=chain.chain.ee_point, ee_line=chain.chain.ee_line,
    )  # fmt: skip
    nlp = NlpTaskIK(chain.chain, chain.lower, chain.upper, iterations=30)
    for sample in range(2):
        _, targets, rng = sample_targets(chain, 3, sample)
        target = targets[family]
        starts = _starts(chain, rng, 10)
        for solver in (pin_ik, nlp):
            result = solver.solve_tasks(target.tasks(), chain.mid, starts)
            assert result.converged
            assert np.abs(closed_form(chain, target, result.q)).max() <= TASK_TOLERANCE


def test_free_directions_stay_free():
    """A seed that already satisfies the tasks is returned as it is, though its tip is not at
    the anchor the target was built from: no full pose is invented."""
    chain = load_chain("panda")
    solver = CgaIK(chain.chain, lower=chain.lower, upper=chain.upper)
    q, targets, _ = sample_targets(chain, 0, 4)
    for target in targets.values():
        result = solver.solve_tasks(target.tasks(), q)
        assert result.converged and result.iterations == 0
        assert np.array_equal(result.q, q)
    pen = targets["pen"]
    tip = pinocchio_pose(chain, q)[:3, 3]
    assert np.linalg.norm(tip - pen.point) > 1e-3  # the anchor was moved within the plane


def test_a_plane_beyond_reach_is_not_converged_and_gives_its_residual():
    chain = load_chain("ur5")
    solver = CgaIK(chain.chain, lower=chain.lower, upper=chain.upper, iterations=40)
    rng = np.random.default_rng(0)
    plane = PointOnPlane(normal=[1.0, 0.0, 0.0], offset=3.0)  # ur5 reaches about 1 m
    result = solver.solve_tasks([plane], chain.mid, _starts(chain, rng, 3))
    assert not result.converged and result.restarts == 3
    x = pinocchio_pose(chain, result.q)[:3, 3]
    np.testing.assert_allclose(result.residual, [x[0] - 3.0], atol=1e-12)
    assert 1.5 < -result.residual[0] < 3.0  # it got as near as the arm reaches


def test_bad_task_lists_are_refused():
    chain = load_chain("ur5")
    solver = CgaIK(chain.chain)
    with pytest.raises(InvalidInputError, match="non-empty"):
        solver.solve_tasks([], chain.mid)
    with pytest.raises(InvalidInputError, match="reference"):
        solver.solve_tasks([DirectionTask()], chain.mid)
    with pytest.raises(InvalidInputError, match="equality"):
        solver.solve_tasks([AbovePlane(normal=[0, 0, 1.0], offset=0.0)], chain.mid)
    with pytest.raises(InvalidInputError, match="tolerance"):
        solver.solve_tasks([PointOnPlane(normal=[0, 0, 1.0], offset=0.2)], chain.mid,
                           tolerance=0.0)  # fmt: skip


def test_the_task_nlp_is_built_once_per_chain_and_types_and_keeps_no_state(monkeypatch):
    """Two task solvers of one chain share the built NLP of a list of task types (casadi's jit
    costs seconds per build); a solver on an NLP built afresh gives the same bits."""
    from cgactl.baselines import ik_nlp

    chain = load_chain("panda")
    first = NlpTaskIK(chain.chain, chain.lower, chain.upper, iterations=30)
    again = NlpTaskIK(chain.chain, chain.lower, chain.upper, iterations=30)
    _, targets, rng = sample_targets(chain, 5, 0)
    tasks = targets["pen"].tasks()
    starts = _starts(chain, rng, 4)
    a = first.solve_tasks(tasks, chain.mid, starts)
    again.solve_tasks(targets["look_at"].tasks(), chain.mid, starts)
    kinds = tuple(t.type for t in tasks)
    assert again._nlp(kinds)[0] is first._nlp(kinds)[0]
    monkeypatch.setattr(ik_nlp, "_BUILT", {})
    fresh = NlpTaskIK(chain.chain, chain.lower, chain.upper, iterations=30)
    b = fresh.solve_tasks(tasks, chain.mid, starts)
    assert fresh._nlp(kinds)[0] is not first._nlp(kinds)[0]
    assert (a.converged, a.iterations, a.restarts) == (b.converged, b.iterations, b.restarts)
    np.testing.assert_array_equal(a.q, b.q)
