"""The simulator: kinematics, collisions between steps, batching, seeding, observations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_world_helpers import WORLDS, make_world, random_poses

from fuzzyengine.errors import InputError
from fuzzyengine.world import Simulator, load_world, wrap_angle
from fuzzyengine.world.geometry import obstacle_clearances

R = 0.2
THIN_WALL = "[{shape: wall, points: [[3, 0.5], [3, 4.5]]}]"


def one_step(world, pose, action):
    simulator = Simulator(world)
    return simulator.step(simulator.initial_state([pose]), np.array([action], float))


def test_turn_then_move_turns_first(tmp_path):
    world = make_world(tmp_path)
    result = one_step(world, (1.0, 1.0, 0.0), (0.3, 0.5))
    assert (result.state.x[0], result.state.y[0], result.state.theta[0]) == pytest.approx(
        (1.0 + 0.3 * 0.25 * math.cos(0.5), 1.0 + 0.3 * 0.25 * math.sin(0.5), 0.5))
    assert not result.collided[0] and not result.clipped[0]


def test_unicycle_ends_on_the_arc(tmp_path):
    world = make_world(tmp_path, kinematics="unicycle")
    v, turn, dt = 0.3, 0.5, 0.25
    result = one_step(world, (1.0, 1.0, 0.2), (v, turn))
    rate = turn / dt
    assert (result.state.x[0], result.state.y[0]) == pytest.approx(
        (1.0 + v / rate * (math.sin(0.2 + turn) - math.sin(0.2)),
         1.0 - v / rate * (math.cos(0.2 + turn) - math.cos(0.2))))


def test_actions_are_clipped_to_the_robot_limits_and_reported(tmp_path):
    world = make_world(tmp_path)
    result = one_step(world, (1.0, 1.0, 0.0), (1.0, 3.0))
    assert result.clipped[0]
    assert result.state.theta[0] == pytest.approx(math.pi / 2)
    assert result.state.y[0] == pytest.approx(1.0 + 0.35 * 0.25)
    assert one_step(world, (1.0, 1.0, 0.0), (-0.2, 0.0)).state.x[0] == 1.0  # no reversing


@pytest.mark.parametrize("speed", [0.35, 20.0])
def test_a_fast_robot_is_stopped_at_a_thin_wall(tmp_path, speed):
    # at 20 m/s one step is 5 m: the end pose lies far beyond the wall
    world = make_world(tmp_path, THIN_WALL, speed=speed)
    simulator = Simulator(world)
    state = simulator.initial_state([[1.0, 2.5, 0.0]])
    for _ in range(40):
        result = simulator.step(state, np.array([[speed, 0.0]]))
        state = result.state
        assert state.x[0] <= 3.0 - R
        if result.collided[0]:
            break
    assert result.collided[0] and result.info["collided"][0]
    assert state.x[0] == pytest.approx(3.0 - R, abs=1e-8)
    assert result.info["clearance"][0] == pytest.approx(0.0, abs=1e-8)
    again = simulator.step(state, np.array([[speed, 0.0]]))  # pushing on: stays put
    assert again.collided[0] and again.state.x[0] == pytest.approx(state.x[0], abs=1e-12)
    away = simulator.step(state, np.array([[0.3, math.pi / 2]]))  # moving along it is free
    assert not away.collided[0]


def test_a_grazing_move_stops_at_the_wall_end(tmp_path):
    # moving north, the disc's edge passes 0.1 m left of the wall's end: it touches the end
    world = make_world(tmp_path, "[{shape: wall, points: [[2.1, 3], [4, 3]]}]", speed=20.0)
    result = one_step(world, (2.0, 1.0, math.pi / 2), (8.0, 0.0))
    assert result.collided[0]
    touch = 3.0 - math.sqrt(R ** 2 - 0.1 ** 2)
    assert result.state.y[0] == pytest.approx(touch, abs=1e-8)


def test_a_robot_driving_into_a_circle_stops_at_first_contact(tmp_path):
    world = make_world(tmp_path, "[{shape: circle, centre: [3, 2.5], radius: 0.5}]", speed=20.0)
    result = one_step(world, (1.0, 2.5, 0.0), (8.0, 0.0))
    assert result.collided[0]
    assert result.state.x[0] == pytest.approx(3.0 - 0.5 - R, abs=1e-8)


def test_no_step_of_a_random_walk_ever_overlaps_an_obstacle():
    world = load_world(WORLDS / "paper_training.yaml")
    simulator = Simulator(world)
    rng = np.random.default_rng(5)
    state = simulator.initial_state(random_poses(world, 64, rng))
    collisions = 0
    for _ in range(60):
        action = np.stack([np.full(64, 0.35), rng.uniform(-0.4, 0.4, 64)], axis=1)
        result = simulator.step(state, action)
        state = result.state
        collisions += int(result.collided.sum())
        gap = obstacle_clearances(world, np.stack([state.x, state.y], 1)).min(axis=1) - R
        assert gap.min() >= -1e-9
        assert result.clearance == pytest.approx(np.minimum(gap, 1.6), abs=1e-9)
    assert collisions > 0  # the walk does hit things


def test_a_batch_steps_exactly_like_single_robots_in_several_worlds():
    worlds = [load_world(WORLDS / f"{name}.yaml")
              for name in ("paper_training", "new_environment", "local_minimum")]
    batch = Simulator(worlds)
    singles = [Simulator(world) for world in worlds]
    rng = np.random.default_rng(11)
    index = np.repeat([0, 1, 2], 4)
    poses = np.concatenate([random_poses(world, 4, rng) for world in worlds])
    goal = np.tile([8.5, 5.0], (12, 1))
    state = batch.initial_state(poses, world=index, goals=goal, tolerance=0.2)
    alone = [singles[w].initial_state(poses[i:i + 1], goals=goal[i], tolerance=0.2)
             for i, w in enumerate(index)]
    for _ in range(25):
        action = np.stack([rng.uniform(0, 0.35, 12), rng.uniform(-1.2, 1.2, 12)], axis=1)
        result = batch.step(state, action)
        state = result.state
        for i, w in enumerate(index):
            single = singles[w].step(alone[i], action[i:i + 1])
            alone[i] = single.state
            assert single.state.poses()[0].tolist() == state.poses()[i].tolist()
            for name, value in single.observation.items():
                assert value[0].tolist() == result.observation[name][i].tolist(), name
            assert single.collided[0] == result.collided[i]


NOISY = ("{count: 3, spacing_degrees: 20, beam_width_degrees: 10, min_range: 0.01, "
         "max_range: 3.0, noise: {model: gaussian, sigma: 0.05, seed: 9}}")


def test_noise_is_reproducible_from_the_seed(tmp_path):
    world = make_world(tmp_path, THIN_WALL, sensors=NOISY)
    simulator = Simulator(world)
    state = simulator.initial_state([[1.0, 2.5, 0.0]] * 200)

    def run(seed):
        rng = np.random.default_rng(seed)
        return np.array([simulator.step(state, np.tile([[0.2, 0.0]], (200, 1)), rng)
                         .observation["readings"] for _ in range(3)])

    first, again, other = run(4), run(4), run(5)
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)
    exact = 3.0 - (1.0 + 0.2 * 0.25) - R  # the middle beam sees the wall straight ahead
    assert first[:, :, 1].mean() == pytest.approx(exact, abs=0.01)
    assert first[:, :, 1].std() == pytest.approx(0.05, rel=0.1)


def test_the_default_generator_comes_from_the_declared_seed(tmp_path):
    simulator = Simulator(make_world(tmp_path, sensors=NOISY))
    assert simulator.default_seed == 9
    assert simulator.rng().random() == np.random.default_rng(9).random()
    assert simulator.rng(3).random() == np.random.default_rng(3).random()


def test_noise_without_a_generator_is_an_error(tmp_path):
    simulator = Simulator(make_world(tmp_path, sensors=NOISY))
    with pytest.raises(InputError, match="declare noise"):
        simulator.observe(simulator.initial_state([[1.0, 2.5, 0.0]]))


def test_goal_distance_and_signed_heading_error(tmp_path):
    simulator = Simulator(make_world(tmp_path))
    poses = [[1.0, 1.0, 0.0], [1.0, 1.0, math.pi / 2], [4.0, 1.0, 0.0], [1.0, 4.0, -math.pi / 2]]
    state = simulator.initial_state(poses, goals=(1.0, 4.0), tolerance=0.2)
    observation = simulator.observe(state)
    assert observation["z"] == pytest.approx([3.0, 3.0, math.hypot(3, 3), 0.0])
    # goal to the left: +90 deg; straight ahead: 0; behind: +180 (never -180)
    assert observation["psi"][:3] == pytest.approx([math.pi / 2, 0.0, 3 * math.pi / 4])
    assert wrap_angle(np.array([-math.pi, math.pi, 3 * math.pi]))[0] == math.pi
    step = simulator.step(state, np.zeros((4, 2)))
    assert step.reached.tolist() == [False, False, False, True]


def test_start_poses_that_do_not_fit_are_refused(tmp_path):
    simulator = Simulator(make_world(tmp_path, THIN_WALL))
    with pytest.raises(InputError, match="robots 1, 2: the robot's disc"):
        simulator.initial_state([[1.0, 1.0, 0.0], [2.9, 2.5, 0.0], [0.1, 1.0, 0.0]])
    with pytest.raises(InputError, match="finite"):
        simulator.step(simulator.initial_state([[1.0, 1.0, 0.0]]), [[np.nan, 0.0]])
    with pytest.raises(InputError, match=r"\(N, 3\) array"):
        simulator.initial_state([[1.0, 1.0], [2.0, 2.0], [1.0, 2.0]])
    with pytest.raises(InputError, match="goals must broadcast"):
        simulator.initial_state([[1.0, 1.0, 0.0]] * 2, goals=[[1, 2], [3, 4], [5, 6]],
                                tolerance=0.1)


def test_worlds_with_different_robots_cannot_be_batched(tmp_path):
    fast = make_world(tmp_path, speed=1.0)
    with pytest.raises(ValueError, match="must share them"):
        Simulator([load_world(WORLDS / "local_minimum.yaml"), fast])


def test_named_starts_and_goals():
    world = load_world(WORLDS / "paper_goal_seeking.yaml")
    simulator = Simulator(world)
    state = simulator.start_state(["s1", "s2"], goal="G")
    assert state.poses().ravel() == pytest.approx([0.8, 7.2, math.pi, 4.0, 4.0, 3 * math.pi / 4])
    assert simulator.observe(state)["z"] == pytest.approx([math.hypot(6.4, 6.4),
                                                           math.hypot(3.2, 3.2)])
    with pytest.raises(InputError, match="no start pose 'nowhere'"):
        simulator.start_state("nowhere")


def test_every_observation_and_action_has_its_long_form_and_psi_is_signed_as_documented(
        tmp_path):
    from fuzzyengine.world.model import OBSERVATION_NAMES, SIGNAL_MEANINGS
    from fuzzyengine.world.sim_state import ACTIONS

    world = make_world(tmp_path)
    simulator = Simulator(world)
    # Facing east at (1, 1), the goal 3 m north-east of it: z = sqrt(2) * 2, psi = +45 degrees
    # (the goal is to the left); mirrored to the south-east, psi = -45 degrees.
    state = simulator.initial_state([(1.0, 1.0, 0.0), (1.0, 3.0, 0.0)],
                                    goals=[(3.0, 3.0), (3.0, 1.0)], tolerance=0.1)
    observed = simulator.observe(state)
    assert set(OBSERVATION_NAMES) <= set(observed)
    assert set(SIGNAL_MEANINGS) == {*OBSERVATION_NAMES, *ACTIONS}
    assert SIGNAL_MEANINGS["z"].startswith("goal distance")
    assert SIGNAL_MEANINGS["psi"].startswith("goal bearing")
    assert "positive: the goal is to the left" in SIGNAL_MEANINGS["psi"]
    assert SIGNAL_MEANINGS["v"].startswith("speed") and SIGNAL_MEANINGS["dtheta"].startswith("turn")
    assert observed["z"] == pytest.approx([2 * math.sqrt(2)] * 2)
    assert observed["psi"] == pytest.approx([math.pi / 4, -math.pi / 4])
