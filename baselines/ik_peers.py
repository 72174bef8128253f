"""What the IK peers (TRAC-IK, the Robotics Toolbox, EAIK) share: importing an optional peer
package with one clear error naming the extra, and the chain's URDF without its ``<visual>``,
``<collision>`` and ``<inertial>`` elements (the Robotics Toolbox resolves the mesh paths and
fails on example-robot-data's ``package://`` ones; KDL warns on a root link with an inertia;
the kinematics needs none of them)."""

from __future__ import annotations

import importlib
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import ModuleType

from cgactl.baselines.errors import MissingDependencyError

#: The cgactl extra that brings every peer package.
PEER_EXTRA = "ik-peers"


def import_peer(module: str, package: str) -> ModuleType:
    """``module``, or :class:`MissingDependencyError` naming the ``ik-peers`` extra."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(module, package, PEER_EXTRA) from exc


@contextmanager
def kinematic_urdf(urdf: Path | str) -> Iterator[Path]:
    """A temporary copy of ``urdf`` with every ``<visual>``, ``<collision>`` and ``<inertial>``
    removed (links, joints and limits unchanged), deleted on leaving the context."""
    tree = ET.parse(str(urdf))
    for link in tree.getroot().iter("link"):
        for child in list(link):
            if child.tag in ("visual", "collision", "inertial"):
                link.remove(child)
    with tempfile.TemporaryDirectory(prefix="cgactl_urdf_") as folder:
        path = Path(folder) / Path(urdf).name
        tree.write(path, encoding="utf-8", xml_declaration=True)
        yield path
