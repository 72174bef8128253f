"""cgactl.reports.replay: offline MeshCat replay files, checked without a browser.

The embedded commands are decoded back and compared with Pinocchio's own geometry placements
and with the meshes coal loaded, so the scene the page would draw is the robot's.
"""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from replay_fixtures import Run, synthetic_run

from cgactl.errors import InvalidInputError, ShapeError, UnknownNameError
from cgactl.reports.replay import (
    MAX_FPS,
    REFERENCE_PATH,
    ROBOT_PATH,
    TARGET_PATH,
    TRACE_PATH,
    decode_commands,
    frame_indices,
    node_names,
    write_replay,
)

TEN_MB = 10 * 1024 * 1024


@pytest.fixture(scope="module", params=["ur5", "talos_legs"])
def run(request: pytest.FixtureRequest) -> Run:
    return synthetic_run(request.param)


def reference_of(run: Run) -> np.ndarray:
    """A circle 0.3 m across above the base, sampled at the run's times [m]."""
    angle = 2 * np.pi * run.times / run.times[-1]
    return np.column_stack([0.3 * np.cos(angle), 0.3 * np.sin(angle), 0.4 + 0 * angle])


@pytest.fixture(scope="module")
def page(run: Run, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[dict[str, Any]]]:
    out = tmp_path_factory.mktemp("replay") / f"{run.name}.html"
    reference = reference_of(run)
    written = write_replay(
        out,
        run.model,
        run.visual_model,
        run.times,
        run.q,
        reference_path=reference,
        ee_trace=reference + 0.01,
        title=f"{run.name} <test>",
    )
    assert written == out
    return out, decode_commands(out.read_text(encoding="utf-8"))


def pinocchio_placements(run: Run, q: np.ndarray) -> list[np.ndarray]:
    data = run.model.createData()
    geometry_data = pin.GeometryData(run.visual_model)
    pin.forwardKinematics(run.model, data, q)
    pin.updateGeometryPlacements(run.model, data, run.visual_model, geometry_data)
    return [m.homogeneous.copy() for m in geometry_data.oMg]


def by_type(commands: list[dict[str, Any]], kind: str) -> list[dict[str, Any]]:
    return [c for c in commands if c["type"] == kind]


