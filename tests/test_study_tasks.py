"""Task studies: [[tasks]] tables and the methods' tasks lists validate (every bad input a
StudySpecError naming the file and the key), tasks are built per case in the chain's base frame
with "tip" resolved, an unreachable entity is a recorded case failure with its reason, a study
with only [[tasks]] needs no reference, and the task metrics are registered."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cgactl.studies import STUDIES_DIR
from cgactl.studies.cases import run_case
from cgactl.studies.errors import StudySpecError
from cgactl.studies.metrics import METRICS, unit_label
from cgactl.studies.runner import run_study
from cgactl.studies.spec import expand_cases, load_study
from cgactl.studies.task_world import rpy_matrix, task_stack
from cgactl.studies.tasks import TASKS

TASK_STUDIES = ("ur5_pen_on_plane", "panda_look_at", "panda_peg_approach", "ur5_keep_out",
                "paper_arm_on_circle")  # fmt: skip

STUDY = """
name = "t"
conventions = "step k sees the targets at t_k; feed-forward inside the law (ZOH)"
robot = "{robot}"
dt = 0.001
duration = {duration}
transient = 0.02
store_every = 5
replay = false
metrics = {metrics}
{reference}
{tasks}
{methods}
"""
PLANE = """
[[tasks]]
name = "table"
type = "point_on_plane"
normal = [0.0, 0.0, 1.0]
offset = {offset}
gain = 2.0
"""
OBSTACLE = """
[[tasks]]
name = "ball"
type = "outside_sphere"
centre = "tip"
tip_offset = [0.0, 0.0, 0.2]
radius = 0.05
rate = 5.0
check_reach = false
"""
METHODS = """
[[methods]]
name = "cga"
kind = "cga"
{extra}
"""


TIP_PLANE = PLANE.format(offset='"tip"')
ONE_METHOD = METHODS.format(extra="")


def write(tmp_path: Path, *, robot="ur5", duration=0.05, metrics='["residual_max_ss"]',
          reference="", tasks=TIP_PLANE, methods=ONE_METHOD,
          name="study.toml") -> Path:  # fmt: skip
    path = tmp_path / name
    path.write_text(STUDY.format(robot=robot, duration=duration, metrics=metrics,
                                 reference=reference, tasks=tasks, methods=methods))  # fmt: skip
    return path


def error_of(path: Path, key: str | None, text: str) -> StudySpecError:
    with pytest.raises(StudySpecError) as info:
        load_study(path)
    assert info.value.file == str(path)
    assert info.value.key == key, info.value
    assert text in str(info.value), info.value
    return info.value


def test_the_shipped_task_studies_validate_with_cga_pinocchio_and_qp():
    for name in TASK_STUDIES:
        study = load_study(STUDIES_DIR / f"{name}.toml")
        assert study.uses_tasks and study.tasks
        kinds = {m.kind for m in study.methods}
        assert {"cga", "pinocchio", "qp"} <= kinds, name
        assert study.duration == 10.0 and study.dt == 1e-3
    assert "reference_given" in load_study(STUDIES_DIR / "ur5_keep_out.toml").__dataclass_fields__
    assert not load_study(STUDIES_DIR / "panda_look_at.toml").reference_given


def test_registry_and_metrics_are_one_source():
    assert set(TASKS.names()) == {
        "position", "direction", "line", "pose", "posture", "point_on_plane", "point_on_sphere",
        "point_on_line", "point_on_circle", "axis_through_point", "axis_on_line",
        "axis_in_plane", "inside_sphere", "outside_sphere", "above_plane",
        "axis_tangent_to_sphere",
    }  # fmt: skip
    assert {k for k in TASKS.names() if TASKS.get(k).inequality} == {
        "inside_sphere", "outside_sphere", "above_plane"}  # fmt: skip
    for name in ("residual_max_ss", "constraint_violation_max", "clearance_min", "nullspace_dim"):
        assert name in METRICS
    assert unit_label("clearance_min:ball", "m") == "m"


@pytest.mark.parametrize(
    ("tasks", "methods", "key", "text"),
    [
        (PLANE.replace("point_on_plane", "point_on_torus").format(offset=0.3), None,
         "tasks[0].type", "unknown value 'point_on_torus'"),
        (PLANE.format(offset=0.3).replace("[0.0, 0.0, 1.0]", "[0.0, 0.0, 0.0]"), None,
         "tasks[0].normal", "non-zero"),
        ('[[tasks]]\nname = "s"\ntype = "point_on_sphere"\ncentre = [0.3, 0.1, 0.4]\n'
         "radius = -0.1\n", None, "tasks[0].radius", "must be > 0"),
        ('[[tasks]]\nname = "c"\ntype = "point_on_circle"\ncentre = [0.3, 0.1, 0.4]\n'
         "normal = [0.0, 0.0, 1.0]\nradius = 0.0\n", None, "tasks[0].radius", "must be > 0"),
        (PLANE.format(offset=0.3) + OBSTACLE, None, "methods[0].tasks",
         "use a qp method"),
        (PLANE.format(offset=0.3), METHODS.format(extra='tasks = ["table", "tablet"]'),
         "methods[0].tasks", "unknown task 'tablet'"),
        (PLANE.format(offset=0.3) + OBSTACLE, METHODS.format(extra='tasks = ["ball"]'),
         "methods[0].tasks", "inequality"),
        (PLANE.format(offset=0.3).replace('gain = 2.0', 'gain = 2.0\nrate = 3.0'), None,
         "tasks[0].rate", "unknown key"),
        (PLANE.format(offset=0.3) * 2, None, "tasks[1].name", "duplicate task name"),
        ('[[tasks]]\nname = "p"\ntype = "position"\n', None, "tasks[0].type",
         "has none"),
        (PLANE.format(offset=0.3).replace("gain = 2.0", "priority = 1.5"), None,
         "tasks[0].priority", "integer"),
        (PLANE.format(offset=0.3).replace("gain = 2.0", "gain = -2.0"), None,
         "tasks[0].gain", "> 0"),
    ],
)  # fmt: skip
def test_bad_task_input_names_the_file_and_the_key(tmp_path, tasks, methods, key, text):
    path = write(tmp_path, tasks=tasks, methods=methods or METHODS.format(extra=""))
    error_of(path, key, text)


def test_reference_names_and_metrics(tmp_path):
    reference = '[reference]\ntype = "setpoint"\nposition = "tip"\ndirection = "tip"\n'
    clash = PLANE.format(offset=0.3).replace('name = "table"', 'name = "position"')
    error_of(write(tmp_path, reference=reference, tasks=clash), "tasks[0].name",
             "the task the [reference] implies")  # fmt: skip
    error_of(write(tmp_path, metrics='["residual_max_ss:chair"]'), "metrics[0]",
             "unknown metric")  # fmt: skip
    study = load_study(write(tmp_path, metrics='["residual_max_ss:table", "nullspace_dim"]'))
    assert study.metrics == ("residual_max_ss:table", "nullspace_dim")
    error_of(write(tmp_path, tasks=""), "reference.type", "is required")
    methods = METHODS.format(extra="").replace('kind = "cga"', 'kind = "cga"\nk1 = 2.0')
    with_ref = load_study(write(tmp_path, reference=reference, methods=methods))
    assert [t.name for t in with_ref.tasks] == ["table"] and with_ref.reference_given


def test_tasks_are_built_in_the_base_frame_with_tip_values(tmp_path):
    from cgactl import robots

    study = load_study(write(tmp_path, robot="talos_legs", tasks=PLANE.format(offset='"tip"')))
    entry = robots.load("talos_legs")
    chain = next(iter(entry.chains))
    spec = entry.chain(chain)
    q0 = np.array(spec.q_nominal)
    stack, drawn = task_stack(study, study.methods[0], entry, chain, q0)
    (task,) = stack.tasks
    base = np.asarray(spec.base_in_world)
    from cgactl.studies.world import tip_in_world

    tip = tip_in_world(entry, chain, q0)
    # the world plane z = z_tip, seen from the chain's base: n_b = Rᵀ e_z, d_b = z_tip − e_z·t
    np.testing.assert_allclose(task.target.normal, base[:3, :3].T @ [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(task.target.offset, tip[2, 3] - base[2, 3], atol=1e-12)
    assert drawn[0]["entity"] == "plane" and drawn[0]["params"]["offset"] == pytest.approx(
        tip[2, 3]
    )
    np.testing.assert_allclose(rpy_matrix([0.0, 0.0, np.pi / 2]) @ [1, 0, 0], [0, 1, 0],
                               atol=1e-15)  # fmt: skip


def test_a_tasks_only_study_runs_and_an_unreachable_entity_fails_its_case(tmp_path):
    qp = METHODS.format(extra="").replace('"cga"', '"qp"')
    path = write(
        tmp_path,
        tasks=PLANE.format(offset='"tip"') + OBSTACLE,
        methods=METHODS.format(extra='tasks = ["table"]') + qp,
        metrics='["residual_max_ss", "clearance_min", "constraint_violation_max"]',
    )
    study = load_study(path)
    results = {c.name: run_case(c, lambda f: None) for c in expand_cases(study)}
    for result in results.values():
        assert result.metrics["residual_max_ss"] < 1e-6  # it starts on the table
        assert result.metrics["clearance_min"] == pytest.approx(0.15, abs=1e-6)
        assert "arm.residual:ball" in result.arrays
        assert result.info["tasks"][1]["entity"] == "sphere"
    assert results["cga"].info["controlled_tasks"] == ["table"]
    from cgactl.reports.replay_entities import entity_geometry

    for drawn in results["cga"].info["tasks"]:  # what the replays draw, complete
        entity_geometry(drawn)
    far = PLANE.format(offset=5.0)  # a table 5 m up: beyond the ur5's reach
    outcome = run_study(load_study(write(tmp_path, tasks=far, name="far.toml")), tmp_path / "out",
                        case_fn=run_case, jobs=1, progress=False)  # fmt: skip
    record = outcome.records["cga"]
    assert record.status == "failed"
    assert "UnreachableReferenceError" in record.reason and "task 'table'" in record.reason


def test_only_entities_with_a_shape_are_drawn():
    from cgactl import robots
    from cgactl.reports.replay_entities import entity_geometry

    study = load_study(STUDIES_DIR / "ur5_pen_on_plane.toml")
    entry = robots.load("ur5")
    q0 = np.array(entry.chain("arm").q_nominal)
    stack, drawn = task_stack(study, study.methods[0], entry, "arm", q0)
    assert [d["name"] for d in drawn] == ["pen_on_table"]  # not the trace, posture or pose
    assert {t.name for t in (*stack.tasks, *stack.monitors)} == {
        "position", "orientation", "pen_on_table", "trace", "posture", "pose"}  # fmt: skip
    for entity in drawn:
        entity_geometry(entity)
