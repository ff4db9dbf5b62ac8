"""World families: the document and its located errors, deterministic generation of every kind,
the parameters honoured (measured on the geometry), the path search, the suite command."""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import numpy as np
import pytest
from test_world_helpers import REPO, make_world

from fuzzyengine.cli import main
from fuzzyengine.config.kinds import KINDS
from fuzzyengine.config.source import load_document
from fuzzyengine.config.validation import validate
from fuzzyengine.errors import ConfigError
from fuzzyengine.world import Circle, Polygon, load_world
from fuzzyengine.world.corridors import corridor_turns
from fuzzyengine.world.family import generate_world, load_family
from fuzzyengine.world.geometry import obstacle_clearances
from fuzzyengine.world.reachability import distance_field, occupancy, shortest_path
from fuzzyengine.world.world_yaml import world_text, write_world

SHIPPED = REPO / "worlds" / "families" / "generalisation.yaml"
NAVIGATOR = "rulesets/navigator/ruleset.yaml"

FAMILY = """\
kind: world_family
name: small
seed: 5
robot_world: robot.yaml
bounds: {x: [0, 10], y: [0, 10]}
starts_per_world: 2
goal_tolerance: 0.2
kinds:
  clutter: {worlds: 2, count: [8, 12], radius: [0.2, 0.4], min_gap: 0.6}
  corridor: {worlds: 2, width: [0.8, 1.0], turns: [2, 3], dead_ends: [1, 1]}
  trap: {worlds: 1, depth: [1.4, 1.6], width: [1.8, 2.0], opening_degrees: [0, 0]}
  rooms: {worlds: 2, rooms: [3, 3], door_width: [0.8, 0.9], door_offset: [1.0, 2.0]}
  mixed:
    worlds: 1
    trap: {depth: [1.2, 1.4], width: [1.6, 1.8], opening_degrees: [-10, 10]}
    clutter: {count: [4, 6], radius: [0.2, 0.3], min_gap: 0.6}
"""


@pytest.fixture
def family_file(tmp_path: Path) -> Path:
    (tmp_path / "robot.yaml").write_text(
        (REPO / "worlds" / "robots" / "paper_robot.yaml").read_text(encoding="utf-8"),
        encoding="utf-8")
    path = tmp_path / "family.yaml"
    path.write_text(FAMILY, encoding="utf-8")
    return path


def _generated(path: Path, kind: str, index: int = 0):
    family = load_family(path)
    spec = next(k for k in family.kinds if k.name == kind)
    return family, generate_world(family, spec, index)


def test_the_kind_is_in_the_table_and_the_shipped_family_validates():
    assert KINDS["world_family"].schema == "world_family"
    assert [d.render() for d in validate(SHIPPED)] == []
    family = load_family(SHIPPED)
    assert [k.name for k in family.kinds] == ["clutter", "corridor", "trap", "rooms", "mixed"]
    assert family.template.robot.radius == 0.2


@pytest.mark.parametrize("kind", ["clutter", "corridor", "trap", "rooms", "mixed"])
def test_every_kind_generates_worlds_that_validate_when_written(family_file, tmp_path, kind):
    family, generated = _generated(family_file, kind)
    world = generated.world
    assert len(world.starts) == 2 and len(world.goals) == 1 and world.obstacles
    path = write_world(tmp_path / f"{world.name}.yaml", world)
    assert [d.render() for d in validate(path)] == []
    loaded = load_world(path)
    assert (loaded.obstacles, loaded.starts, loaded.goals) == (world.obstacles, world.starts,
                                                               world.goals)
    assert (loaded.robot, loaded.sensors, loaded.groups) == (family.template.robot,
                                                             family.template.sensors,
                                                             family.template.groups)
    for pose, path_found in zip(world.starts, generated.paths, strict=True):
        assert path_found.length >= math.dist((pose.x, pose.y), (world.goals[0].x, world.goals[0].y))
        clearance = obstacle_clearances(world, path_found.points).min(axis=1)
        assert clearance.min() >= world.robot.radius - 1e-9


