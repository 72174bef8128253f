"""IPNS ↔ OPNS conversion: exact inverses and the documented orientation signs."""

from __future__ import annotations

import numpy as np

from cgactl import I, Multivector, einf, up
from cgactl.entities import ipns_to_opns, line, opns_to_ipns, plane


def test_conversions_are_inverse_and_follow_eq_11() -> None:
    rng = np.random.default_rng(3)
    A = Multivector(rng.normal(size=32))
    assert ipns_to_opns(opns_to_ipns(A)).isclose(A)
    assert opns_to_ipns(ipns_to_opns(A)).isclose(A)
    assert opns_to_ipns(A).isclose(I * A)  # π = I π* (eq. 11)
    assert ipns_to_opns(A).isclose(A.dual())


def test_documented_orientation_signs() -> None:
    rng = np.random.default_rng(4)
    for _ in range(10):
        p = rng.normal(size=(3, 3))
        cross = np.cross(p[1] - p[0], p[2] - p[0])
        k = np.linalg.norm(cross)
        n = cross / k
        plane_ipns = opns_to_ipns(up(p[0]) ^ up(p[1]) ^ up(p[2]) ^ einf)
        assert plane_ipns.isclose(plane(n, n @ p[0]) * k, atol=1e-12)
        length = np.linalg.norm(p[1] - p[0])
        line_ipns = opns_to_ipns(up(p[0]) ^ up(p[1]) ^ einf)
        assert line_ipns.isclose(line(p[0], p[1] - p[0]) * length, atol=1e-12)
