"""One robot's step on Python floats (the simulator's path for N = 1) against the arrays' path
(N >= 2), bit for bit: poses, flags, clearance, every observation, collisions included."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_world_helpers import WORLDS, make_world, random_poses

from fuzzyengine.world import Simulator, Step, load_world
from fuzzyengine.world.collision import first_contact, first_contact_one
from fuzzyengine.world.geometry import cell_rows
from fuzzyengine.world.sensors import (
    beam_matrix,
    beam_rows,
    circle_ranges,
    circle_ranges_one,
    segment_ranges,
    segment_ranges_one,
)

STATE_FIELDS = ("x", "y", "theta", "world", "goal_x", "goal_y", "goal_tolerance", "steps",
                "clearance")


def bits(value: np.ndarray) -> tuple[str, tuple[int, ...], bytes]:
    """What must agree: dtype, shape and every bit (so NaN == NaN, and -0.0 != 0.0)."""
    value = np.ascontiguousarray(value)
    return value.dtype.str, value.shape, value.tobytes()


def assert_same_observation(one: dict, many: dict, i: int) -> None:
    assert list(one) == list(many)
    for name, value in one.items():
        assert bits(value) == bits(many[name][i:i + 1]), name


def assert_same_step(one: Step, many: Step, i: int) -> None:
    """``one`` (a step of one robot) is robot ``i`` of ``many``."""
    for field in STATE_FIELDS:
        assert bits(getattr(one.state, field)) == bits(getattr(many.state, field)[i:i + 1]), field
    for flag in ("collided", "reached", "clipped", "clearance"):
        assert bits(getattr(one, flag)) == bits(getattr(many, flag)[i:i + 1]), flag
    assert_same_observation(one.observation, many.observation, i)


def actions(rng: np.random.Generator, count: int, top: float) -> np.ndarray:
    """Rough driving: speeds beyond both limits, exact zeros and top speeds, wild turns."""
    v = rng.choice([0.0, -0.0, top, -0.3, 9.0]).repeat(count)
    v = np.where(rng.random(count) < 0.7, rng.uniform(0.5 * top, 1.5 * top, count), v)
    turn = np.where(rng.random(count) < 0.3, rng.uniform(-2.0, 2.0, count), 0.0)
    return np.stack([v, turn], axis=1)


def test_one_robot_steps_exactly_as_in_a_batch_in_the_paper_world():
    world = load_world(WORLDS / "paper_training.yaml")
    simulator = Simulator(world)
    rng = np.random.default_rng(2024)
    poses = random_poses(world, 6, rng, margin=0.0)
    batch = simulator.initial_state(poses, goals=(8.5, 5.0), tolerance=0.3)
    alone = [simulator.initial_state(pose, goals=(8.5, 5.0), tolerance=0.3) for pose in poses]
    start = simulator.observe(batch)
    for i, state in enumerate(alone):
        assert_same_observation(simulator.observe(state), start, i)
    collided = tested = 0
    robot = world.robot
    for _ in range(300):
        action = actions(rng, 6, robot.top_speed)
        travel = np.clip(action[:, 0], 0.0, robot.top_speed) * robot.time_step
        tested += int((batch.clearance <= travel).sum())
        result = simulator.step(batch, action)
        for i, state in enumerate(alone):
            one = simulator.step(state, action[i:i + 1])
            assert_same_step(one, result, i)
            alone[i] = one.state
        batch = result.state
        collided += int(result.collided.sum())
    assert collided > 30 and tested > 100  # the swept-disc test ran, and often hit


def arrays_step(simulator: Simulator, state, action, rng) -> Step:
    """The arrays' path for any N, which :meth:`Simulator.step` takes for N >= 2 (called
    directly so that one robot draws the same noise on both paths)."""
    v, turn, clipped = simulator._clip(action, state.size)
    with np.errstate(divide="ignore", invalid="ignore"):
        return simulator._advance(state, v, turn, clipped, rng)


def arrays_observe(simulator: Simulator, state, rng) -> dict:
    """The arrays' path of :meth:`Simulator.observe`, for any N."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return simulator._sense(*simulator._gather(state), state.x, state.y, state.theta,
                                state, rng)[0]