def test_generation_is_deterministic_and_world_k_does_not_depend_on_the_count(family_file):
    family = load_family(family_file)
    spec = family.kinds[0]
    first = world_text(generate_world(family, spec, 1).world)
    assert world_text(generate_world(family, spec, 1).world) == first
    bigger = family.overridden(worlds=7)
    assert world_text(generate_world(bigger, bigger.kinds[0], 1).world) == first
    assert world_text(generate_world(family, spec, 0).world) != first
    other_seed = family.overridden(seed=6)
    assert world_text(generate_world(other_seed, other_seed.kinds[0], 1).world) != first


def test_clutter_keeps_its_gaps_counts_and_radii(family_file):
    for index in range(2):
        _, generated = _generated(family_file, "clutter", index)
        discs = [o for o in generated.world.obstacles if isinstance(o, Circle)]
        assert 8 <= len(discs) <= 12
        assert all(0.2 <= d.radius <= 0.4 for d in discs)
        gaps = [math.dist(a.centre, b.centre) - a.radius - b.radius
                for k, a in enumerate(discs) for b in discs[k + 1:]]
        assert min(gaps) >= 0.6 - 1e-9
        (y0, y1) = generated.world.bounds.y
        assert min(min(d.centre[1] - d.radius - y0, y1 - d.centre[1] - d.radius)
                   for d in discs) >= 0.6 - 1e-9


def test_a_corridor_has_its_width_and_turns(family_file):
    _, generated = _generated(family_file, "corridor", 1)
    about, world = generated.about, generated.world
    assert 0.8 <= about["width"] <= 1.0 and about["turns"] in (2, 3)
    assert corridor_turns(about["path"]) == about["turns"]
    assert len(about["branches"]) == 1
    # measured: across the first run, through the start, the free span is the width (the
    # start cell connects only to the next cell of the walk, along the run)
    (i0, _), (i1, _) = about["path"][:2]
    across = 1 if i1 != i0 else 0
    start, step = world.starts[0], 0.001
    offsets = np.arange(-1.5, 1.5, step)
    points = np.tile([start.x, start.y], (len(offsets), 1))
    points[:, across] += offsets
    free = obstacle_clearances(world, points).min(axis=1) > 0
    assert free.sum() * step == pytest.approx(about["width"], abs=2 * step)


def test_rooms_doors_have_their_width_and_offset(family_file):
    _, generated = _generated(family_file, "rooms")
    world = generated.world
    middle = sum(world.bounds.y) / 2
    walls = sorted((o for o in world.obstacles if isinstance(o, Polygon)),
                   key=lambda p: (p.vertices[0][0], p.vertices[0][1]))
    assert len(walls) == 4  # 3 rooms: 2 walls, each in two pieces around its door
    for below, above in zip(walls[::2], walls[1::2], strict=True):
        low, high = max(y for _, y in below.vertices), min(y for _, y in above.vertices)
        assert 0.8 <= high - low <= 0.9 + 1e-9
        assert 1.0 - 1e-9 <= abs((low + high) / 2 - middle) <= 2.0 + 1e-9
    assert all(p.y == middle for p in world.starts) and world.goals[0].y == middle


def test_a_trap_opening_faces_the_start_side(family_file):
    _, generated = _generated(family_file, "trap")
    (trap,) = generated.world.obstacles
    xs = [x for x, _ in trap.vertices]
    # opening 0: the U's two arm ends are its westmost vertices (four at the same x)
    assert sorted(xs)[:4] == [min(xs)] * 4
    depth = max(xs) - min(xs) - 0.2
    assert 1.4 - 1e-9 <= depth <= 1.6 + 1e-9
    assert all(p.x < min(xs) for p in generated.world.starts)
    assert generated.world.goals[0].x > max(xs)


def _write_family(tmp_path: Path, replacements: dict[str, str]) -> Path:
    text = FAMILY
    for old, new in replacements.items():
        assert old in text
        text = text.replace(old, new)
    (tmp_path / "robot.yaml").write_text(
        (REPO / "worlds" / "robots" / "paper_robot.yaml").read_text(encoding="utf-8"),
        encoding="utf-8")
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    return path


