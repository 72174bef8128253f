"""The compiled control path (cgactl.control.compiled) against the Python objects and numpy:
the Jacobi SVD and pseudo-inverses against LAPACK, one step against TrackingController.step for
every law the compiled step takes (the task-list engine over the law's task list), the
reference forms against their sample methods, whole
runs (ZOH and RK4) on both paths, the path switch, and the same errors on both paths."""

from __future__ import annotations

import itertools
import os
import subprocess
import sys

import numpy as np
import pytest

from cgactl import SerialChain, robots
from cgactl.control import (
    BipedHipReference,
    CallableReference,
    CircleReference,
    DampedPinv,
    OscillationReference,
    OutAndBackReference,
    PlainPinv,
    SetPoint,
    TaskLaw,
    TrackingController,
    in_base_frame,
    simulate,
    transformed,
)
from cgactl.control.compiled import CompiledTaskStep, layout, linalg, reference, use_path
from cgactl.control.dls import manipulability, svd_pinv
from cgactl.errors import CgaError, ShapeError, SimulationError, UnknownNameError

CHAIN = robots.load("paper_arm").cga_chain("arm")
RNG = np.random.default_rng(7)
SHAPES = [(3, 6), (5, 6), (6, 6), (9, 6), (2, 7), (6, 3), (3, 3)]


def _scratch(m: int, n: int) -> tuple[np.ndarray, ...]:
    big = max(m, n, 9)
    return np.zeros((big, big)), np.zeros((big, big)), np.zeros(big), np.zeros(big)


@pytest.mark.parametrize(("m", "n"), SHAPES)
def test_jacobi_singular_values_and_pinv_match_lapack(m: int, n: int) -> None:
    J = RNG.normal(size=(m, n))
    rank_deficient = J.copy()
    rank_deficient[-1] = 0.3 * J[0] + 0.7 * J[-2 if m > 1 else 0]
    for M in (J, rank_deficient):
        W, V, s, sig = _scratch(m, n)
        count = linalg.singular_values(M, m, n, W, V, sig)
        want = np.linalg.svd(M, compute_uv=False)
        np.testing.assert_allclose(np.sort(sig[:count])[::-1], want, rtol=0, atol=1e-14)
        for alpha in (0.0, 1e-2):
            P = np.zeros((n, 9))
            assert linalg.pinv(M, m, n, alpha, 1e-10, P, W, V, s, sig) == min(m, n)
            scale = 1.0 + np.abs(svd_pinv(M, alpha, 1e-10)).max()
            # a rank-deficient M under damping: LAPACK's rounding-level σ gets gain 1/α
            tol = 1e-13 if alpha > 0 and M is rank_deficient else 1e-14
            np.testing.assert_allclose(P[:n, :m], svd_pinv(M, alpha, 1e-10), atol=tol * scale)
        G = np.zeros((9, 9))
        rows = min(m, n)
        h = linalg.manipulability(M[:rows], rows, n, G)
        if M is rank_deficient and rows == m:  # √(a rounding-level determinant) on both sides
            assert max(h, manipulability(M[:rows])) < 1e-6
        else:
            assert h == pytest.approx(manipulability(M[:rows]), rel=1e-12, abs=1e-14)


def test_jacobi_reports_non_finite_input() -> None:
    J = np.eye(3)
    J[1, 1] = np.nan
    W, V, _, sig = _scratch(3, 3)
    assert linalg.singular_values(J, 3, 3, W, V, sig) == -1


LAWS = [
    TaskLaw(
        k1=k1,
        k2=k2,
        orientation_mode=mode,
        combination=comb,
        pinv=pinv,
        h_measure=hm,
        error_path=path,
    )
    for (mode, comb, pinv, hm, path), (k1, k2) in zip(
        itertools.product(
            ("direction", "line"),
            ("stacked", "priority", "position", "orientation"),
            (DampedPinv(), DampedPinv(0.02, 0.5, "squared"), PlainPinv()),
            ("position", "task"),
            ("cga", "numpy"),
        ),
        itertools.cycle([(1.0, 2.0), (np.array([1.0, 2.0, 3.0]), 2.5)]),
    )
]
QS = [np.zeros(6), np.array([0.3, -0.2, 0.5, 0.7, -0.4, 1.0]), np.array([0, 0, 0, 0, 1e-9, 0.0])]


