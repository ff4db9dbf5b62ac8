"""Draw a world and robot paths to a PNG (matplotlib, imported only here, on the Agg canvas).

``render_world(world, "out.png", trajectories=[Trajectory(poses, collisions)])`` draws the
bounds, obstacles, start poses (with heading arrows), goals (with their tolerance), optional
sensor beams at one pose (each sector out to its reading), and paths with their collisions
marked and the robot's disc at each path's end; title, axes in metres and a legend.  No pyplot: the figure is drawn on its own Agg
canvas, so rendering never changes matplotlib's global backend.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .model import Circle, Polygon, Wall, World
from .simulator import Simulator

OBSTACLE_STYLE = {"facecolor": "0.55", "edgecolor": "0.2", "linewidth": 0.8}
WALL_STYLE = {"color": "0.2", "linewidth": 2.0, "solid_capstyle": "round"}


@dataclass(frozen=True)
class Trajectory:
    """A robot's path: poses (T, 2 or 3: x, y[, θ]) and the steps (indices into the poses)
    at which it collided."""

    poses: ArrayLike
    collisions: Sequence[int] = ()
    label: str = "path"


def _draw_obstacles(axes: Any, world: World) -> None:
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Polygon as PolygonPatch

    solid_label, wall_label = "obstacle", "thin wall"
    for obstacle in world.obstacles:
        if isinstance(obstacle, Circle):
            axes.add_patch(CirclePatch(obstacle.centre, obstacle.radius, label=solid_label,
                                       **OBSTACLE_STYLE))
            solid_label = "_"
        elif isinstance(obstacle, Polygon):
            axes.add_patch(PolygonPatch(obstacle.vertices, closed=True, label=solid_label,
                                        **OBSTACLE_STYLE))
            solid_label = "_"
        elif isinstance(obstacle, Wall):
            xs, ys = zip(*obstacle.points)
            axes.plot(xs, ys, label=wall_label, **WALL_STYLE)
            wall_label = "_"
    (x0, x1), (y0, y1) = world.bounds.x, world.bounds.y
    axes.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="k", linewidth=2.5,
              label="bounds")


def _draw_poses(axes: Any, world: World) -> None:
    from matplotlib.patches import Circle as CirclePatch

    radius = world.robot.radius
    for i, pose in enumerate(world.starts):
        axes.add_patch(CirclePatch((pose.x, pose.y), radius, facecolor="tab:blue", alpha=0.35,
                                   edgecolor="tab:blue", label="start" if i == 0 else "_"))
        axes.annotate("", xy=(pose.x + 2 * radius * math.cos(pose.heading),
                              pose.y + 2 * radius * math.sin(pose.heading)),
                      xytext=(pose.x, pose.y), arrowprops={"arrowstyle": "->",
                                                           "color": "tab:blue"})
        axes.text(pose.x + radius, pose.y + radius, pose.name, color="tab:blue", fontsize=8)
    for i, goal in enumerate(world.goals):
        axes.add_patch(CirclePatch((goal.x, goal.y), goal.tolerance, fill=False,
                                   edgecolor="tab:green", linestyle="--"))
        axes.plot(goal.x, goal.y, marker="*", markersize=14, color="tab:green",
                  linestyle="none", label="goal" if i == 0 else "_")
        axes.text(goal.x + goal.tolerance, goal.y + goal.tolerance, goal.name,
                  color="tab:green", fontsize=8)


def _draw_beams(axes: Any, world: World, pose: ArrayLike) -> None:
    """Each beam's sector from the robot's centre out to R + its reading, at ``pose``."""
    from matplotlib.patches import Wedge

    simulator = Simulator(world)
    x, y, theta = (float(v) for v in np.asarray(pose, float))
    readings = simulator.observe(simulator.initial_state([[x, y, theta]]),
                                 np.random.default_rng(0))["readings"][0]
    half = math.degrees(world.sensors.beam_width) / 2
    for j, (angle, reading) in enumerate(zip(world.sensors.angles, readings)):
        axis = math.degrees(theta + angle)
        axes.add_patch(Wedge((x, y), world.robot.radius + reading, axis - half, axis + half,
                             facecolor="gold", alpha=0.35, edgecolor="darkgoldenrod",
                             linewidth=0.5, label="sensor beams" if j == 0 else "_"))


def _draw_paths(axes: Any, trajectories: Sequence[Trajectory], radius: float) -> None:
    """Each path as a line, the robot's disc at its end, its collisions as red crosses."""
    from matplotlib.patches import Circle as CirclePatch

    marked = False
    for trajectory in trajectories:
        poses = np.asarray(trajectory.poses, float).reshape(-1, np.shape(trajectory.poses)[-1])
        (line,) = axes.plot(poses[:, 0], poses[:, 1], linewidth=1.2, label=trajectory.label)
        axes.add_patch(CirclePatch(tuple(poses[-1, :2]), radius, fill=False,
                                   edgecolor=line.get_color(), linewidth=1.2))
        hits = np.asarray(trajectory.collisions, np.intp)
        if hits.size:
            axes.plot(poses[hits, 0], poses[hits, 1], marker="x", color="red", markersize=8,
                      markeredgewidth=2, linestyle="none", label="_" if marked else "collision")
            marked = True


def render_world(world: World, path: str | Path, *, trajectories: Sequence[Trajectory] = (),
                 beams_at: ArrayLike | None = None, title: str | None = None,
                 dpi: int = 120) -> Path:
    """Draw ``world`` (and ``trajectories``, and the sensor beams at pose ``beams_at``: x, y,
    θ in radians) to the PNG file ``path``; returns the path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.5, 7.5))
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    _draw_obstacles(axes, world)
    if beams_at is not None:
        _draw_beams(axes, world, beams_at)
    _draw_poses(axes, world)
    _draw_paths(axes, trajectories, world.robot.radius)
    (x0, x1), (y0, y1) = world.bounds.x, world.bounds.y
    margin = 0.03 * max(x1 - x0, y1 - y0)
    axes.set_xlim(x0 - margin, x1 + margin)
    axes.set_ylim(y0 - margin, y1 + margin)
    axes.set_aspect("equal")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title(title if title is not None else world.name)
    axes.grid(True, linewidth=0.3, alpha=0.5)
    axes.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    figure.tight_layout()
    output = Path(path)
    figure.savefig(output, dpi=dpi)
    return output