RING = ("{count: 11, angles_degrees: [180, -170, -120, -60, -5, 0, 5, 60, 120, 170, 90], "
        "beam_width_degrees: 40, min_range: 0.0, max_range: 1.2, "
        "noise: {model: gaussian, sigma: 0.05, seed: 3}}")
CLUTTER = ("[{shape: wall, points: [[3, 0.5], [3, 3.0], [3.8, 3.8]]},"
           " {shape: circle, centre: [1.5, 3.5], radius: 0.4},"
           " {shape: circle, centre: [4.2, 1.0], radius: 0.15},"
           " {shape: polygon, vertices: [[3.6, 1.6], [4.5, 1.8], [4.2, 2.6]]}]")
SUITS = """\
sensor_groups:
  back: {sensors: [1, 2, 10]}
  ahead: {sensors: [6]}
"""


def ring_world(folder, kinematics="unicycle"):
    return make_world(folder, CLUTTER, sensors=RING, kinematics=kinematics, speed=1.5,
                      extra=SUITS)


@pytest.mark.parametrize("setup", ["noisy ring, unicycle", "noisy ring", "third world",
                                   "sparse"])
def test_one_robot_takes_the_same_values_on_both_paths(tmp_path, setup):
    if setup.startswith("noisy ring"):
        worlds = [ring_world(tmp_path, "unicycle" if "unicycle" in setup else "turn_then_move")]
    elif setup == "sparse":  # cells that list no segment, a beam that sees nothing
        worlds = [make_world(tmp_path, "[{shape: circle, centre: [6, 6], radius: 0.3}]",
                             bounds="{x: [0, 12], y: [0, 12]}", speed=2.0)]
    else:
        worlds = [load_world(WORLDS / f"{name}.yaml")
                  for name in ("paper_training", "new_environment", "local_minimum")]
    simulator = Simulator(worlds)
    rng = np.random.default_rng(7)
    state = simulator.initial_state(random_poses(worlds[-1], 1, rng, margin=0.0),
                                    world=len(worlds) - 1, goals=(2.0, 2.0), tolerance=0.5)
    fast, arrays = np.random.default_rng(5), np.random.default_rng(5)
    assert_same_observation(simulator.observe(state, fast), arrays_observe(simulator, state,
                                                                             arrays), 0)
    collided = 0
    for _ in range(300):
        action = actions(rng, 1, worlds[0].robot.top_speed)
        one = simulator.step(state, action, fast)
        assert_same_step(one, arrays_step(simulator, state, action, arrays), 0)
        state, collided = one.state, collided + int(one.collided[0])
    assert collided > 5


def test_one_robot_reads_as_in_a_batch_at_random_poses(tmp_path):
    # without noise both cuts apply: far primitives, and beams out of a primitive's extent
    # (here beams overlap, are out of order and straddle +-180 degrees)
    world = make_world(tmp_path, CLUTTER, sensors=RING.replace(", noise: {model: gaussian, "
                                                                "sigma: 0.05, seed: 3}", ""))
    simulator = Simulator(world)
    poses = random_poses(world, 1500, np.random.default_rng(8), margin=0.0)
    together = simulator.observe(simulator.initial_state(poses))
    seen = 0
    for i, pose in enumerate(poses):
        alone = simulator.observe(simulator.initial_state(pose))
        assert_same_observation(alone, together, i)
        seen += int((alone["readings"] < world.sensors.max_range).sum())
    assert seen > 3000


def test_a_mapping_action_steps_one_robot_like_an_array():
    simulator = Simulator(load_world(WORLDS / "paper_training.yaml"))
    state = simulator.start_state("corridor")
    given = simulator.step(state, {"v": 0.3, "dtheta": -0.2})
    assert_same_step(given, simulator.step(state, np.array([[0.3, -0.2]])), 0)