@pytest.mark.parametrize("law", LAWS, ids=lambda law: repr(law)[8:60])
def test_compiled_step_equals_the_python_step(law: TaskLaw) -> None:
    controller = TrackingController(CHAIN, law)
    for q, t in itertools.product(QS, (0.0, 0.3)):
        sample = OscillationReference(
            np.array([0.6, 0.1, 0.7]), np.array([0, 1.0, 0]), 0.2, 3.0,
            np.array([0.0, 0.6, -0.8]),
        ).sample(t)  # fmt: skip
        with use_path("python"):
            want = controller.step(t, q, sample)
        got = controller.step(t, q, sample)
        assert type(got.info).__name__ == "CompiledSolveInfo"  # the task-list engine's step
        scale = max(1.0, float(np.abs(want.qdot).max()))
        np.testing.assert_allclose(got.qdot, want.qdot, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(got.pose, want.pose, rtol=0, atol=1e-14)
        np.testing.assert_allclose(got.e_p, want.e_p, atol=1e-15)
        np.testing.assert_allclose(got.e_o, want.e_o, atol=1e-15)
        for name in layout.DIAG_NAMES:
            want_value = getattr(want, name)
            assert getattr(got, name) == pytest.approx(want_value, rel=1e-12, abs=1e-14), name
        task, task_want = got.info.task, want.info.task
        for name in ("J", "v", "J_x", "v_p", "J_o", "v_o", "J_independent"):
            np.testing.assert_allclose(getattr(task, name), getattr(task_want, name), rtol=0,
                                       atol=1e-14, err_msg=name)  # fmt: skip


def test_compiled_step_flags_a_non_finite_state() -> None:
    step = CompiledTaskStep(TrackingController(CHAIN, TaskLaw()))
    ref = step.load_reference(CircleReference().sample(0.0))
    assert step(0.0, np.array([0.0, np.nan, 0, 0, 0, 0]), ref) == layout.FAIL_Q


def test_compiled_step_converts_or_refuses_other_q() -> None:
    """A q of another type, layout or byte order is converted first (the same q̇ as
    float64), a q of the wrong shape is refused by name."""
    q = [0.3, -0.2, 0.5, 0.7, -0.4, 1.0]
    q_strided = np.zeros(12)
    q_strided[::2] = q
    results = []
    swapped = np.array(q, dtype=">f8")
    ref = CircleReference().sample(0.0)
    for given in (np.array(q), q, q_strided[::2], swapped):  # a fresh step each: it warm-starts
        out = TrackingController(CHAIN, TaskLaw()).step(0.0, given, ref)
        assert type(out.info).__name__ == "CompiledSolveInfo"
        results.append(out.qdot.copy())
    for result in results[1:]:
        np.testing.assert_array_equal(result, results[0])
    with pytest.raises(ShapeError, match="q"):
        TrackingController(CHAIN, TaskLaw()).step(0.0, np.zeros(5), ref)


BASE = np.array([[0.0, -1, 0, 0.1], [1, 0, 0, -0.2], [0, 0, 1, 0.3], [0, 0, 0, 1]])
REFERENCES = [
    SetPoint(np.array([0.5, 0.1, 0.9]), np.array([0.0, 0.6, -0.8])),
    CircleReference(),
    CircleReference(np.array([0.1, 0.2, 0.3]), 0.2, -1.5, "zx", 0.4, np.array([1.0, 0, 0])),
    BipedHipReference.vertical(),
    BipedHipReference.elliptical(),
    OscillationReference(np.array([0.6, 0, 0.7]), np.array([0, 0, 1.0]), 0.1, 2.0, np.ones(3)),
    OutAndBackReference(np.array([1.2, 0, 0.3]), np.array([1.0, 0, 0]), 0.25, 4.0, -np.ones(3)),
    in_base_frame(transformed(CircleReference(), BASE), BASE @ BASE),
]


@pytest.mark.parametrize("ref", REFERENCES, ids=lambda r: type(r).__name__)
def test_reference_forms_sample_like_the_python_references(ref: object) -> None:
    params = reference.reference_params(ref)
    assert params is not None
    out = np.zeros(layout.REF_SIZE)
    for t in np.linspace(0.0, 6.0, 37):
        assert reference.sample(params, t, out) == layout.OK
        s = ref.sample(t)  # type: ignore[attr-defined]
        want = np.concatenate([s.position, s.velocity, s.direction, s.direction_rate])
        np.testing.assert_allclose(out, want, rtol=0, atol=1e-14)


def test_a_callable_reference_has_no_compiled_form() -> None:
    wrapped = CallableReference(lambda t: CircleReference().sample(t))
    assert reference.reference_params(wrapped) is None


@pytest.mark.parametrize("integrator", ["zoh", "rk4"])
@pytest.mark.parametrize("combination", ["stacked", "priority"])
def test_whole_runs_agree_on_both_paths(integrator: str, combination: str) -> None:
    controller = TrackingController(CHAIN, TaskLaw(combination=combination, error_path="cga"))
    args = {"dt": 1e-2, "duration": 3.0, "integrator": integrator, "lower": -2.0, "upper": 2.0}
    fast = simulate(controller, CircleReference(), np.zeros(6), **args)
    with use_path("python"):
        slow = simulate(controller, CircleReference(), np.zeros(6), **args)
    assert (fast.path, slow.path) == ("compiled", "python")
    for name in ("q", "qdot", "pose", "position", "direction", "ref_position", "ref_velocity",
                 "ref_direction", "e_p", "e_o", "V_p", "V_o", "alpha", "h", "manipulability",
                 "sigma_min", "condition", "limit_margin"):  # fmt: skip
        np.testing.assert_allclose(getattr(fast, name), getattr(slow, name), rtol=0, atol=1e-12)


def test_path_switch_context_and_environment() -> None:
    controller = TrackingController(CHAIN, TaskLaw())

    def path(ref: object) -> str:
        return simulate(controller, ref, np.zeros(6), dt=0.1, duration=0.2).path  # type: ignore[arg-type]

    assert path(CircleReference()) == "compiled"
    assert path(CallableReference(lambda t: CircleReference().sample(t))) == "python"
    with use_path("python"):
        assert path(CircleReference()) == "python"
    with pytest.raises(UnknownNameError), use_path("fast"):
        pass
    code = (
        "import numpy as np; from cgactl import robots; from cgactl.control import *;"
        "c = TrackingController(robots.load('paper_arm').cga_chain('arm'), TaskLaw());"
        "print(simulate(c, CircleReference(), np.zeros(6), dt=0.1, duration=0.2).path)"
    )
    env = {**os.environ, "CGACTL_PATH": "python"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == "python", out.stderr


def _both(fn):  # type: ignore[no-untyped-def]
    """``fn()``'s exception on the compiled and on the Python path."""
    errors = []
    for path in ("auto", "python"):
        with use_path(path), pytest.raises(CgaError) as info:
            fn()
        errors.append(info.value)
    return errors


def _slider() -> SerialChain:
    """Three prismatic joints along x, y, z: a linear plant whose error grows by 1 − k·dt."""
    lines = np.hstack([np.eye(3), np.zeros((3, 3))])
    return SerialChain(lines, ["prismatic"] * 3, np.eye(4), joint_names=["x", "y", "z"])


def test_bad_input_gives_the_same_errors_on_both_paths() -> None:
    controller = TrackingController(CHAIN, TaskLaw())
    nan_q = np.array([0.0, np.nan, 0, 0, 0, 0])
    a, b = _both(lambda: simulate(controller, CircleReference(), nan_q, dt=0.01, duration=0.1))
    assert type(a) is type(b) is SimulationError
    assert str(a) == str(b) and "step 0" in str(a) and "index 1" in str(a)
    a, b = _both(lambda: simulate(controller, CircleReference(), np.zeros(5), duration=0.1))
    assert type(a) is type(b) is ShapeError and str(a) == str(b)
    for integrator in ("zoh", "rk4"):  # k·dt = 3: the error is multiplied by −2 every step
        slide = TrackingController(_slider(), TaskLaw(k1=300.0, combination="position"))
        target = SetPoint(np.array([0.1, -0.2, 0.3]))
        args = {"dt": 0.01, "duration": 30.0, "integrator": integrator}
        a, b = _both(lambda c=slide, r=target, a=args: simulate(c, r, np.zeros(3), **a))
        assert type(a) is type(b) is SimulationError
        assert str(a) == str(b) and a.step == b.step > 100, (str(a), str(b))
