"""Beam sensors against geometry worked out by hand, and the sensor suits of eq. (2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_world_helpers import WORLDS, make_world

from fuzzyengine.world import Simulator, load_world
from fuzzyengine.world.sensors import segment_ranges

R = 0.2


def reading(world, x, y, heading_degrees=0.0):
    simulator = Simulator(world)
    state = simulator.initial_state([[x, y, math.radians(heading_degrees)]])
    return simulator.observe(state)["readings"][0]


WALL = "[{shape: wall, points: [[3, 1], [3, 4]]}]"


def test_wall_straight_ahead_reads_its_distance_from_the_rim(tmp_path):
    world = make_world(tmp_path, WALL)
    assert reading(world, 1.0, 2.5)[0] == pytest.approx(3.0 - 1.0 - R)


def test_oblique_beam_reads_the_nearest_point_on_its_edge(tmp_path):
    # a beam at 30 deg, 10 deg wide: the wall x = 3 is nearest along the beam's right edge (25 deg)
    sensors = ("{count: 1, angles_degrees: [30], beam_width_degrees: 10, min_range: 0.01, "
               "max_range: 3.0}")
    world = make_world(tmp_path, WALL, sensors=sensors)
    assert reading(world, 1.0, 2.5)[0] == pytest.approx(2.0 / math.cos(math.radians(25)) - R)


def test_wall_seen_end_on_reads_its_near_end(tmp_path):
    # the wall's line passes through the robot's centre (the degenerate case h = 0)
    world = make_world(tmp_path, "[{shape: wall, points: [[2, 2.5], [4, 2.5]]}]")
    assert reading(world, 1.0, 2.5)[0] == pytest.approx(2.0 - 1.0 - R)
    assert reading(world, 1.0, 2.5, heading_degrees=180)[0] == pytest.approx(1.0 - R)  # bound x = 0


@pytest.mark.parametrize(("pose", "expected"), [
    ((3.0, 4.0), [0.3, 1.8, 0.8, 2.8]),  # above the vertical wall's line: only -90 deg sees it
    ((2.5, 1.0), [0.8, 0.3, 3.0, 0.3]),  # east of the horizontal wall, on its line
])
@pytest.mark.parametrize("robots", [1, 2])
def test_a_wall_whose_line_passes_through_the_centre_is_seen_only_along_it(tmp_path, pose,
                                                                          expected, robots):
    # h = 0: the beams that face away from the wall must not see it (they once read it, or NaN)
    sensors = ("{count: 4, angles_degrees: [-90, 0, 90, 180], beam_width_degrees: 10, "
               "min_range: 0.01, max_range: 3.0}")
    walls = ("[{shape: wall, points: [[3, 0.5], [3, 3.5]]},"
             " {shape: wall, points: [[0.5, 1], [2, 1]]}]")
    simulator = Simulator(make_world(tmp_path, walls, sensors=sensors))
    state = simulator.initial_state([[*pose, 0.0]] * robots)
    assert simulator.observe(state)["readings"][0] == pytest.approx(expected)


def circle_at(bearing_degrees, distance=2.0, radius=0.1, centre=(1.0, 2.5)):
    b = math.radians(bearing_degrees)
    x, y = centre[0] + distance * math.cos(b), centre[1] + distance * math.sin(b)
    return f"[{{shape: circle, centre: [{x!r}, {y!r}], radius: {radius}}}]"


def test_circle_inside_the_beam_but_off_its_axis_is_seen(tmp_path):
    # at 4 deg the disc (angular radius asin(0.1/2) = 2.87 deg) misses the beam's axis ray
    world = make_world(tmp_path, circle_at(4.0))
    assert reading(world, 1.0, 2.5)[0] == pytest.approx(2.0 - 0.1 - R)


def test_circle_poking_into_the_beam_is_seen_on_the_beam_edge(tmp_path):
    world = make_world(tmp_path, circle_at(7.8))
    offset = math.radians(7.8 - 5.0)  # from the beam's left edge at +5 deg
    entry = 2.0 * math.cos(offset) - math.sqrt(0.1 ** 2 - (2.0 * math.sin(offset)) ** 2)
    assert reading(world, 1.0, 2.5)[0] == pytest.approx(entry - R)


def test_circle_just_outside_the_beam_is_not_seen(tmp_path):
    world = make_world(tmp_path, circle_at(5.0 + math.degrees(math.asin(0.1 / 2.0)) + 0.01))
    assert reading(world, 1.0, 2.5)[0] == 3.0  # max_range: the bound x = 5 is 3.8 m away


def test_polygon_corner_pointing_at_the_robot(tmp_path):
    diamond = "[{shape: polygon, vertices: [[3, 2.5], [3.5, 2], [4, 2.5], [3.5, 3]]}]"
    world = make_world(tmp_path, diamond)
    assert reading(world, 1.0, 2.5)[0] == pytest.approx(2.0 - R)


@pytest.mark.parametrize(("x", "expected"), [(2.79, 0.01), (2.795, 0.01), (1.0, 1.8),
                                              (0.1 + R, 2.7 - R)])
def test_readings_are_clipped_to_min_and_max_range(tmp_path, x, expected):
    sensors = ("{count: 1, angles_degrees: [0], beam_width_degrees: 10, min_range: 0.01, "
               "max_range: 2.5}")
    world = make_world(tmp_path, WALL, sensors=sensors)
    assert reading(world, x, 2.5)[0] == pytest.approx(min(max(expected, 0.01), 2.5))


def test_an_empty_beam_reads_max_range(tmp_path):
    sensors = ("{count: 1, angles_degrees: [0], beam_width_degrees: 10, min_range: 0.01, "
               "max_range: 1.0}")
    world = make_world(tmp_path, sensors=sensors, bounds="{x: [0, 20], y: [0, 5]}")
    assert reading(world, 1.0, 2.5)[0] == 1.0


def test_paper_sensor_angles_and_suits():
    world = load_world(WORLDS / "robots" / "paper_robot.yaml")
    angles = np.degrees(world.sensors.angles)
    assert angles == pytest.approx([(j - 9.5) * 11.25 for j in range(1, 19)])
    assert angles[0] == pytest.approx(-95.625)  # sensor 1 is the rightmost
    suits = {g.name: g.sensors for g in world.groups}
    assert suits == {"d1": (1, 2, 3), "d2": (4, 5, 6, 7), "d3": (8, 9, 10, 11),
                     "d4": (12, 13, 14, 15), "d5": (16, 17, 18)}  # eq. 2: 3, 4, 4, 4, 3
    assert world.sensors.max_range == pytest.approx(8 * world.robot.radius)
    assert world.sensors.min_range < 0.1 * world.robot.radius


def test_suits_report_r_plus_the_minimum_of_their_readings():
    world = load_world(WORLDS / "paper_training.yaml")
    simulator = Simulator(world)
    state = simulator.initial_state([[5.6, 4.4, math.radians(90)], [1.6, 7.85, 0.0]])
    observation = simulator.observe(state)
    readings = observation["readings"]
    for name, sensors in [("d1", (1, 2, 3)), ("d2", (4, 5, 6, 7)), ("d3", (8, 9, 10, 11)),
                          ("d4", (12, 13, 14, 15)), ("d5", (16, 17, 18))]:
        expected = R + readings[:, [j - 1 for j in sensors]].min(axis=1)
        assert observation[name] == pytest.approx(expected)
    assert observation["d1"][1] == pytest.approx(R + 0.45 - R)  # the corridor's south side
    assert observation["d5"][1] == pytest.approx(R + 0.45 - R)  # and its north side


def test_a_wall_on_the_right_shows_in_the_right_hand_suits():
    world = load_world(WORLDS / "paper_goal_seeking.yaml")  # an empty arena
    simulator = Simulator(world)
    # heading north, 0.5 m from the east wall: the wall is on the robot's right.  Each suit
    # sees it at the edge of its sector nearest to the wall's normal (-90 deg): d1's sector
    # contains the normal, d2's edge is 22.5 deg from it, d3's 67.5 deg.
    observation = simulator.observe(simulator.initial_state([[9.5, 5.0, math.pi / 2]]))
    values = [observation[d][0] for d in ("d1", "d2", "d3", "d4", "d5")]
    assert values == pytest.approx([0.5, 0.5 / math.cos(math.radians(22.5)),
                                    0.5 / math.cos(math.radians(67.5)), 1.8, 1.8])


def _dense_nearest(world, x, y, lo, hi):
    """Nearest sampled obstacle point with bearing in [lo, hi] (a fine sampling of edges)."""
    from fuzzyengine.world.geometry import world_circles, world_segments

    starts, ends, _ = world_segments(world)
    t = np.linspace(0.0, 1.0, 4001)[:, None, None]
    points = (starts + t * (ends - starts)).reshape(-1, 2)
    circles = world_circles(world)
    phi = np.linspace(-math.pi, math.pi, 4001)[:, None]
    if len(circles):
        rims = np.stack([circles[:, 0] + circles[:, 2] * np.cos(phi),
                         circles[:, 1] + circles[:, 2] * np.sin(phi)], -1).reshape(-1, 2)
        points = np.concatenate([points, rims])
    rel = points - (x, y)
    off = np.remainder(np.arctan2(rel[:, 1], rel[:, 0]) - lo, 2 * math.pi)
    inside = off <= hi - lo
    return np.hypot(rel[inside, 0], rel[inside, 1]).min(initial=np.inf)


def test_readings_match_a_dense_sampling_of_the_paper_world():
    world = load_world(WORLDS / "paper_training.yaml")
    simulator = Simulator(world)
    poses = [(5.6, 4.4, 1.0), (1.6, 7.85, 0.2), (3.0, 2.2, -2.0), (8.0, 6.5, 2.8)]
    observation = simulator.observe(simulator.initial_state(poses))["readings"]
    half = world.sensors.beam_width / 2
    for (x, y, theta), row in zip(poses, observation, strict=True):
        for axis, value in zip(world.sensors.angles, row, strict=True):
            nearest = _dense_nearest(world, x, y, theta + axis - half, theta + axis + half)
            expected = min(max(nearest - R, 0.01), 1.6)
            assert value <= expected + 1e-9  # exact: never farther than a sampled point
            assert value == pytest.approx(expected, abs=2e-3)


def test_a_beam_edge_parallel_to_the_line_with_a_negative_zero_cosine():
    # f = (1, -0.0): the line x = 1 straight ahead, the segment y in [-0.5, 0.5].  The beam's
    # right edge points along f, its left edge b = (-0.0, 1) along the line, so b.f = -0.0:
    # the left edge never meets the line and must not bound the segment (an s/-0 = -inf
    # would empty the sector).  Table rows: B[component of f][dot, cross][right, left].
    beams = np.array([[[1.0, -0.0], [0.0, 1.0]],
                      [[0.0, 1.0], [-1.0, 0.0]]])[..., None, None, None]
    one = np.ones((1, 1))
    towards = np.array([1.0, -0.0]).reshape(2, 1, 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        squared = segment_ranges(beams, one, one, -0.5 * one, 0.5 * one, towards)
    assert squared.tolist() == [[1.0]]