class _Sources(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.urls: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for key, value in attrs:
            if key in {"src", "href"} and value is not None:
                self.urls.append(value)


def test_file_is_small_and_loads_nothing_remote(page: tuple[Path, list[dict[str, Any]]]) -> None:
    path, _ = page
    assert path.stat().st_size < TEN_MB
    text = path.read_text(encoding="utf-8")
    sources = _Sources()
    sources.feed(text)
    assert [u for u in sources.urls if re.match(r"\s*(https?:)?//", u)] == []
    assert re.search(r"<script[^>]*\bsrc\s*=", text) is None
    assert re.search(r"<link[^>]*\bhref\s*=\s*[\"']?\s*(https?:)?//", text) is None
    assert "<title>" in text and "&lt;test&gt;" in text  # the title is escaped


def test_one_mesh_per_visual_geometry(run: Run, page: tuple[Path, list[dict[str, Any]]]) -> None:
    _, commands = page
    objects = {c["path"]: c["object"] for c in by_type(commands, "set_object")}
    robot = {p: o for p, o in objects.items() if p.startswith(ROBOT_PATH + "/")}
    assert sorted(robot) == sorted(f"{ROBOT_PATH}/{n}" for n in node_names(run.visual_model))
    assert len(robot) == run.visual_model.ngeoms
    for geometry_object, name in zip(
        run.visual_model.geometryObjects, node_names(run.visual_model), strict=True
    ):
        lowered = robot[f"{ROBOT_PATH}/{name}"]
        assert lowered["object"]["type"] == "Mesh"
        (geometry,) = lowered["geometries"]
        assert geometry["type"] == "BufferGeometry"
        vertices = np.frombuffer(
            geometry["data"]["attributes"]["position"]["array"].data, dtype=np.float32
        ).reshape(-1, 3)
        faces = np.frombuffer(geometry["data"]["index"]["array"].data, dtype=np.uint32)
        faces = faces.reshape(-1, 3)
        # independent reference: the triangles coal holds for this geometry
        bvh = geometry_object.geometry
        bvh_vertices = np.asarray(bvh.vertices())
        triangles = (bvh.tri_indices(i) for i in range(bvh.num_tris))
        bvh_faces = np.array([[t[0], t[1], t[2]] for t in triangles])
        assert faces.max() < len(vertices)
        used = bvh_vertices[np.unique(bvh_faces)]  # some files carry stray vertices
        np.testing.assert_allclose(vertices.min(0), used.min(0), atol=1e-6)
        np.testing.assert_allclose(vertices.max(0), used.max(0), atol=1e-6)
        distinct = distinct_triangles(bvh_vertices, bvh_faces)
        assert len(faces) == len(distinct)
        assert surface_area(vertices.astype(float), faces) == pytest.approx(
            surface_area(bvh_vertices, distinct), rel=1e-6
        )
        rgba = np.asarray(geometry_object.meshColor)
        (material,) = lowered["materials"]
        expected = [round(255 * c) for c in rgba[:3]]
        color = material["color"]
        assert [(color >> 16) & 255, (color >> 8) & 255, color & 255] == expected


def distinct_triangles(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Faces of ``faces`` whose corner coordinate sets differ (CAD meshes repeat some)."""
    corners = np.round(vertices[faces].reshape(-1, 3) * 1e7).astype(np.int64)
    _, corner_ids = np.unique(corners, axis=0, return_inverse=True)
    ids = np.sort(corner_ids.reshape(-1, 3), axis=1)
    proper = (ids[:, 0] != ids[:, 1]) & (ids[:, 1] != ids[:, 2])
    _, first = np.unique(ids[proper], axis=0, return_index=True)
    return faces[proper][np.sort(first)]


def surface_area(vertices: np.ndarray, faces: np.ndarray) -> float:
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    return float(area[area > 0].sum())


def test_initial_transforms_are_pinocchio_placements(
    run: Run, page: tuple[Path, list[dict[str, Any]]]
) -> None:
    _, commands = page
    transforms = {
        c["path"]: np.reshape(c["matrix"], (4, 4)).T for c in by_type(commands, "set_transform")
    }
    for name, placement in zip(
        node_names(run.visual_model), pinocchio_placements(run, run.q[0]), strict=True
    ):
        np.testing.assert_allclose(transforms[f"{ROBOT_PATH}/{name}"], placement, atol=1e-12)


def test_animation_spans_the_run_and_follows_pinocchio(
    run: Run, page: tuple[Path, list[dict[str, Any]]]
) -> None:
    _, commands = page
    (animation,) = by_type(commands, "set_animation")
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    duration = run.times[-1] - run.times[0]
    names = node_names(run.visual_model)
    assert set(clips) == {f"{ROBOT_PATH}/{n}" for n in names} | {TARGET_PATH}
    kept = frame_indices(run.times, MAX_FPS)
    for clip in clips.values():
        for track in clip["tracks"]:
            seconds = np.array([k["time"] for k in track["keys"]]) / clip["fps"]
            assert seconds[0] == 0.0
            assert seconds[-1] == pytest.approx(duration, abs=1e-12)
            assert np.diff(seconds).min() >= 1.0 / MAX_FPS - 1e-9
            np.testing.assert_allclose(seconds, run.times[kept] - run.times[0], atol=1e-12)
    # the keyed poses are Pinocchio's placements at the kept samples
    for k in (0, len(kept) // 2, len(kept) - 1):
        placements = pinocchio_placements(run, run.q[kept[k]])
        for name, placement in zip(names, placements, strict=True):
            tracks = {t["name"]: t for t in clips[f"{ROBOT_PATH}/{name}"]["tracks"]}
            position = tracks[".position"]["keys"][k]["value"]
            x, y, z, w = tracks[".quaternion"]["keys"][k]["value"]
            np.testing.assert_allclose(position, placement[:3, 3], atol=1e-12)
            rotation = pin.Quaternion(w, x, y, z).toRotationMatrix()
            np.testing.assert_allclose(rotation, placement[:3, :3], atol=1e-12)
    target = clips[TARGET_PATH]["tracks"][0]
    np.testing.assert_allclose(
        [k["value"] for k in target["keys"]], reference_of(run)[kept], atol=1e-12
    )


def test_lines_hold_the_given_points(run: Run, page: tuple[Path, list[dict[str, Any]]]) -> None:
    _, commands = page
    objects = {c["path"]: c["object"] for c in by_type(commands, "set_object")}
    for node, points in (
        (REFERENCE_PATH, reference_of(run)),
        (TRACE_PATH, reference_of(run) + 0.01),
    ):
        assert objects[node]["object"]["type"] == "Line"
        raw = objects[node]["geometries"][0]["data"]["attributes"]["position"]["array"].data
        np.testing.assert_allclose(np.frombuffer(raw, np.float32).reshape(-1, 3), points, atol=1e-7)


def test_frame_indices_keep_ends_and_rate() -> None:
    times = np.linspace(0.0, 1.0, 1001)
    kept = frame_indices(times, 30.0)
    assert kept[0] == 0 and kept[-1] == 1000
    assert np.diff(times[kept]).min() >= 1 / 30 - 1e-12
    # 34 ms steps 0, 0.034, ..., 0.952; 0.986 is too close to the end and gives way to 1.0
    assert len(kept) == 30
    np.testing.assert_allclose(times[kept[-2:]], [0.952, 1.0], atol=1e-12)


def test_y_up_root_placements_are_turned_to_z_up(tmp_path: Path) -> None:
    run = synthetic_run("ur5", duration=0.5)
    roots = np.tile(np.eye(4), (len(run.times), 1, 1))
    roots[:, :3, 3] = np.column_stack([run.times, 0.5 + 0 * run.times, 0 * run.times])
    out = write_replay(
        tmp_path / "y_up.html",
        run.model,
        run.visual_model,
        run.times,
        run.q,
        root_placements=roots,
        up_axis="y",
    )
    commands = decode_commands(out.read_text(encoding="utf-8"))
    transforms = {
        c["path"]: np.reshape(c["matrix"], (4, 4)).T for c in by_type(commands, "set_transform")
    }
    y_to_z = np.eye(4)
    y_to_z[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    np.testing.assert_allclose(y_to_z @ np.array([0, 1, 0, 0]), [0, 0, 1, 0])
    name = node_names(run.visual_model)[0]
    expected = y_to_z @ roots[0] @ pinocchio_placements(run, run.q[0])[0]
    np.testing.assert_allclose(transforms[f"{ROBOT_PATH}/{name}"], expected, atol=1e-12)
    # the root moved +0.5 m along the data's y, which is MeshCat's z
    assert transforms[f"{ROBOT_PATH}/{name}"][2, 3] == pytest.approx(
        0.5 + pinocchio_placements(run, run.q[0])[0][1, 3], abs=1e-12
    )


def test_bad_inputs_raise_specific_errors(tmp_path: Path) -> None:
    run = synthetic_run("ur5", duration=0.2)
    args = (run.model, run.visual_model)
    with pytest.raises(ShapeError, match="q_trajectory"):
        write_replay(tmp_path / "a.html", *args, run.times, run.q[:, :-1])
    with pytest.raises(InvalidInputError, match="strictly increasing"):
        write_replay(tmp_path / "b.html", *args, run.times[::-1], run.q)
    with pytest.raises(UnknownNameError, match="up axis"):
        write_replay(tmp_path / "c.html", *args, run.times, run.q, up_axis="x")
    bad = run.q.copy()
    bad[3, 2] = np.nan
    with pytest.raises(InvalidInputError, match="NaN"):
        write_replay(tmp_path / "d.html", *args, run.times, bad)
    assert not any(tmp_path.iterdir())


def test_quaternions_equal_meshcats_eigen_decomposition() -> None:
    """The vectorised quaternions against MeshCat's own js_quaternion (an eigen-decomposition
    per matrix), including the half-turns where the scalar part is 0."""
    from meshcat.animation import js_quaternion
    from scipy.spatial.transform import Rotation

    from cgactl.reports.meshcat_commands import rotation_quaternions

    half_turns = [np.diag(d) for d in ([1.0, -1, -1], [-1.0, 1, -1], [-1.0, -1, 1])]
    R = np.concatenate([Rotation.random(2000, random_state=3).as_matrix(), [np.eye(3)], half_turns])
    expected = []
    for rotation in R:
        T = np.eye(4)
        T[:3, :3] = rotation
        expected.append(js_quaternion(T))
    np.testing.assert_allclose(rotation_quaternions(R), np.array(expected), rtol=0, atol=2e-15)


def test_commands_pack_to_the_bytes_of_meshcats_packer(
    page: tuple[Path, list[dict[str, Any]]], run: Run
) -> None:
    """msgpack's C packer writes the bytes MeshCat's umsgpack writes, for every command of a
    real replay (meshes, lines, animation)."""
    import umsgpack

    from cgactl.reports.replay import replay_scene
    from cgactl.reports.replay_page import pack_command

    scene = replay_scene(run.model, run.visual_model, run.times, run.q,
                         reference_path=reference_of(run))  # fmt: skip
    assert len(scene.commands) > 5
    for command in scene.commands:
        assert pack_command(command) == umsgpack.packb(command)
