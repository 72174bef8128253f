"""IPNS ↔ OPNS conversion of conformal entities.

Convention (eq. 11, ``π = I π*``): ``opns_to_ipns(A) = A I`` and ``ipns_to_opns(a) = a I⁻¹``
(= ``a.dual()``), with ``I = e12345`` (I² = -1, central in G(4,1)). The two maps are exact
inverses. With this sign the orientation carries over as follows (points ``x_i = up(p_i)``):

- ``opns_to_ipns(x1∧x2∧x3∧e∞) = +k (n + d e∞)`` with ``k = |(p2-p1)×(p3-p1)| > 0`` and
  ``n`` along ``(p2-p1)×(p3-p1)`` (eq. 10-11);
- ``opns_to_ipns(x1∧x2∧e∞) = +|p2-p1| L`` with ``L`` the IPNS line through p1 with direction
  ``(p2-p1)/|p2-p1|`` (eq. 13);
- spheres ``opns_to_ipns(x1∧x2∧x3∧x4)`` carry the sign of the orientation of the four points;
  the constructors normalise spheres to weight ``-s·e∞ = +1``.
"""

from __future__ import annotations

from cgactl.conformal import I_INV, I
from cgactl.entities._common import multivector
from cgactl.multivector import Multivector


def opns_to_ipns(blade: Multivector) -> Multivector:
    """IPNS form ``A I`` of an OPNS (outer product null space) blade ``A``."""
    return multivector(blade, "blade") * I


def ipns_to_opns(blade: Multivector) -> Multivector:
    """OPNS form ``a I⁻¹`` (the conformal dual) of an IPNS blade ``a``."""
    return multivector(blade, "blade") * I_INV
