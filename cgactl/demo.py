"""A short printed tour of the algebra: ``cgactl demo``."""

from __future__ import annotations

import numpy as np

from cgactl import E, Ie, down, e0, e1, e2, einf, up


def main(argv: list[str]) -> int:
    """Print a few identities of the conformal model with their numbers."""
    del argv
    x = up(np.array([1.0, 2.0, 3.0]))
    y = up(np.array([0.5, -1.0, 2.0]))
    print("conformal point up([1, 2, 3]) =", x)
    print("x² (a point is null)           =", x * x)
    print("einf·e0                         =", einf | e0)
    print("x·y = -½|x - y|²               =", x | y)
    print("eq. 6: (y ∧ x)·einf = x - y    =", (y ^ x) | einf)
    print("E = e45 = einf ∧ e0             =", E)
    rotor = np.cos(np.pi / 4) - np.sin(np.pi / 4) * (e1 ^ e2)  # 90° about +z
    print("rotor 90° about z applied to e1 =", rotor * e1 * ~rotor)
    translator = 1 - 0.5 * (e1 * 2.0) * einf  # by +2 along x (corrected eq. 18)
    print("translate [1, 2, 3] by +2 e1    =", down(translator * x * ~translator))
    print("Euclidean pseudoscalar Ie       =", Ie)
    return 0