def beam_tables(folder):
    world = ring_world(folder)
    beams = beam_matrix(world.sensors)
    return beams, beam_rows(world.sensors, beams)


UNIT = [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0), (1.0, -0.0), (-0.0, 1.0)]


def test_the_segment_kernel_for_one_robot_matches_the_arrays(tmp_path):
    beams, rows = beam_tables(tmp_path)
    rng = np.random.default_rng(1)
    angle = rng.uniform(-math.pi, math.pi, 400)
    towards = np.concatenate([np.array(UNIT * 4).T, [np.cos(angle), np.sin(angle)]], axis=1)
    count = towards.shape[1]
    h = np.where(rng.random(count) < 0.2, 0.0, rng.uniform(0.0, 2.0, count))
    s_min = np.where(rng.random(count) < 0.2, 0.0, rng.uniform(-3.0, 1.0, count))
    s_max = s_min + np.where(rng.random(count) < 0.1, 0.0, rng.uniform(0.0, 3.0, count))
    with np.errstate(divide="ignore", invalid="ignore"):
        expected = segment_ranges(beams, h[None], (h * h)[None], s_min[None], s_max[None],
                                  towards[:, None])  # one segment, each k a robot
    every = range(len(rows.order))
    for k in range(count):
        ranges = [math.inf] * len(every)
        segment_ranges_one(ranges, rows, every, h[k], h[k] * h[k], s_min[k], s_max[k],
                           towards[0, k], towards[1, k])
        assert ranges == expected[:, k].tolist()


def test_the_circle_kernel_for_one_robot_matches_the_arrays(tmp_path):
    beams, rows = beam_tables(tmp_path)
    rng = np.random.default_rng(2)
    angle = rng.uniform(-math.pi, math.pi, 400)
    towards = np.concatenate([np.array(UNIT * 4).T, [np.cos(angle), np.sin(angle)]], axis=1)
    count = towards.shape[1]
    radius = rng.uniform(0.0, 1.0, count)
    distance = radius + rng.uniform(1e-9, 2.0, count)
    gap = distance - radius
    with np.errstate(divide="ignore", invalid="ignore"):
        expected = circle_ranges(beams, distance[None], towards[:, None], radius[None],
                                 gap[None])  # one circle, each k a robot
    every = range(len(rows.order))
    for k in range(count):
        ranges = [math.inf] * len(every)
        circle_ranges_one(ranges, rows, every, distance[k], radius[k], gap[k], towards[0, k],
                          towards[1, k])
        assert ranges == expected[:, k].tolist()


def test_the_swept_disc_for_one_robot_matches_the_arrays():
    simulator = Simulator(load_world(WORLDS / "paper_training.yaml"))
    scene, radius = simulator.scene, simulator.robot.radius
    segments, circles = cell_rows(scene, padded=True)
    rng = np.random.default_rng(3)
    hits = 0
    for _ in range(400):
        x, y = rng.uniform(0.2, 9.8, 2)
        length, heading = rng.choice([0.0, 1e-3, rng.uniform(0.0, 2.0)]), rng.uniform(-4, 4)
        mx, my = length * math.cos(heading), length * math.sin(heading)
        cell = simulator._cell(x, y, 0)
        columns = scene.cell_circles[:, :, cell:cell + 1] if circles[cell] else None
        with np.errstate(divide="ignore", invalid="ignore"):
            expected = first_contact(scene.cell_segments[:, :, cell:cell + 1], columns,
                                     np.array([x]), np.array([y]), np.array([mx]),
                                     np.array([my]), radius)[0]
        tau = first_contact_one(segments[cell], circles[cell], x, y, mx, my, radius)
        assert tau == expected  # the same τ, or inf for both
        hits += tau <= 1.0
    assert hits > 40
