"""Reports of task studies: the entities the replays draw lie where the tasks put them (planes,
spheres, lines, circles, points, in closed form), translucent, moving with their velocity; and
the residual-per-task figure."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from replay_fixtures import synthetic_run
from test_study_tasks import OBSTACLE, TIP_PLANE, write

from cgactl.reports import task_figures
from cgactl.reports.figure_layout import save_figure
from cgactl.reports.replay import replay_scene
from cgactl.reports.replay_entities import OPACITY, TASKS_PATH, TUBE_RADIUS, entity_geometry
from cgactl.reports.task_figures import write_task_figures
from cgactl.studies.cases import run_case
from cgactl.studies.runner import run_study
from cgactl.studies.spec import load_study

ANCHOR = [0.4, 0.1, 0.3]
ENTITIES = [
    {"name": "table", "entity": "plane", "params": {"normal": [0.0, 0.6, 0.8], "offset": 0.3}},
    {"name": "ball", "entity": "sphere", "params": {"centre": [0.4, 0.1, 0.5], "radius": 0.05},
     "inequality": True, "velocity": [0.1, 0.0, 0.0]},
    {"name": "rail", "entity": "line", "params": {"point": [0.1, 0.2, 0.3],
                                                  "direction": [1.0, 1.0, 0.0]}},
    {"name": "ring", "entity": "circle", "params": {"centre": [0.3, 0.0, 0.4],
                                                    "normal": [0.0, 0.0, 2.0], "radius": 0.1}},
    {"name": "goal", "entity": "point", "params": {"point": [0.2, 0.2, 0.2]}},
]  # fmt: skip
for _entity in ENTITIES:
    _entity["anchor"] = ANCHOR


def _world(entity):
    vertices, faces, pose = entity_geometry(entity)
    assert faces.min() >= 0 and faces.max() < vertices.shape[0]
    return vertices @ pose[:3, :3].T + pose[:3, 3]


def test_entities_are_drawn_where_the_tasks_put_them():
    plane, ball, rail, ring, goal = (_world(e) for e in ENTITIES)
    n = np.array([0.0, 0.6, 0.8])
    np.testing.assert_allclose(plane @ n, 0.3, atol=1e-12)  # on the plane
    np.testing.assert_allclose(plane.mean(axis=0), ANCHOR - (n @ ANCHOR - 0.3) * n, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(ball - [0.4, 0.1, 0.5], axis=1), 0.05, atol=1e-12)
    d = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    offset = rail - [0.1, 0.2, 0.3]
    np.testing.assert_allclose(np.linalg.norm(np.cross(offset, d), axis=1), TUBE_RADIUS,
                               atol=1e-12)  # fmt: skip
    rel = ring - [0.3, 0.0, 0.4]
    radial = np.linalg.norm(rel[:, :2], axis=1)
    np.testing.assert_allclose(np.hypot(radial - 0.1, rel[:, 2]), TUBE_RADIUS, atol=1e-12)
    assert np.linalg.norm(goal.mean(axis=0) - [0.2, 0.2, 0.2]) < 1e-12


def test_replay_scene_draws_them_translucent_and_moving():
    run = synthetic_run("ur5", duration=0.5)
    commands = replay_scene(run.model, run.visual_model, run.times, run.q,
                            entities=ENTITIES).commands  # fmt: skip
    objects = {c["path"]: c for c in commands if c["type"] == "set_object"}
    for entity in ENTITIES:
        obj = objects[f"{TASKS_PATH}/{entity['name']}"]["object"]
        (material,) = obj["materials"]
        assert material["transparent"] is True and material["opacity"] == OPACITY
    colours = {e["name"]: objects[f"{TASKS_PATH}/{e['name']}"]["object"]["materials"][0]["color"]
               for e in ENTITIES}  # fmt: skip
    assert colours["ball"] != colours["table"]  # inequalities in another colour
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    assert f"{TASKS_PATH}/table" not in clips  # a still entity has no clip
    track = clips[f"{TASKS_PATH}/ball"]["tracks"][0]
    times = np.array([k["time"] for k in track["keys"]]) / clips[f"{TASKS_PATH}/ball"]["fps"]
    positions = np.array([k["value"] for k in track["keys"]])
    np.testing.assert_allclose(
        positions, [0.4, 0.1, 0.5] + times[:, None] * [0.1, 0.0, 0.0], atol=1e-6
    )  # fmt: skip (float32 keys)


@pytest.mark.slow
def test_residual_figure_of_a_task_study(tmp_path, monkeypatch):
    qp = """
[[methods]]
name = "qp"
kind = "qp"
"""
    cga = '[[methods]]\nname = "cga"\nkind = "cga"\ntasks = ["table"]\n'
    path = write(tmp_path, tasks=TIP_PLANE + OBSTACLE, methods=cga + qp)
    outcome = run_study(load_study(path), tmp_path / "out", case_fn=run_case, jobs=1,
                        progress=False)  # fmt: skip
    assert all(r.status == "ok" for r in outcome.records.values())
    info = next(iter(outcome.records.values())).info
    assert info["task_units"] == {"table": "length", "ball": "length"}
    drawn = []
    monkeypatch.setattr(task_figures, "save_figure", lambda fig, path: (
        drawn.append([ax.get_ylabel() for ax in fig.axes]), save_figure(fig, path)))  # fmt: skip
    (figure,) = write_task_figures(outcome, tmp_path / "figures")
    assert figure.name == "residuals.png"
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(figure) as image:  # curves drawn: coloured pixels, not only the greys
        rgb = np.asarray(image.convert("RGB")).astype(int)
    assert (rgb.max(axis=2) - rgb.min(axis=2) > 100).sum() > 200
    assert drawn == [["table\nmax |e| [m]", "ball\nh [m]"]]


@pytest.mark.parametrize("study", ["paper_arm_circle"])
def test_no_residual_figure_without_tasks(tmp_path, study):
    from cgactl.studies import STUDIES_DIR
    from cgactl.studies.runner import StudyOutcome

    outcome = StudyOutcome(load_study(STUDIES_DIR / f"{study}.toml"), tmp_path)
    assert write_task_figures(outcome, tmp_path / "figures") == []
