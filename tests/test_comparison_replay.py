"""reports.comparison_replay: one offline file with every method of a study, checked without a
browser. The embedded data is decoded back and compared with Pinocchio's geometry placements
and with the meshes coal loaded."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from replay_fixtures import Run, ee_positions, synthetic_run

from cgactl.errors import InvalidInputError
from cgactl.reports.comparison_page import decode_bundle, decode_scene
from cgactl.reports.comparison_replay import (
    MESHES_PATH,
    METHODS_PATH,
    QUATERNION_GRID,
    VERTEX_GRID,
    MethodTrack,
    write_comparison,
)
from cgactl.reports.meshes import triangle_mesh
from cgactl.reports.replay import MAX_FPS, REFERENCE_PATH, TARGET_PATH, frame_indices, node_names

METHODS = (("cga", 0x1F77B4), ("pinocchio", 0xFF7F0E), ("qp", 0x2CA02C))
FLOAT32 = 2e-6  # [m] and quaternion components: float32 rounding of values up to ~1


@pytest.fixture(scope="module")
def run() -> Run:
    return synthetic_run("ur5")


def tracks_of(run: Run) -> list[MethodTrack]:
    """Three methods: the run, and the run with every joint offset by 0.2 and 0.4 rad."""
    out = []
    for k, (name, colour) in enumerate(METHODS):
        q = run.q + 0.2 * k
        out.append(MethodTrack(name, colour, run.times, q, trace=ee_positions(run, q[::5])))
    return out


@pytest.fixture(scope="module")
def page(run: Run, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    angle = 2 * np.pi * run.times / run.times[-1]
    reference = np.column_stack([0.3 * np.cos(angle), 0.3 * np.sin(angle), 0.4 + 0 * angle])
    path = write_comparison(
        tmp_path_factory.mktemp("comparison") / "compare.html", run.model, run.visual_model,
        tracks_of(run), reference_path=reference, target_times=run.times, target=reference,
        title="ur5 comparison",
    )  # fmt: skip
    return path, path.read_text(encoding="utf-8")


def test_one_offline_file_with_one_bundle(page: tuple[Path, str]) -> None:
    import meshcat

    path, text = page
    assert path.stat().st_size < 3 * 2**20
    bundle = (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text()
    assert decode_bundle(text) == bundle
    assert bundle[:2000] not in text  # not inlined a second time in plain text
    assert text.count('<script id="replay-bundle"') == 1
    # nothing for the browser to fetch: no src/href attribute, no URL in the page's own code
    outside_data = re.sub(r'<script id="[^"]+" type="application/json">.*?</script>', "", text,
                          flags=re.S)  # fmt: skip
    assert re.findall(r"\b(?:src|href)\s*=", outside_data) == []
    assert re.findall(r"https?://", outside_data) == []


def test_each_mesh_is_sent_once_and_every_method_is_held(run: Run, page: tuple[Path, str]) -> None:
    commands, tracks, _ = decode_scene(page[1])
    names = node_names(run.visual_model)
    meshes = [c for c in commands if c["type"] == "set_object"
              and c["object"]["object"]["type"] == "Mesh"]  # fmt: skip
    robot = [c for c in meshes if c["path"].startswith("/meshcat/robot")]
    assert [c["path"] for c in robot] == [f"{MESHES_PATH}/{n}" for n in names]  # once each
    for command, geometry_object in zip(robot, run.visual_model.geometryObjects, strict=True):
        index = command["object"]["geometries"][0]["data"]["index"]["array"]
        faces = np.frombuffer(index.data, dtype=np.uint32)
        mesh = triangle_mesh(geometry_object)
        assert faces.size == 3 * mesh.triangle_count
        position = command["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]
        sent = np.frombuffer(position.data, dtype=np.float32).reshape(-1, 3).astype(float)
        # on the grid, within half a grid step of the model's vertices (float32: 1e-7 relative)
        np.testing.assert_array_equal(sent / VERTEX_GRID, np.round(sent / VERTEX_GRID))
        error = np.abs(sent - mesh.vertices)
        assert error.max() <= 0.5 * VERTEX_GRID + 1e-7 * np.abs(mesh.vertices).max()
    assert tracks["geometries"] == names
    assert [(m["name"], m["colour"]) for m in tracks["methods"]] == [
        (n, f"#{c:06x}") for n, c in METHODS
    ]
    paths = {c["path"] for c in commands if c["type"] == "set_object"}
    assert {f"{METHODS_PATH}/{n}/trace" for n, _ in METHODS} <= paths
    assert {REFERENCE_PATH, TARGET_PATH} <= paths


def test_poses_are_pinocchio_placements_at_the_kept_frames(
    run: Run, page: tuple[Path, str]
) -> None:
    _, tracks, data = decode_scene(page[1])
    kept = frame_indices(run.times, MAX_FPS)
    G = run.visual_model.ngeoms
    geometry_data = pin.GeometryData(run.visual_model)
    model_data = run.model.createData()
    for method, track in zip(tracks["methods"], tracks_of(run), strict=True):
        count = method["count"]
        assert count == kept.size
        times = data[method["times"] : method["times"] + count]
        np.testing.assert_allclose(times, run.times[kept] - run.times[0], atol=1e-6)
        positions = data[method["positions"] :][: G * count * 3].reshape(G, count, 3)
        quaternions = data[method["quaternions"] :][: G * count * 4].reshape(G, count, 4)
        for k, frame in enumerate(kept):
            pin.forwardKinematics(run.model, model_data, np.asarray(track.q)[frame])
            pin.updateGeometryPlacements(run.model, model_data, run.visual_model, geometry_data)
            for g in range(G):
                placement = geometry_data.oMg[g]
                # on the grids: within half a step (and float32's rounding) of Pinocchio's
                np.testing.assert_allclose(
                    positions[g, k], placement.translation, rtol=0, atol=VERTEX_GRID / 2 + FLOAT32
                )
                expected = pin.Quaternion(placement.rotation).coeffs()  # x, y, z, w
                got = quaternions[g, k]
                sign = 1.0 if float(np.dot(got, expected)) >= 0.0 else -1.0
                np.testing.assert_allclose(
                    got, sign * expected, rtol=0, atol=QUATERNION_GRID / 2 + FLOAT32
                )


def test_page_is_the_same_for_the_same_scene(run: Run, tmp_path: Path) -> None:
    """The page holds no time stamp (gzip mtime 0): equal scenes, equal data."""
    pages = []
    for name in ("a.html", "b.html"):
        path = write_comparison(tmp_path / name, run.model, run.visual_model, tracks_of(run)[:2])
        _, tracks, data = decode_scene(path.read_text(encoding="utf-8"))
        pages.append((tracks, data.tobytes()))
    assert pages[0] == pages[1]


def test_bad_methods_raise(run: Run, tmp_path: Path) -> None:
    track = tracks_of(run)[0]
    cases: list[tuple[list[MethodTrack], str]] = [
        ([], "at least one method"),
        ([track, track], "repeat"),
        ([MethodTrack("x", 0, run.times[::-1], run.q)], "increasing"),
    ]
    for methods, message in cases:
        with pytest.raises(InvalidInputError, match=message):
            write_comparison(tmp_path / "bad.html", run.model, run.visual_model, methods)
    kwargs: dict[str, Any] = {"target": np.zeros((3, 3))}
    with pytest.raises(InvalidInputError, match="target_times"):
        write_comparison(tmp_path / "bad.html", run.model, run.visual_model, [track], **kwargs)
