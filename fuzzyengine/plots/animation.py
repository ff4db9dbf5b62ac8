"""An animated GIF of a run: the robots drive their paths through the world, step by step.

:func:`save_run_gif` draws the panel of :func:`fuzzyengine.plots.runs.figure_runs` once (the
world, goals, legend) and animates on it each episode's path so far, coloured by the active
behaviour, the robot's disc and the collisions so far, with matplotlib's animation and its
Pillow writer (Pillow ships with matplotlib: no extra dependency).  Every ``stride``-th step
is a frame, the stride chosen so that a run has at most ``max_frames`` frames: the file stays
small (a few MB at the defaults) however long the run.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .runs import RunPanel, draw_run, panel_colours, run_title, shared_legend, trajectories_of
from .style import new_figure
from .world import path_segments

__all__ = ["frame_steps", "save_run_gif"]


def frame_steps(steps: int, max_frames: int) -> list[int]:
    """The step shown in each frame: 0, every ``stride``-th step, and always the last."""
    stride = max(1, math.ceil(steps / max(max_frames - 1, 1)))
    return sorted({*range(0, steps, stride), steps})


class _Robot:
    """One episode's animated artists: the path so far, the robot's disc, collisions so far."""

    def __init__(self, axes: Any, episode: Any, colours: dict[str, str], radius: float) -> None:
        from matplotlib.collections import LineCollection
        from matplotlib.patches import Circle

        self.poses = np.asarray(episode.poses, float)
        self.hits = np.asarray(episode.collisions, np.intp)
        self.colours = [colours[a] for a in episode.active] or ["C0"] * (len(self.poses) - 1)
        self.segments = path_segments(self.poses)
        self.path = axes.add_collection(LineCollection([], linewidths=1.6))
        self.disc = axes.add_patch(Circle(tuple(self.poses[0, :2]), radius, facecolor="0.9",
                                          edgecolor="k", linewidth=1.2, zorder=5))
        (self.crosses,) = axes.plot([], [], marker="x", color="red", markersize=8,
                                    markeredgewidth=2, linestyle="none", zorder=6)

    def show(self, step: int) -> list[Any]:
        shown = min(step, len(self.segments))
        self.path.set_segments(self.segments[:shown])
        self.path.set_colors(self.colours[:shown])
        self.disc.set_center(tuple(self.poses[shown, :2]))
        hits = self.hits[self.hits <= shown]
        self.crosses.set_data(self.poses[hits, 0], self.poses[hits, 1])
        return [self.path, self.disc, self.crosses]


def save_run_gif(panel: RunPanel, path: str | Path, *, max_frames: int = 120, fps: int = 12,
                 dpi: int = 80) -> Path:
    """Write the animation of ``panel``'s run to the GIF ``path``; returns the path."""
    figure = new_figure(6.4, 7.2)  # first: PlottingUnavailableError without matplotlib
    from matplotlib.animation import FuncAnimation, PillowWriter

    axes = figure.add_subplot()
    colours = panel_colours([panel])
    draw_run(axes, panel, colours, paths=False)
    trajectories = trajectories_of(panel.document)
    robots = [_Robot(axes, t, colours, panel.world.robot.radius) for t in trajectories]
    shown = {a for t in trajectories for a in t.active}
    draw_run_legend_proxies(axes, {n: c for n, c in colours.items() if n in shown})
    shared_legend(figure, [axes])
    clock = axes.text(0.02, 0.98, "", transform=axes.transAxes, va="top", fontsize=9,
                      bbox={"facecolor": "white", "alpha": 0.8, "linewidth": 0})
    steps = max(len(r.segments) for r in robots)
    figure.suptitle(run_title(panel.document), fontsize=10)
    figure.canvas.draw()
    figure.set_layout_engine("none")  # laid out once; frames only move artists

    def update(step: int) -> list[Any]:
        clock.set_text(f"step {step} of {steps}")
        return [clock, *(a for r in robots for a in r.show(step))]

    animation = FuncAnimation(figure, update, frames=frame_steps(steps, max_frames), blit=False)
    output = Path(path)
    animation.save(output, writer=PillowWriter(fps=fps), dpi=dpi)
    return output


def draw_run_legend_proxies(axes: Any, colours: dict[str, str]) -> None:
    """Legend entries for what the animation draws: each behaviour, the robot, a collision."""
    from matplotlib.lines import Line2D

    for name, colour in colours.items():
        axes.add_line(Line2D([], [], color=colour, linewidth=1.6, label=f"behaviour {name}"))
    axes.add_line(Line2D([], [], marker="o", color="k", markerfacecolor="0.9", linestyle="none",
                         label="robot"))
    axes.add_line(Line2D([], [], marker="x", color="red", markeredgewidth=2, linestyle="none",
                         label="collision"))
