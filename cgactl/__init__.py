"""cgactl: robot kinematics and pose control in Conformal Geometric Algebra G(4,1).

Conventions (docs/conventions.md): e1..e4 square to +1 and e5 to -1, ``einf = e4 + e5``,
``e0 = (e5 - e4)/2`` (einf·e0 = -1), ``|`` is the Hestenes inner product, motors
``M = exp(-q L/2)`` rotate right-handed about their line, and points are ``up(x)``.
"""

from cgactl.conformal import E, I, Ie, down, e0, e1, e2, e3, e4, e5, einf, up
from cgactl.errors import CgaError
from cgactl.multivector import Multivector

__all__ = [
    "CgaError",
    "E",
    "I",
    "Ie",
    "Multivector",
    "down",
    "e0",
    "e1",
    "e2",
    "e3",
    "e4",
    "e5",
    "einf",
    "up",
]
__version__ = "0.1.0"