BROKEN = {
    "radius_high_to_low": ({"radius: [0.2, 0.4]": "radius: [0.4, 0.2]"},
                           ["bad.yaml:9:48: error[E640]: 'kinds.clutter.radius' must be [low, high] "
                            "with low <= high; found [0.4, 0.2]"]),
    "narrow_corridor": ({"width: [0.8, 1.0]": "width: [0.4, 1.0]"},
                        ["bad.yaml:10:32: error[E642]: a corridor 0.4 m wide is too narrow for the "
                         "robot (radius 0.2 m): it needs more than 2R = 0.4 m"]),
    "clutter_too_dense": ({"count: [8, 12]": "count: [60, 70]"},
                          ["bad.yaml:9:31: error[E643]: 60 discs of radius 0.2 m with gaps of 0.6 "
                           "m would cover 76% of the clutter band (6 m x 10 m); discs placed at "
                           "random jam beyond 55%"]),
    "too_many_worlds": ({"clutter: {worlds: 2,": "clutter: {worlds: 2000,"},
                        ["bad.yaml:9:3: error[E645]: the family asks for 2006 worlds; at most 1000 "
                         "are allowed"]),
    "door_off_the_wall": ({"door_offset: [1.0, 2.0]": "door_offset: [1.0, 4.8]"},
                          ["bad.yaml:12:74: error[E646]: a door 0.9 m wide offset by 4.8 m leaves "
                           "the wall (5 m either side of the middle line)"]),
    "trap_too_big": ({"depth: [1.4, 1.6]": "depth: [1.4, 9.0]"},
                     ["bad.yaml:11:28: error[E644]: the largest trap (9 m deep, 2 m wide, walls "
                      "included: 9.51 m across) does not fit the middle of the bounds (6 m)"]),
    "missing_robot": ({"robot_world: robot.yaml": "robot_world: nowhere.yaml"},
                      ["bad.yaml:4:14: error[E641]: robot_world 'nowhere.yaml' is not a valid "
                       "world file (1 error(s), below)"]),
}


@pytest.mark.parametrize("case", sorted(BROKEN))
def test_bad_families_give_located_errors(tmp_path, monkeypatch, case):
    replacements, expected = BROKEN[case]
    path = _write_family(tmp_path, replacements)
    monkeypatch.chdir(tmp_path)
    rendered = [d.render().splitlines()[0] for d in validate("bad.yaml")]
    assert rendered[:len(expected)] == expected
    with pytest.raises(ConfigError):
        load_family(path)


def test_a_world_that_cannot_be_generated_is_an_error_not_a_dropped_world(tmp_path):
    # 30 discs pass the density check (38% < 55%) but jam around the trap in every layout
    path = _write_family(tmp_path, {"count: [4, 6], radius: [0.2, 0.3], min_gap: 0.6":
                                    "count: [30, 30], radius: [0.2, 0.3], min_gap: 0.6"})
    family = load_family(path)
    spec = next(k for k in family.kinds if k.name == "mixed")
    with pytest.raises(ConfigError, match=r"E650.*could not generate mixed world 0"):
        generate_world(family, spec, 0)


# -- the path search against hand-derived cases --------------------------------------------

def _path(world, start, goal):
    return shortest_path(distance_field(occupancy(world), goal), world, start)


def test_in_an_empty_arena_the_shortest_path_is_the_straight_line(tmp_path):
    world = make_world(tmp_path, bounds="{x: [0, 10], y: [0, 10]}")
    start, goal = (1.0, 1.3), (8.7, 6.1)
    found = _path(world, start, goal)
    straight = math.dist(start, goal)
    assert found.length == pytest.approx(straight, abs=1e-9)
    # the grid path before shortening: octile, at most 1.0824 x straight, plus a cell diagonal
    # at each end (cell = R / 2 = 0.1 m)
    cell = world.robot.radius / 2
    assert straight <= found.grid_length <= 1.0824 * straight + 2 * math.sqrt(2) * cell


