"""Draw a world and robot paths (matplotlib, imported only here, on an Agg canvas).

:func:`draw_world` draws into a given Axes the bounds, obstacles, start poses (with heading
arrows), goals (with their tolerance) and optional sensor beams at one pose (each sector out to
its reading), in metres; :func:`draw_paths` adds paths, each a plain line or coloured by the
behaviour active at each step (:func:`behaviour_colours`), with the run's start, the robot's
disc at the end and its collisions marked.  The figures of :mod:`fuzzyengine.plots.runs` and
:func:`render_world` (one world to a PNG: ``render_world(world, "out.png",
trajectories=[Trajectory(poses, collisions)])``) are built from these.  No pyplot: figures are
drawn on their own Agg canvas, so rendering never changes matplotlib's global backend.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..atomic import write_atomic
from ..world.model import Circle, Goal, Polygon, Wall, World
from ..world.simulator import Simulator

if TYPE_CHECKING:
    from matplotlib.figure import Figure

OBSTACLE_STYLE = {"facecolor": "0.55", "edgecolor": "0.2", "linewidth": 0.8}
WALL_STYLE = {"color": "0.2", "linewidth": 2.0, "solid_capstyle": "round"}
BEHAVIOUR_PALETTE = ("tab:orange", "tab:purple", "tab:cyan", "tab:brown", "tab:pink",
                     "tab:olive", "tab:gray", "gold")
"""Colours of behaviours along a path, in order of first appearance; none of them is the
blue of start poses, the green of goals or the red of collisions."""


@dataclass(frozen=True)
class Trajectory:
    """A robot's path: poses (T + 1, 2 or 3: x, y[, θ]), the pose indices at which it
    collided, a legend label, and optionally the behaviour active at each of its T steps (the
    path is then coloured by behaviour instead of drawn in one colour)."""

    poses: ArrayLike
    collisions: Sequence[int] = ()
    label: str = "path"
    active: Sequence[str] = ()


def behaviour_colours(names: Iterable[str]) -> dict[str, str]:
    """One colour per distinct behaviour name, in order of first appearance (the palette
    repeats after :data:`BEHAVIOUR_PALETTE` is used up)."""
    distinct = list(dict.fromkeys(names))
    return {name: BEHAVIOUR_PALETTE[i % len(BEHAVIOUR_PALETTE)] for i, name in enumerate(distinct)}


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
            xs, ys = zip(*obstacle.points, strict=True)
            axes.plot(xs, ys, label=wall_label, **WALL_STYLE)
            wall_label = "_"
    (x0, x1), (y0, y1) = world.bounds.x, world.bounds.y
    axes.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="k", linewidth=2.5,
              label="bounds")


def draw_goal(axes: Any, goal: Goal, *, label: str = "goal") -> None:
    """A goal: a star at its point, its tolerance as a dashed circle, its name beside it."""
    from matplotlib.patches import Circle as CirclePatch

    axes.add_patch(CirclePatch((goal.x, goal.y), goal.tolerance, fill=False,
                               edgecolor="tab:green", linestyle="--"))
    axes.plot(goal.x, goal.y, marker="*", markersize=14, color="tab:green", linestyle="none",
              label=label)
    axes.text(goal.x + goal.tolerance, goal.y + goal.tolerance, goal.name, color="tab:green",
              fontsize=8)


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
        draw_goal(axes, goal, label="goal" if i == 0 else "_")


def _draw_beams(axes: Any, world: World, pose: ArrayLike) -> None:
    """Each beam's sector from the robot's centre out to R + its reading, at ``pose``."""
    from matplotlib.patches import Wedge

    simulator = Simulator(world)
    x, y, theta = (float(v) for v in np.asarray(pose, float))
    readings = simulator.observe(simulator.initial_state([[x, y, theta]]),
                                 np.random.default_rng(0))["readings"][0]
    half = math.degrees(world.sensors.beam_width) / 2
    for j, (angle, reading) in enumerate(zip(world.sensors.angles, readings, strict=True)):
        axis = math.degrees(theta + angle)
        axes.add_patch(Wedge((x, y), world.robot.radius + reading, axis - half, axis + half,
                             facecolor="gold", alpha=0.35, edgecolor="darkgoldenrod",
                             linewidth=0.5, label="sensor beams" if j == 0 else "_"))


def draw_world(axes: Any, world: World, *, beams_at: ArrayLike | None = None,
               title: str | None = None) -> None:
    """``world`` in ``axes``: obstacles, bounds, starts, goals (and the sensor beams at pose
    ``beams_at``: x, y, θ in radians), equal axes in metres with a small margin, a grid and
    ``title`` (default: the world's name)."""
    _draw_obstacles(axes, world)
    if beams_at is not None:
        _draw_beams(axes, world, beams_at)
    _draw_poses(axes, world)
    (x0, x1), (y0, y1) = world.bounds.x, world.bounds.y
    margin = 0.03 * max(x1 - x0, y1 - y0)
    axes.set_xlim(x0 - margin, x1 + margin)
    axes.set_ylim(y0 - margin, y1 + margin)
    axes.set_aspect("equal")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title(title if title is not None else world.name)
    axes.grid(True, linewidth=0.3, alpha=0.5)


def path_segments(poses: NDArray[np.float64]) -> NDArray[np.float64]:
    """The T steps of a path of T + 1 poses as line segments (T, 2, 2)."""
    points = poses[:, :2]
    return np.stack([points[:-1], points[1:]], axis=1)


def _poses(trajectory: Trajectory) -> NDArray[np.float64]:
    poses = np.asarray(trajectory.poses, float)
    return poses.reshape(-1, poses.shape[-1])


def _draw_path(axes: Any, trajectory: Trajectory, colours: Mapping[str, str]) -> Any:
    """The path's line (one colour, or one segment per step in its behaviour's colour); the
    colour of its end marks."""
    from matplotlib.collections import LineCollection

    poses = _poses(trajectory)
    if not trajectory.active:
        (line,) = axes.plot(poses[:, 0], poses[:, 1], linewidth=1.2, label=trajectory.label)
        return line.get_color()
    axes.add_collection(LineCollection(list(path_segments(poses)), linewidths=1.6,
                                       colors=[colours[a] for a in trajectory.active]))
    return "k"


def draw_paths(axes: Any, trajectories: Sequence[Trajectory], radius: float, *,
               colours: Mapping[str, str] | None = None, world: World | None = None) -> None:
    """Each path (coloured by behaviour where it has ``active``, from ``colours`` or
    :func:`behaviour_colours`), a hollow dot at its first pose unless that is one of
    ``world``'s start poses, the robot's disc at its end and its collisions as red crosses;
    every behaviour drawn gets a legend entry."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle as CirclePatch

    used = dict(colours or behaviour_colours(a for t in trajectories for a in t.active))
    starts = [(p.x, p.y) for p in world.starts] if world is not None else []
    marks = {"collision": False, "run start": False}
    for trajectory in trajectories:
        poses = _poses(trajectory)
        colour = _draw_path(axes, trajectory, used)
        axes.add_patch(CirclePatch(tuple(poses[-1, :2]), radius, fill=False, edgecolor=colour,
                                   linewidth=1.2))
        if not any(math.dist(poses[0, :2], s) < 1e-6 for s in starts):
            axes.plot(poses[0, 0], poses[0, 1], marker="o", markersize=6, color="k",
                      markerfacecolor="white", linestyle="none",
                      label="_" if marks["run start"] else "run start")
            marks["run start"] = True
        hits = np.asarray(trajectory.collisions, np.intp)
        if hits.size:
            axes.plot(poses[hits, 0], poses[hits, 1], marker="x", color="red", markersize=8,
                      markeredgewidth=2, linestyle="none",
                      label="_" if marks["collision"] else "collision")
            marks["collision"] = True
    if trajectories:
        axes.add_line(Line2D([], [], marker="o", markersize=9, color="k", fillstyle="none",
                             linestyle="none", label="robot at the end"))
    shown = {a for t in trajectories for a in t.active}
    for name, colour in used.items():
        if name in shown:
            axes.add_line(Line2D([], [], color=colour, linewidth=1.6, label=f"behaviour {name}"))


def figure_world(world: World, *, trajectories: Sequence[Trajectory] = (),
                 beams_at: ArrayLike | None = None, title: str | None = None) -> Figure:
    """A figure of ``world`` (and ``trajectories``, and the sensor beams at pose ``beams_at``:
    x, y, θ in radians), its legend beside it."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.5, 7.5))
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    draw_world(axes, world, beams_at=beams_at, title=title)
    draw_paths(axes, trajectories, world.robot.radius, world=world)
    axes.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    figure.tight_layout()
    return figure


def render_world(world: World, path: str | Path, *, trajectories: Sequence[Trajectory] = (),
                 beams_at: ArrayLike | None = None, title: str | None = None,
                 dpi: int = 120) -> Path:
    """:func:`figure_world` written to the PNG file ``path``; returns the path."""
    output = Path(path)
    figure = figure_world(world, trajectories=trajectories, beams_at=beams_at, title=title)
    write_atomic(output, lambda handle: figure.savefig(handle, dpi=dpi, format="png"))
    return output
