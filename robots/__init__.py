"""Robot models for the studies: ``robots.load(name)`` → :class:`RobotEntry` (Pinocchio model,
visual geometry, named serial chains with limits, nominal configuration and world placement).

Names: ``paper_arm``, ``paper_biped``, ``ur5``, ``panda``, ``talos_legs`` (see robots/README.md).
Needs Pinocchio and example-robot-data (the ``study`` extra).
"""

from robots.entry import ChainSpec, RobotEntry
from robots.registry import load, names

__all__ = ["ChainSpec", "RobotEntry", "load", "names"]
