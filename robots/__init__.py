"""Robot models for the studies: ``robots.load(name)`` → :class:`RobotEntry` (Pinocchio model,
visual geometry, named serial chains with limits, nominal configuration and world placement).

Names: ``paper_arm``, ``paper_biped``, ``ur5``, ``panda``, ``talos_legs`` (``robots/*.toml``,
see robots/README.md) and the plugins of the entry-point group ``cgactl.robots``.
Needs Pinocchio and example-robot-data (the ``study`` extra).
"""

from cgactl.robots.entry import ChainSpec, RobotEntry
from cgactl.robots.registry import ROBOTS, RobotFile, load, names

__all__ = ["ROBOTS", "ChainSpec", "RobotEntry", "RobotFile", "load", "names"]
