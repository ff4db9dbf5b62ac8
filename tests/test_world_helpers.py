"""Helpers shared by the world tests (no tests here): small worlds written as YAML text."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np

from fuzzyengine.world import World, load_world
from fuzzyengine.world.geometry import obstacle_clearances

REPO = Path(__file__).resolve().parent.parent
WORLDS = REPO / "worlds"

ROBOT = ("robot: {radius: 0.2, top_speed: %(speed)s, max_turn_degrees: 90, time_step: %(dt)s, "
         "kinematics: %(kinematics)s}")


def make_world(folder: Path, obstacles: str = "[]", *, sensors: str | None = None,
               speed: float = 0.35, dt: float = 0.25, kinematics: str = "turn_then_move",
               extra: str = "", bounds: str = "{x: [0, 5], y: [0, 5]}") -> World:
    """A world in ``folder`` from YAML snippets: by default one 10-degree beam straight ahead,
    δ in [0.01, 3.0], and two groups."""
    sensors = sensors or ("{count: 1, angles_degrees: [0], beam_width_degrees: 10, "
                          "min_range: 0.01, max_range: 3.0}")
    text = textwrap.dedent(f"""\
        kind: world
        name: test
        bounds: {bounds}
        {ROBOT % {"speed": speed, "dt": dt, "kinematics": kinematics}}
        sensors: {sensors}
        obstacles: {obstacles}
        """) + textwrap.dedent(extra)
    path = folder / "world.yaml"
    path.write_text(text, encoding="utf-8")
    return load_world(path)


def random_poses(world: World, count: int, rng: np.random.Generator,
                 margin: float = 0.05) -> np.ndarray:
    """``count`` poses (x, y, heading) whose robot disc clears every obstacle and the bounds by
    ``margin``."""
    (x0, x1), (y0, y1) = world.bounds.x, world.bounds.y
    poses: list[tuple[float, float, float]] = []
    while len(poses) < count:
        x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        if obstacle_clearances(world, np.array([[x, y]])).min() > world.robot.radius + margin:
            poses.append((x, y, rng.uniform(-math.pi, math.pi)))
    return np.array(poses)
