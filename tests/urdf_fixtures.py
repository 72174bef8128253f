"""A URDF with every joint type cgactl reads, with random axes and origins from a seeded rng.

One chain from ``base`` to ``tip`` through a joint of each URDF type (``revolute``,
``continuous``, ``prismatic``, ``fixed``, ``floating``, ``planar``) and of each of Drake's
extension types :mod:`cgactl.urdf` reads (``ball``, ``universal``, ``screw``), plus a
``revolute`` joint that mimics the first one. :data:`JOINTS` lists what each joint is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Joint:
    """One joint of the generated URDF: ``lower``/``upper`` [rad or m] (None: no limit),
    ``velocity`` [rad/s or m/s] (None: none), ``mimic``: the leader's name."""

    name: str
    urdf_type: str
    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None
    mimic: str | None = None


def _vector(rng: np.random.Generator, scale: float) -> str:
    return " ".join(f"{v:.6f}" for v in rng.uniform(-scale, scale, 3))


def _axis(rng: np.random.Generator) -> str:
    axis = rng.normal(size=3)
    return " ".join(f"{v:.6f}" for v in axis / np.linalg.norm(axis))


def every_joint_urdf(seed: int) -> tuple[str, list[Joint]]:
    """``(URDF text, joints in chain order)``: limits drawn from the rng as well."""
    rng = np.random.default_rng(seed)

    def limits() -> tuple[float, float, float]:
        lower, upper = -rng.uniform(0.5, 2.5), rng.uniform(0.5, 2.5)
        return round(lower, 3), round(upper, 3), round(rng.uniform(0.5, 5.0), 3)

    lo_r, up_r, v_r = limits()
    lo_p, up_p, v_p = limits()
    lo_u, up_u, v_u = limits()
    lo_s, up_s, v_s = limits()
    lo_m, up_m, v_m = limits()
    v_c = round(rng.uniform(0.5, 5.0), 3)
    joints = [
        Joint("j_floating", "floating"),
        Joint("j_revolute", "revolute", lo_r, up_r, v_r),
        Joint("j_continuous", "continuous", None, None, v_c),
        Joint("j_prismatic", "prismatic", lo_p, up_p, v_p),
        Joint("j_fixed", "fixed"),
        Joint("j_planar", "planar"),
        Joint("j_ball", "ball"),
        Joint("j_universal", "universal", lo_u, up_u, v_u),
        Joint("j_screw", "screw", lo_s, up_s, v_s),
        Joint("j_mimic", "revolute", lo_m, up_m, v_m, mimic="j_revolute"),
    ]
    links = ["base", *(f"l{k}" for k in range(len(joints) - 1)), "tip"]
    body = []
    for k, joint in enumerate(joints):
        parts = [
            f'<joint name="{joint.name}" type="{joint.urdf_type}">',
            f'<parent link="{links[k]}"/><child link="{links[k + 1]}"/>',
            f'<origin xyz="{_vector(rng, 0.3)}" rpy="{_vector(rng, np.pi)}"/>',
        ]
        if joint.urdf_type in ("revolute", "continuous", "prismatic", "screw", "planar"):
            parts.append(f'<axis xyz="{_axis(rng)}"/>')
        if joint.urdf_type == "screw":
            parts.append(f'<drake:screw_thread_pitch value="{rng.uniform(0.01, 0.1):.6f}"/>')
        if joint.lower is not None:
            parts.append(
                f'<limit lower="{joint.lower}" upper="{joint.upper}" effort="10" '
                f'velocity="{joint.velocity}"/>'
            )
        elif joint.velocity is not None:
            parts.append(f'<limit effort="10" velocity="{joint.velocity}"/>')
        if joint.mimic is not None:
            parts.append(f'<mimic joint="{joint.mimic}" multiplier="-0.5" offset="0.1"/>')
        parts.append("</joint>")
        body.append("".join(parts))
    inertial = (
        '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" '
        'ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    text = (
        '<?xml version="1.0"?>\n<robot name="every_joint" xmlns:drake="http://drake.mit.edu">\n'
        + "\n".join(f'<link name="{link}">{inertial}</link>' for link in links)
        + "\n"
        + "\n".join(body)
        + "\n</robot>\n"
    )
    return text, joints
