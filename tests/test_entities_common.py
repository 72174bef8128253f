"""cgactl.entities._common.translated: the translator sandwich T X T̃ (corrected eq. 18)."""

from __future__ import annotations

import numpy as np
import pytest

from cgactl import einf, sphere, sphere_center_radius, up
from cgactl.entities._common import translated
from cgactl.multivector import Multivector


@pytest.mark.parametrize("seed", range(5))
def test_grade1_closed_form_equals_the_sandwich(seed: int) -> None:
    rng = np.random.default_rng(seed)
    a = rng.normal(size=3)
    X = Multivector(np.r_[0.0, rng.normal(size=5), np.zeros(26)])  # any vector
    T = 1.0 - 0.5 * (Multivector.vector(a) * einf)
    assert translated(X, a).isclose(T * X * ~T, atol=1e-12)
    # and a bivector goes through the generic sandwich
    B = Multivector(np.r_[np.zeros(6), rng.normal(size=10), np.zeros(16)])
    assert translated(B, a).isclose(T * B * ~T, atol=1e-12)


def test_points_and_spheres_move_by_plus_a_far_from_the_origin() -> None:
    a = np.array([1e5, -2e5, 3e4])
    assert translated(up(np.array([1.0, 2.0, 3.0])), a).isclose(
        up(np.array([1.0, 2.0, 3.0]) + a), atol=1e-12 * 1e11
    )
    centre, radius = sphere_center_radius(translated(sphere(np.zeros(3), 2.5), a))
    np.testing.assert_allclose(centre, a, rtol=0.0, atol=1e-9)
    assert radius == pytest.approx(2.5, abs=1e-5)  # ρ² sits beside ½|c|² ≈ 2.5e10: ~ε|c|²/ρ
