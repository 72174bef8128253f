"""Every example-robot-data model its loaders can build, every leaf chain from the root body:
the CGA chain matches Pinocchio (pose ≤ 1e-12, J ≤ 1e-11) or is refused with a specific cgactl
error that says what to do; ``cgactl check`` on each model; mimic chains against Pinocchio's
mimic model. Any other exception fails the test.

Models are built without geometry, as the loaders do (same URDF, free-flyer root where the
loader has one, mimic tags ignored as in the loaders); the loaders that build their model in
code (talos_legs, human, panda_collision) are run themselves. ``python -m pytest
tests/test_erd_models.py -s`` prints the list of chains and of refusals.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np
import pytest

from cgactl.baselines.pinocchio_kinematics import PinocchioKinematics
from cgactl.chain.from_pinocchio import frame_type_name
from cgactl.chain.serial_chain import SerialChain
from cgactl.check import main as check_main
from cgactl.check import random_configurations
from cgactl.errors import CgaError, ModelLoadError
from cgactl.robots import erd
from cgactl.robots.tree import leaf_frames, root_body
from cgactl.urdf import load_urdf

SAMPLES = 3
POSE_TOL, J_TOL = 1e-12, 1e-11


@dataclass
class Walk:
    """What the walk found."""

    models: list[str] = field(default_factory=list)
    not_loadable: dict[str, str] = field(default_factory=dict)
    matched: int = 0
    refused: list[tuple[str, str, str]] = field(default_factory=list)  # model, chain, reason
    worst_pose: float = 0.0
    worst_jacobian: float = 0.0


def build(name: str, mimic: bool = False):
    """The model as example_robot_data.load builds it (without geometry)."""
    source = erd.source(name)
    if source.custom:
        return erd.load_custom(name)[0]
    return load_urdf(source.urdf, free_flyer=source.free_flyer, mimic=mimic)[0]


def compare(model, base: int, tip: int, walk: Walk, label: str) -> None:
    frames = model.frames
    names = {"tip_frame": str(frames[tip].name), "base_frame": str(frames[base].name)}
    types = {"tip_type": frame_type_name(frames[tip]), "base_type": frame_type_name(frames[base])}
    try:
        chain = SerialChain.from_pinocchio(model, names["tip_frame"], names["base_frame"], **types)
    except CgaError as exc:  # a specific refusal (asserted below to say what to do)
        walk.refused.append((label, f"{names['base_frame']} -> {names['tip_frame']}", str(exc)))
        return
    reference = PinocchioKinematics(model, names["tip_frame"], names["base_frame"], **types)
    q = random_configurations(chain, SAMPLES, seed=tip)
    kin = chain.kinematics(q)
    for i in range(SAMPLES):
        ref = reference.kinematics(q[i])
        walk.worst_pose = max(walk.worst_pose, float(np.abs(kin.pose[i] - ref.pose).max()))
        for key in ("J_x", "J_L", "J_w"):
            error = float(np.abs(getattr(kin, key)[i] - getattr(ref, key)).max())
            walk.worst_jacobian = max(walk.worst_jacobian, error)
    walk.matched += 1


@pytest.fixture(scope="module")
def walk() -> Walk:
    result = Walk()
    for name in erd.names():
        try:
            model = build(name)
        except Exception as exc:  # the loader itself fails (cassie: SDF without SDFormat)
            result.not_loadable[name] = f"{type(exc).__name__}: {exc}"
            continue
        result.models.append(name)
        root = root_body(model)
        leaves = leaf_frames(model)
        for tip in leaves:
            compare(model, root, tip, result, name)
        floating = str(model.joints[1].shortname()) == "JointModelFreeFlyer"
        if floating and leaves:  # from the world instead: through the floating base
            compare(model, 0, leaves[0], result, name)
    return result


def test_every_leaf_chain_matches_or_is_refused_with_advice(walk: Walk) -> None:
    errors = f"max pose error {walk.worst_pose:.1e}, max J error {walk.worst_jacobian:.1e}"
    print(
        f"\n{len(walk.models)} models, {walk.matched} leaf chains from the root body match "
        f"Pinocchio ({errors}); {len(walk.refused)} chains from the world through a floating "
        "base refused"
    )
    for model, chain, reason in walk.refused:
        print(f"  refused {model} {chain}: {reason}")
    for model, reason in walk.not_loadable.items():
        print(f"  not loadable by its loader: {model}: {reason}")
    assert len(walk.models) >= 60 and walk.matched >= 300
    assert walk.worst_pose <= POSE_TOL and walk.worst_jacobian <= J_TOL
    for _, chain, reason in walk.refused:
        assert chain.startswith("universe ->") and "use base = '" in reason, (chain, reason)
        assert "or lock the root joint" in reason
    assert set(walk.not_loadable) <= {"cassie"}  # SDF: this Pinocchio has no SDFormat


def test_free_flyer_models_refuse_chains_through_the_floating_base() -> None:
    model = build("solo12")
    with pytest.raises(CgaError, match="use base = 'base_link'"):
        SerialChain.from_pinocchio(model, "FL_FOOT")


def _check_arguments(name: str, model) -> list[str]:
    """``cgactl check`` arguments for the longest leaf chain from the root body."""
    frames = model.frames
    root = root_body(model)
    tip = max(leaf_frames(model), key=lambda f: len(model.supports[frames[f].parentJoint]))
    source = erd.source(name)
    args = [
        str(source.urdf),
        "--tip",
        str(frames[tip].name),
        "--base",
        str(frames[root].name),
        "--tip-type",
        frame_type_name(frames[tip]),
        "--base-type",
        frame_type_name(frames[root]),
        "--samples",
        "2",
        "--no-mimic",
    ]
    return args + (["--free-flyer"] if source.free_flyer else [])


def test_cgactl_check_on_every_model(walk: Walk, capsys: pytest.CaptureFixture[str]) -> None:
    codes: Counter[int] = Counter()
    for name in walk.models:
        model = build(name)
        if erd.source(name).custom or not leaf_frames(model):
            continue  # built in code by its loader (no URDF of its own), or no joint to check
        code = check_main(_check_arguments(name, model))
        out, err = capsys.readouterr()
        assert code == 0, f"{name}: {out}{err}"
        codes[code] += 1
    assert codes[0] >= 55


def test_mimic_chains_equal_pinocchio_mimic_models(walk: Walk) -> None:
    """Models with <mimic> tags, built as Pinocchio's mimic model (mimic=True)."""
    checked, unbuildable = 0, []
    for name in walk.models:
        if erd.source(name).custom:
            continue
        try:
            model = build(name, mimic=True)
        except ModelLoadError as exc:  # Pinocchio refuses some mimic trees; said so, clearly
            assert "mimic" in str(exc)
            unbuildable.append(name)
            continue
        if not len(model.mimicking_joints):
            continue
        result = Walk()
        root = root_body(model)
        for tip in leaf_frames(model):
            compare(model, root, tip, result, name)
        assert result.worst_pose <= POSE_TOL and result.worst_jacobian <= J_TOL, name
        assert not result.refused, result.refused
        checked += result.matched
    print(
        f"\nmimic models: {checked} leaf chains match; Pinocchio cannot build the mimic "
        f"model of {unbuildable}"
    )
    assert checked >= 20
