"""The Gymnasium environment: the env checker, episodes, seeding; the simulator without gym."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest
from test_world_helpers import REPO, WORLDS

gymnasium = pytest.importorskip("gymnasium")
# After the skip: fuzzyengine.world.env itself needs gymnasium.
from gymnasium.utils.env_checker import check_env  # noqa: E402

from fuzzyengine.errors import InputError  # noqa: E402
from fuzzyengine.world.env import WorldEnv  # noqa: E402


@pytest.mark.parametrize("name", ["paper_training", "paper_goal_seeking", "new_environment",
                                  "local_minimum"])
def test_check_env_passes(name):
    env = WorldEnv(WORLDS / f"{name}.yaml", max_steps=30)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # gymnasium advises a normalised [-1, 1] action Box; ours is in m/s and rad on purpose
        warnings.filterwarnings("ignore", message=".*symmetric and normalized space")
        check_env(env, skip_render_check=True)


def test_an_episode_ends_in_a_collision_with_the_default_reward():
    env = WorldEnv(WORLDS / "local_minimum.yaml", max_steps=500)
    observation, info = env.reset(seed=1, options={"start": "S"})
    assert info["start"] == "S" and observation["z"] == pytest.approx(7.0)
    assert env.observation_space.contains(observation)
    total, steps = 0.0, 0
    while True:
        observation, reward, terminated, truncated, info = env.step(np.array([0.35, 0.0]))
        total, steps = total + reward, steps + 1
        if terminated or truncated:
            break
    assert terminated and not truncated and info["collided"] and not info["reached"]
    assert total == -1.0
    assert steps == 50  # 4.3 m to the U's back wall at 0.0875 m per step
    assert env.observation_space.contains(observation)


def test_the_time_limit_truncates():
    env = WorldEnv(WORLDS / "paper_goal_seeking.yaml", max_steps=5)
    env.reset(seed=0, options={"start": "s5"})
    flags = [env.step(np.array([0.0, 0.1]))[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]


def test_reaching_the_goal_terminates():
    env = WorldEnv(WORLDS / "paper_goal_seeking.yaml")
    observation, _ = env.reset(seed=0, options={"start": "s8"})  # goal straight ahead
    for _ in range(100):
        observation, reward, terminated, _, info = env.step(np.array([0.35, 0.0]))
        if terminated:
            break
    assert info["reached"] and reward == 0.0 and observation["z"] <= 0.2


def test_reset_is_reproducible_and_defaults_to_a_declared_seed():
    env = WorldEnv(WORLDS / "paper_goal_seeking.yaml")
    starts = [env.reset(seed=7)[1]["start"] for _ in range(1)] + [
        env.reset()[1]["start"] for _ in range(5)]
    again = WorldEnv(WORLDS / "paper_goal_seeking.yaml")
    assert starts == [again.reset(seed=7)[1]["start"]] + [again.reset()[1]["start"]
                                                          for _ in range(5)]
    fresh = [WorldEnv(WORLDS / "paper_goal_seeking.yaml").reset()[1]["start"] for _ in range(2)]
    assert fresh[0] == fresh[1]  # no seed at all: the declared default (0), not the clock


def test_env_arguments_are_checked():
    with pytest.raises(InputError, match="no goal 'H'"):
        WorldEnv(WORLDS / "local_minimum.yaml", goal="H")
    with pytest.raises(InputError, match="declares no start pose"):
        WorldEnv(WORLDS / "robots" / "paper_robot.yaml")
    with pytest.raises(InputError, match="reset"):
        WorldEnv(WORLDS / "local_minimum.yaml").step(np.zeros(2))


def test_the_simulator_does_not_need_gymnasium():
    code = ("import sys; sys.modules['gymnasium'] = None\n"
            "from fuzzyengine.world import Simulator, load_world\n"
            "s = Simulator(load_world('worlds/local_minimum.yaml'))\n"
            "print(s.step(s.start_state('S'), [[0.3, 0.0]]).state.x[0])\n"
            "import fuzzyengine.world.env\n")
    done = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True,
                          text=True, check=False)
    assert done.stdout.strip() == "1.575"
    assert "fuzzyengine.world.env needs gymnasium" in done.stderr
