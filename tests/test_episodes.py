"""Episodes in robot worlds: hand-computed metrics, stalls, collisions, batching, random starts,
trajectory files and rendering."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine import InputError
from fuzzyengine.control.controllers import load_controller
from fuzzyengine.plots.runs import render_trajectory
from fuzzyengine.runs.episodes import (
    EpisodeLimits,
    check_inputs,
    random_starts,
    run_episodes,
    save_trajectory,
    summarize,
    trajectory_document,
)
from fuzzyengine.world import Goal, load_world
from fuzzyengine.world.geometry import obstacle_clearances

ROOT = Path(__file__).resolve().parent.parent
ARENA = load_world(ROOT / "worlds" / "robots" / "paper_robot.yaml")   # empty 10 m x 10 m
LOCAL_MINIMUM = load_world(ROOT / "worlds" / "local_minimum.yaml")
NAVIGATOR = ROOT / "rulesets" / "navigator" / "selector.yaml"
EAST = Goal("east", 6.0, 5.0, 0.22)

RULESET = """\
kind: ruleset
name: drivers
behaviours:
  idle:
    inputs: {z: {universe: [0, 15], terms: {any: {shape: rectangle, params: [0, 15]}}}}
    outputs: {v: {universe: [0, 1], terms: {zero: {shape: triangle, params: [0, 0, 1]}},
                  no_rule_fired: {action: error}}}
    rules: "if z is any then v is zero"
controllers:
  straight: {kind: expression, inputs: {}, outputs: {v: "0.2", dtheta: "0"}}
  stop: {kind: expression, inputs: {}, outputs: {v: "0", dtheta: "0"}}
  blind: {kind: expression, inputs: {d9: scalar}, outputs: {v: d9, dtheta: "0"}}
  wrong: {kind: expression, inputs: {psi: vector}, outputs: {v: sum(psi), dtheta: "0"}}