def test_a_wall_with_a_gap_is_passed_through_the_gap(tmp_path):
    # a thin wall x = 5 from y 0 to 7 and from 8 to 10: the gap is y 7..8 (R = 0.2)
    world = make_world(tmp_path, "[{shape: wall, points: [[5, 0], [5, 7]]}, "
                                 "{shape: wall, points: [[5, 8], [5, 10]]}]",
                       bounds="{x: [0, 10], y: [0, 10]}")
    found = _path(world, (2.0, 5.0), (8.0, 5.0))
    points = found.points
    crossing = np.flatnonzero(np.diff(np.sign(points[:, 0] - 5.0)))[0]
    a, b = points[crossing], points[crossing + 1]
    y = a[1] + (5.0 - a[0]) * (b[1] - a[1]) / (b[0] - a[0])
    assert 7.2 - 1e-9 <= y <= 7.8 + 1e-9  # through the gap, R clear of its ends
    # no path is shorter than two straight legs to the gap's lowest clear point (5, 7.2);
    # a path via (5, 7.3) is at most a cell longer
    assert 2 * math.hypot(3, 2.2) - 1e-9 <= found.length <= 2 * math.hypot(3, 2.3)


def test_a_goal_in_a_closed_box_is_unreachable(tmp_path):
    box = ("[{shape: wall, points: [[6, 4], [8, 4], [8, 6], [6, 6], [6, 4]]}]")
    world = make_world(tmp_path, box, bounds="{x: [0, 10], y: [0, 10]}")
    assert _path(world, (2.0, 5.0), (7.0, 5.0)) is None
    assert _path(world, (2.0, 5.0), (2.0, 8.0)) is not None


# -- the command -----------------------------------------------------------------------------

def test_the_suite_command_prints_its_table_and_writes_its_results(family_file, tmp_path,
                                                                   capsys, monkeypatch):
    monkeypatch.chdir(REPO)
    out = tmp_path / "out"
    code = main(["suite", str(family_file), "--ruleset", NAVIGATOR, "--controller",
                 "force-field", "--worlds", "1", "--starts", "1", "--max-steps", "150",
                 "--out", str(out)])
    text = capsys.readouterr().out.splitlines()
    assert code == 0
    assert text[0] == ("family small (seed 5): 5 worlds x 1 starts, controller force_field, "
                       "at most 150 steps")
    assert text[1].split()[:6] == ["kind", "episodes", "reached", "collided", "stalled", "timed"]
    assert [line.split()[0] for line in text[2:]] == ["clutter", "corridor", "trap", "rooms",
                                                       "mixed", "all"]
    assert all(line.split()[1] == "1" for line in text[2:7]) and text[7].split()[1] == "5"
    results = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert results["summary"]["all"]["episodes"] == 5
    rows = results["episodes"]
    assert sum(results["summary"]["all"][k] for k in ("reached", "collided", "stalled",
                                                       "timed_out")) == 5
    assert (out / "results.csv").read_text(encoding="utf-8").count("\n") == 6
    for row in rows:
        assert (out / "worlds" / f"{row['world']}.yaml").is_file()
        trajectory = json.loads((out / "trajectories" / f"{row['world']}.json").read_text())
        assert len(trajectory["episodes"]) == 1
    assert validate(out / "worlds") == []


def test_the_suite_command_refuses_bad_input(family_file, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(REPO)
    bad = _write_family(tmp_path, {"width: [0.8, 1.0]": "width: [0.3, 1.0]"})
    assert main(["suite", str(bad), "--ruleset", NAVIGATOR]) == 1
    assert "E642" in capsys.readouterr().err
    assert main(["suite", str(family_file), "--ruleset", str(tmp_path / "none")]) == 2
    with pytest.raises(SystemExit) as caught:
        main(["suite", str(family_file), "--ruleset", NAVIGATOR, "--worlds", "0"])
    assert caught.value.code == 2


def test_plot_family_draws_one_world_per_kind(family_file, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    out = tmp_path / "family.png"
    assert main(["plot", "family", str(family_file), "-o", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert capsys.readouterr().out.strip() == f"wrote {out}"


def test_a_written_world_is_a_document_of_its_kind(family_file, tmp_path):
    _, generated = _generated(family_file, "rooms")
    text = world_text(generated.world, schema="../schemas/world.schema.json")
    assert text.splitlines()[0] == "# yaml-language-server: $schema=../schemas/world.schema.json"
    path = tmp_path / "w.yaml"
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    assert load_document(path).data["kind"] == "world"
