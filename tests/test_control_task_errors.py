"""Eq. 29/35/38 in CGA (cgactl Multivectors) against the clifford package, the fast numpy path
against the CGA path (1e-12), and the printed eq. 31 that vanishes identically."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import Ie, Multivector, einf
from cgactl.control.task_errors import (
    orientation_error_cga,
    position_command_cga,
    position_error_cga,
    position_lyapunov_cga,
    printed_eq31_command,
)
from cgactl.entities.line import blades_to_plucker, plucker_multivector, plucker_to_blades

RNG = np.random.default_rng(11)
SAMPLES = [(RNG.normal(size=3), RNG.normal(size=3)) for _ in range(8)]


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


@pytest.mark.parametrize(("x_p", "x_ref"), SAMPLES)
def test_eq29_matches_clifford(x_p: np.ndarray, x_ref: np.ndarray) -> None:
    import clifford.g3c as cf

    ours = position_error_cga(x_p, x_ref)

    def cvec(v):
        return v[0] * cf.e1 + v[1] * cf.e2 + v[2] * cf.e3

    theirs = (cf.up(cvec(x_ref)) ^ cf.up(cvec(x_p))) | cf.einf
    names = ["e1", "e2", "e3", "e4", "e5"]
    np.testing.assert_allclose(
        [ours[n] for n in names], [theirs[(i + 1,)] for i in range(5)], atol=1e-12
    )
    assert ours.grades() == (1,)


@pytest.mark.parametrize(("x_p", "x_ref"), SAMPLES)
def test_numpy_path_equals_cga_path(x_p: np.ndarray, x_ref: np.ndarray) -> None:
    eps = position_error_cga(x_p, x_ref)
    np.testing.assert_allclose(eps.coefficients[1:4], x_p - x_ref, atol=1e-12)
    # the rest is ½(|x_p|² − |x_ref|²) e∞ and there is no e0 part (not a conformal point)
    half = 0.5 * (x_p @ x_p - x_ref @ x_ref)
    assert (eps - Multivector.vector(x_p - x_ref) - einf * half).isclose(0.0, atol=1e-12)
    d = x_p - x_ref
    assert position_lyapunov_cga(x_p, x_ref) == pytest.approx(0.5 * d @ d, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize(("x_p", "x_ref"), SAMPLES)
def test_printed_eq31_vanishes_and_corrected_form_is_the_standard_law(
    x_p: np.ndarray, x_ref: np.ndarray
) -> None:
    xdot_ref = RNG.normal(size=3)
    printed = printed_eq31_command(x_p, x_ref, xdot_ref, 1.7)
    np.testing.assert_array_equal(printed, np.zeros(5))  # exactly zero, as ERRATA says
    corrected = position_command_cga(x_p, x_ref, xdot_ref, 1.7)
    np.testing.assert_allclose(corrected, xdot_ref - 1.7 * (x_p - x_ref), atol=1e-12)
    assert np.linalg.norm(corrected) > 1e-3  # the sample is not trivially zero


@pytest.mark.parametrize("seed", range(4))
def test_plucker_bivector_is_the_translated_direction_bivector(seed: int) -> None:
    rng = np.random.default_rng(seed)
    p, n = rng.normal(size=3), _unit(rng.normal(size=3))
    plucker = np.concatenate([n, np.cross(p, n)])
    L = plucker_multivector(plucker)
    T = 1.0 - Multivector.vector(p) * einf * 0.5  # T_p = 1 − ½ p e∞ (ERRATA eq. 18)
    expected = T * (Multivector.vector(n) * Ie) * ~T
    assert L.isclose(expected, atol=1e-12)
    np.testing.assert_allclose(blades_to_plucker(L.coefficients), plucker, atol=1e-14)


@pytest.mark.parametrize("mode", ["direction", "line"])
def test_orientation_error_numpy_equals_cga(mode: str) -> None:
    for _ in range(5):
        lines = []
        for _ in range(2):
            p, n = RNG.normal(size=3), _unit(RNG.normal(size=3))
            lines.append(np.concatenate([n, np.cross(p, n)]))
        ours = lines[0] - lines[1]  # Plücker differences
        if mode == "direction":
            ours = ours[:3]
        np.testing.assert_allclose(orientation_error_cga(mode, *lines), ours, atol=1e-12)
        assert ours.shape == ((3,) if mode == "direction" else (6,))


@pytest.mark.parametrize(("x_p", "x_ref"), SAMPLES)
def test_compiled_cga_path_equals_multivector_path(x_p: np.ndarray, x_ref: np.ndarray) -> None:
    from cgactl.control.task_errors import (
        orientation_error_cga,
        orientation_error_cga_fast,
        position_error_cga_fast,
    )

    np.testing.assert_allclose(
        position_error_cga_fast(x_p, x_ref),
        position_error_cga(x_p, x_ref).coefficients[1:4],
        atol=1e-12,
    )
    n, n_ref = _unit(x_p + 0.1), _unit(x_ref - 0.2)
    line = np.concatenate([n, np.cross(x_p, n)])
    ref_line = np.concatenate([n_ref, np.cross(x_ref, n_ref)])

    np.testing.assert_allclose(
        plucker_to_blades(line), plucker_multivector(line).coefficients, rtol=0.0, atol=1e-15
    )
    np.testing.assert_array_equal(blades_to_plucker(plucker_to_blades(line)), line)
    for mode in ("direction", "line"):
        np.testing.assert_allclose(
            orientation_error_cga_fast(mode, line, ref_line),
            orientation_error_cga(mode, line, ref_line),
            atol=1e-15,
        )
