"""Rendering worlds and paths to PNG."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from test_world_helpers import WORLDS

pytest.importorskip("matplotlib")

from fuzzyengine.plots.world import Trajectory, render_world
from fuzzyengine.world import Simulator, load_world

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_a_world_with_a_path_collisions_and_beams_renders_to_png(tmp_path):
    world = load_world(WORLDS / "local_minimum.yaml")
    simulator = Simulator(world)
    state = simulator.start_state("S", goal="G")
    poses, hits = [state.poses()[0]], []
    for t in range(60):
        result = simulator.step(state, np.array([[0.35, 0.0]]))
        state = result.state
        poses.append(state.poses()[0])
        if result.collided[0]:
            hits.append(t + 1)
    out = render_world(world, tmp_path / "trap.png", beams_at=(1.5, 5.0, 0.0),
                       trajectories=[Trajectory(np.array(poses), hits, "straight at the goal")],
                       title="local minimum")
    data = out.read_bytes()
    assert data.startswith(PNG_MAGIC) and len(data) > 20_000
    assert hits  # a collision was marked
    assert "matplotlib.pyplot" not in sys.modules  # no global backend switch


@pytest.mark.parametrize("name", ["paper_training", "new_environment"])
def test_shipped_worlds_render(tmp_path, name):
    world = load_world(WORLDS / f"{name}.yaml")
    start = world.starts[0]
    out = render_world(world, tmp_path / f"{name}.png",
                       beams_at=(start.x, start.y, start.heading),
                       trajectories=[Trajectory([(start.x, start.y), (start.x + math.cos(
                           start.heading), start.y + math.sin(start.heading))])])
    assert out.read_bytes().startswith(PNG_MAGIC)


def test_behaviour_colours_are_stable_and_apart_from_start_goal_and_collision():
    from fuzzyengine.plots.world import behaviour_colours

    colours = behaviour_colours(["avoid", "seek", "avoid", "force"])
    assert list(colours) == ["avoid", "seek", "force"]
    assert len(set(colours.values())) == 3
    assert not set(colours.values()) & {"tab:blue", "tab:green", "red", "tab:red"}
    assert behaviour_colours(["seek", "avoid"])["seek"] == colours["avoid"], \
        "colours follow first appearance"