"""


@pytest.fixture(scope="module")
def drivers(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("drivers") / "drivers.yaml"
    path.write_text(RULESET, encoding="utf-8")
    return path


def test_a_straight_run_to_the_goal_has_hand_computed_metrics(drivers: Path) -> None:
    (episode,) = run_episodes(load_controller(drivers, "straight"), ARENA,
                              np.array([[2.0, 5.0, 0.0]]), EAST, EpisodeLimits.for_robot(ARENA.robot, 500))
    metrics = episode.metrics()
    # 0.2 m/s x 0.25 s = 0.05 m a step; the centre is within 0.22 m of (6, 5) after 3.8 m
    assert metrics == {"reached_goal": True, "collisions": 0, "steps": 76,
                       "path_length_m": 3.8, "stalled": False, "switches": 0,
                       "min_clearance_m": 1.6,   # rim clearance saturates at the sensors' range
                       "cells_visited": 8,      # x from 2.0 to 5.8 m: 0.5 m cells 4..11
                       "near_collisions": 0, "failed": False, "end": "reached"}
    assert episode.poses.shape == (77, 3) and episode.active == ("straight",) * 76
    assert episode.poses[-1] == pytest.approx([5.8, 5.0, 0.0])


def test_driving_into_a_wall_counts_collisions_and_near_collisions(drivers: Path) -> None:
    (episode,) = run_episodes(load_controller(drivers, "straight"), ARENA,
                              np.array([[9.0, 5.0, 0.0]]), EAST, EpisodeLimits.for_robot(ARENA.robot, 30))
    metrics = episode.metrics()
    # the rim touches x = 10 after 0.8 m = 16 steps; every later step pushes into the wall
    assert episode.collisions == tuple(range(16, 31))
    assert (metrics["collisions"], metrics["near_collisions"]) == (15, 15)
    assert metrics["failed"] and metrics["end"] == "max_steps" and metrics["min_clearance_m"] == 0
    assert episode.poses[-1, 0] == pytest.approx(9.8)


def test_the_limits_follow_the_robot_unless_given() -> None:
    # The paper's robot (R = 0.2 m): stalled within R, a near collision below eps R = R / 10.
    paper = EpisodeLimits.for_robot(ARENA.robot, 100)
    assert ARENA.robot.radius == 0.2
    assert (paper.stall_distance, paper.near_collision) == (0.2, 0.02)
    big = dataclasses.replace(ARENA.robot, radius=0.5)
    scaled = EpisodeLimits.for_robot(big, 100)
    assert (scaled.stall_distance, scaled.near_collision) == (0.5, 0.05)
    given = EpisodeLimits.for_robot(big, 100, stall_distance=0.1, near_collision=0.3)
    assert (given.stall_distance, given.near_collision) == (0.1, 0.3)


def test_a_robot_that_does_not_move_stalls_after_the_window(drivers: Path) -> None:
    stop = load_controller(drivers, "stop")
    (default,) = run_episodes(stop, ARENA, np.array([[5.0, 5.0, 1.0]]), EAST,
                              EpisodeLimits.for_robot(ARENA.robot, 500))
    (short,) = run_episodes(stop, ARENA, np.array([[5.0, 5.0, 1.0]]), EAST,
                            EpisodeLimits.for_robot(ARENA.robot, 500, stall_window=10))
    assert (default.end, len(default.active)) == ("stalled", 40)
    assert (short.end, len(short.active)) == ("stalled", 10)
    assert default.metrics()["stalled"] and not default.metrics()["failed"]


def test_a_batch_of_episodes_equals_the_episodes_run_alone() -> None:
    navigator = load_controller(NAVIGATOR)
    starts = np.array([[1.5, 5.0, 0.0], [2.0, 2.0, 1.0], [8.0, 8.0, -2.0]])
    goal = LOCAL_MINIMUM.goals[0]
    limits = EpisodeLimits.for_robot(LOCAL_MINIMUM.robot, 150)
    batch = run_episodes(navigator, LOCAL_MINIMUM, starts, goal, limits)
    for start, together in zip(starts, batch, strict=True):
        (alone,) = run_episodes(navigator, LOCAL_MINIMUM, start[None], goal, limits)
        assert together.metrics() == alone.metrics()
        assert together.active == alone.active
        assert np.array_equal(together.poses, alone.poses)
        assert together.records["Gamma"] == pytest.approx(alone.records["Gamma"])
    assert set(batch[0].records) >= {"Gamma", "last_v", "c_a", "c_g", "Pi", "potential.E_rep"}
    assert len(batch[0].records["Gamma"]) == len(batch[0].active)
    assert set(batch[0].active) <= {"avoidance", "goal_seeking"}


def test_random_starts_are_seeded_free_and_away_from_the_goal() -> None:
    goal = LOCAL_MINIMUM.goals[0]

    def draw(seed: int) -> np.ndarray:
        return random_starts(LOCAL_MINIMUM, 50, np.random.default_rng(seed), goal,
                             clearance=0.3, goal_distance=2.0)

    poses = draw(5)
    assert np.array_equal(poses, draw(5)) and not np.array_equal(poses, draw(6))
    rims = obstacle_clearances(LOCAL_MINIMUM, poses[:, :2]).min(axis=1) - 0.2
    assert poses.shape == (50, 3) and rims.min() >= 0.3
    assert np.hypot(poses[:, 0] - goal.x, poses[:, 1] - goal.y).min() >= 2.0
    assert np.abs(poses[:, 2]).max() <= np.pi
    with pytest.raises(InputError, match="too little free space for 3 random starts"):
        random_starts(LOCAL_MINIMUM, 3, np.random.default_rng(0), goal, clearance=6.0,
                      goal_distance=0.0)


def test_a_controller_must_read_what_the_world_gives(drivers: Path) -> None:
    with pytest.raises(InputError, match=r"controller 'blind' reads 'd9', which world "
                       r"'paper_robot' does not give \(it gives d1, d2, d3, d4, d5, z, psi, "
                       r"readings, time_step"):
        check_inputs(load_controller(drivers, "blind"), ARENA)
    with pytest.raises(InputError, match="declares 'psi' as a vector, but world 'paper_robot' "
                       "gives one value per robot"):
        check_inputs(load_controller(drivers, "wrong"), ARENA)
    with pytest.raises(InputError, match="controller 'idle' gives v; a robot needs v, dtheta"):
        check_inputs(load_controller(drivers, "idle"), ARENA)


def test_trajectories_are_saved_as_json_and_rendered(drivers: Path, tmp_path: Path) -> None:
    episodes = run_episodes(load_controller(drivers, "straight"), ARENA,
                            np.array([[2.0, 5.0, 0.0], [9.0, 5.0, 0.0]]), EAST,
                            EpisodeLimits.for_robot(ARENA.robot, 30))
    path = tmp_path / "run.json"
    save_trajectory(path, episodes, world="arena", controller="straight")
    document = json.loads(path.read_text(encoding="utf-8"))
    assert document == trajectory_document(episodes, world="arena", controller="straight")
    assert document["format"] == "fuzzyengine-trajectory" and document["version"] == 1
    first, second = document["episodes"]
    assert len(first["poses"]) == 31 and first["active"] == ["straight"] * 30
    assert second["collisions"] == list(range(16, 31)) and second["result"]["collisions"] == 15
    assert summarize(episodes) == {"episodes": 2, "failed": 1, "collided": 1, "reached_goal": 0,
                                   "stalled": 0, "mean_steps_to_goal": None,
                                   "mean_path_length_m": None}
    image = render_trajectory(ARENA, document, tmp_path / "run.png")
    assert image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
