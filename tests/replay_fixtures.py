"""Robots and synthetic runs for the replay tests (test helper, not a test module)."""

from __future__ import annotations

from dataclasses import dataclass
from os.path import join
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass
class Run:
    """A fixed-base robot and a short synthetic run of it."""

    name: str
    model: Any
    visual_model: Any
    times: NDArray[np.float64]
    q: NDArray[np.float64]
    ee_geometry: str  # name of the visual geometry on the last link of the chain


def _urdf(name: str) -> tuple[str, str]:
    import example_robot_data as erd
    from example_robot_data.robots_loader import ROBOTS

    loader = ROBOTS[name]
    relative = join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    model_path = erd.getModelPath(relative)
    return join(model_path, relative), join(model_path, "../..")


def load_fixed_base(name: str) -> tuple[Any, Any]:
    """(model, visual_model) of ``ur5``, ``panda`` or ``talos_legs`` with a fixed base."""
    import pinocchio as pin

    urdf, package_dir = _urdf(name)
    model = pin.buildModelFromUrdf(urdf)
    visual = pin.buildGeomFromUrdf(model, urdf, pin.GeometryType.VISUAL, package_dirs=[package_dir])
    if name != "talos_legs":
        return model, visual
    locked = [j for j in range(1, model.njoints) if not model.names[j].startswith("leg_")]
    legs, legs_visual = pin.buildReducedModel(model, visual, locked, pin.neutral(model))
    kept = pin.GeometryModel()
    for geometry in legs_visual.geometryObjects:
        if geometry.name.startswith(("base_link", "leg_")):
            kept.addGeometryObject(geometry)
    return legs, kept


def synthetic_run(name: str, duration: float = 2.0, rate: float = 60.0) -> Run:
    """Every joint swings sinusoidally about the neutral configuration, clipped to the limits."""
    import pinocchio as pin

    model, visual = load_fixed_base(name)
    times = np.arange(round(duration * rate) + 1) / rate
    centre = pin.neutral(model)
    low, high = model.lowerPositionLimit, model.upperPositionLimit
    amplitude = np.minimum(0.4, 0.45 * (high - low))
    phase = np.arange(model.nq)
    q = centre + amplitude * np.sin(2 * np.pi * times[:, None] / duration + phase)
    q = np.clip(q, low, high)
    last = max(range(visual.ngeoms), key=lambda g: visual.geometryObjects[g].parentJoint)
    return Run(name, model, visual, times, q, visual.geometryObjects[last].name)


def ee_positions(run: Run, q_rows: NDArray[np.float64]) -> NDArray[np.float64]:
    """World position [m] of the end-effector geometry's frame, computed by Pinocchio."""
    import pinocchio as pin

    data = run.model.createData()
    geometry_data = pin.GeometryData(run.visual_model)
    index = run.visual_model.getGeometryId(run.ee_geometry)
    out = []
    for q in q_rows:
        pin.forwardKinematics(run.model, data, q)
        pin.updateGeometryPlacements(run.model, data, run.visual_model, geometry_data)
        out.append(geometry_data.oMg[index].translation.copy())
    return np.asarray(out)
