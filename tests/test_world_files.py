"""World files: the shipped worlds, the schema, and golden errors for broken worlds."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from test_world_helpers import REPO, WORLDS, make_world

from fuzzyengine.config.kinds import KINDS
from fuzzyengine.config.source import load_document, parse_yaml, read_text
from fuzzyengine.config.validation import validate
from fuzzyengine.errors import ConfigError
from fuzzyengine.world import Polygon, Simulator, check_world_document, load_world
from fuzzyengine.world.model import KINEMATICS

FIXTURES = REPO / "tests" / "fixtures" / "worlds_invalid"
SCHEMA = REPO / "schemas" / "world.schema.json"
WORLD_FILES = sorted(p for p in WORLDS.rglob("*.yaml")
                     if parse_yaml(read_text(p), str(p)).data.get("kind") == "world")
SHIPPED = ["paper_training", "paper_goal_seeking", "new_environment", "local_minimum"]


def test_the_world_kind_is_in_the_table_of_kinds():
    assert KINDS["world"].schema == "world"


@pytest.mark.parametrize("path", WORLD_FILES, ids=lambda p: p.relative_to(WORLDS).as_posix())
def test_every_shipped_world_validates(path):
    assert [d.render() for d in validate(path)] == []
    assert check_world_document(load_document(path)) == []


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_worlds_carry_the_modeline_and_say_what_they_are_for(name):
    lines = (WORLDS / f"{name}.yaml").read_text(encoding="utf-8").splitlines()
    assert lines[0] == "# yaml-language-server: $schema=../schemas/world.schema.json"
    assert lines[1].startswith("# ") and len(lines[1]) > 20
    world = load_world(WORLDS / f"{name}.yaml")
    paper_robot = load_world(WORLDS / "robots" / "paper_robot.yaml")
    assert (world.robot, world.sensors, world.groups) == (paper_robot.robot,
                                                          paper_robot.sensors,
                                                          paper_robot.groups)


def test_the_paper_training_world():
    world = load_world(WORLDS / "paper_training.yaml")
    assert (world.bounds.x, world.bounds.y) == ((0.0, 10.0), (0.0, 10.0))
    assert len(world.obstacles) == 16
    assert {type(o).__name__ for o in world.obstacles} == {"Circle", "Polygon", "Wall"}
    assert {o.shape for o in world.obstacles if isinstance(o, Polygon)} == {
        "rectangle", "rotated_rectangle", "polygon"}
    robot = world.robot
    assert (robot.radius, robot.top_speed, robot.time_step) == (0.2, 0.35, 0.25)
    assert world.sensors.count == 18 and world.sensors.max_range == pytest.approx(1.6)


def test_the_goal_seeking_world():
    world = load_world(WORLDS / "paper_goal_seeking.yaml")
    r = world.robot.radius
    goal = world.goals[0]
    assert (goal.x, goal.y) == pytest.approx((36 * r, 4 * r))
    starts = {(round(p.x / r), round(p.y / r), round(math.degrees(p.heading)))
              for p in world.starts}
    assert len(world.starts) == 8 and {(4, 36, 180), (20, 20, 135)} <= starts
    assert sorted(round(math.degrees(p.heading)) % 360 for p in world.starts) == list(
        range(0, 360, 45))


def test_the_new_environment_has_a_start_and_a_goal():
    world = load_world(WORLDS / "new_environment.yaml")
    assert len(world.starts) == 1 and len(world.goals) == 1
    assert world.obstacles != load_world(WORLDS / "paper_training.yaml").obstacles


def test_the_local_minimum_traps_a_robot_driving_straight_at_the_goal():
    world = load_world(WORLDS / "local_minimum.yaml")
    simulator = Simulator(world)
    start, goal = world.starts[0], world.goals[0]
    assert math.atan2(goal.y - start.y, goal.x - start.x) == pytest.approx(start.heading)
    state = simulator.start_state(start.name, goal=goal.name)
    for _ in range(200):
        result = simulator.step(state, np.array([[world.robot.top_speed, 0.0]]))
        state = result.state
        if result.collided[0]:
            break
    # it stops against the U's back wall, inside the U (x 4.4..6.0, y 4.0..6.0)
    assert result.collided[0]
    assert state.x[0] == pytest.approx(6.0 - world.robot.radius, abs=1e-8)
    assert 4.0 < state.y[0] < 6.0


GOLDEN = sorted(FIXTURES.glob("*.expected"))


def test_there_are_golden_files_for_at_least_six_broken_worlds():
    assert len(GOLDEN) >= 6


@pytest.mark.parametrize("expected", GOLDEN, ids=lambda p: p.stem)
def test_golden_errors_of_broken_worlds(expected, monkeypatch):
    monkeypatch.chdir(FIXTURES)
    source = f"{expected.stem}.yaml"
    diagnostics = check_world_document(load_document(source))
    assert [d.render() for d in diagnostics] == expected.read_text(encoding="utf-8").splitlines()
    if any(d.severity == "error" for d in diagnostics):
        with pytest.raises(ConfigError):
            load_world(source)


def test_bad_yaml_and_includes_report_locations(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("kind: world\nname: [unclosed\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"broken\.yaml:\d+:\d+: error\[E001\]"):
        load_world(path)
    path.write_text("kind: world\nname: x\ninclude: [missing.yaml]\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"E104.*missing\.yaml"):
        load_world(path)


def test_an_uncovered_sensor_is_a_warning(tmp_path):
    world_file = make_world(tmp_path, sensors=(
        "{count: 3, spacing_degrees: 30, beam_width_degrees: 30, min_range: 0.01, "
        "max_range: 1.0}"), extra="sensor_groups: {front: {sensors: [2]}}\n").path
    messages = [d.render() for d in check_world_document(load_document(world_file))]
    assert messages == [f"{world_file}:7:17: warning[W602]: sensors in no sensor group: 1, 3"]


def _properties(node, path=""):
    """Every (path, schema) under a 'properties' keyword of the schema, outside the 'if'
    conditions (which select an obstacle's branch by its shape; they declare nothing)."""
    if isinstance(node, dict):
        for key, value in node.get("properties", {}).items():
            yield f"{path}.{key}", value
        for key, value in node.items():
            if key != "if":
                yield from _properties(value, f"{path}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _properties(value, f"{path}[{i}]")


def test_every_schema_property_has_a_title_and_a_description():
    schema = json.loads(SCHEMA.read_text(encoding="utf-8"))
    assert schema["$id"] == "https://fuzzyengine.dev/schemas/world.schema.json"
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    missing = [path for path, node in _properties(schema)
               if not (node.get("title") and node.get("description"))]
    assert missing == []


def test_schema_enums_match_the_model():
    schema = json.loads(SCHEMA.read_text(encoding="utf-8"))
    kinematics = schema["properties"]["robot"]["properties"]["kinematics"]["enum"]
    assert tuple(kinematics) == KINEMATICS
    shapes = schema["$defs"]["obstacle"]["properties"]["shape"]["enum"]
    assert [branch["then"]["$ref"].rsplit("/", 1)[1]
            for branch in schema["$defs"]["obstacle"]["allOf"]] == shapes


def test_rotated_rectangle_corners(tmp_path):
    world = make_world(tmp_path, "[{shape: rotated_rectangle, centre: [2, 2], size: [2, 1], "
                                 "angle_degrees: 90}]")
    corners = np.array(world.obstacles[0].vertices)
    assert corners == pytest.approx(np.array([[2.5, 1], [2.5, 3], [1.5, 3], [1.5, 1]]))


def test_golden_files_name_files_relative_to_the_fixtures():
    assert all(not Path(line.split(":", 1)[0]).is_absolute()
               for p in GOLDEN for line in p.read_text(encoding="utf-8").splitlines())
