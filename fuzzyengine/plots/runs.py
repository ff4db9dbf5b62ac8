"""Runs in their worlds: the trajectory documents of ``fuzzyengine run --trajectory`` drawn.

:func:`figure_runs` draws one panel per :class:`RunPanel` (a world and a trajectory document,
as :func:`fuzzyengine.runs.episodes.trajectory_document` returns) with the world's obstacles,
bounds, starts and goals (:mod:`fuzzyengine.plots.world`), the run's goal and tolerance, each
episode's path coloured by the behaviour active at each step, its collisions marked, and one
legend shared by the panels, so that a behaviour has the same colour in every panel (the
paper's Figs. 9b, 12, 16, 17).  ``plot run`` uses it with one panel.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..world import Goal, World
from .style import new_figure, save_figure
from .world import Trajectory, behaviour_colours, draw_goal, draw_paths, draw_world

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["RunPanel", "document_goal", "figure_runs", "run_summary", "run_title",
           "trajectories_of"]


@dataclass(frozen=True)
class RunPanel:
    """One panel: a world, a trajectory document run in it, and the panel's title."""

    world: World
    document: Mapping[str, Any]
    title: str


def trajectories_of(document: Mapping[str, Any]) -> list[Trajectory]:
    """The document's episodes as paths with their collisions and active behaviours."""
    return [Trajectory(e["poses"], e.get("collisions", ()), f"episode {i + 1}",
                       e.get("active", ()))
            for i, e in enumerate(document["episodes"])]


def document_goal(document: Mapping[str, Any]) -> Goal | None:
    """The goal the run drove to, when the document records one."""
    goal = document.get("goal")
    if not isinstance(goal, Mapping) or not {"x", "y", "tolerance"} <= set(goal):
        return None
    return Goal("run goal", float(goal["x"]), float(goal["y"]), float(goal["tolerance"]))


def run_title(document: Mapping[str, Any]) -> str:
    """"Run of controller 'NAME'", and below it "ruleset FILE, seed S" as far as the
    document records them."""
    about = [f"{key} {document[key]}" for key in ("ruleset", "seed")
             if document.get(key) is not None]
    details = f"\n{', '.join(about)}" if about else ""
    return f"Run of controller '{document.get('controller', '?')}'{details}"


def run_summary(document: Mapping[str, Any]) -> str:
    """One line on how the run ended: for one episode its end, steps, path length, collisions;
    for several, how many reached the goal, collided and stalled."""
    results = [e.get("result") for e in document["episodes"]]
    if not all(isinstance(r, Mapping) for r in results):
        return f"{len(results)} episode(s)"
    if len(results) == 1:
        (r,) = results
        end = {"reached": "reached the goal", "stalled": "stalled",
               "max_steps": "stopped at the step limit"}.get(r.get("end"), str(r.get("end")))
        return (f"{end} after {r.get('steps')} steps, {r.get('path_length_m', 0):.1f} m, "
                f"{r.get('collisions')} collisions")
    reached = sum(bool(r.get("reached_goal")) for r in results)
    collided = sum(bool(r.get("collisions")) for r in results)
    stalled = sum(bool(r.get("stalled")) for r in results)
    return (f"{len(results)} episodes: {reached} reached the goal, {collided} collided, "
            f"{stalled} stalled")


def draw_run(axes: Axes, panel: RunPanel, colours: Mapping[str, str], *,
             paths: bool = True) -> None:
    """``panel``'s world, the run's goal (unless it is one of the world's) and, with
    ``paths``, its episodes in ``axes``; the title has the run's summary below it."""
    world = panel.world
    draw_world(axes, world, title=f"{panel.title}\n{run_summary(panel.document)}")
    axes.title.set_fontsize(10)
    goal = document_goal(panel.document)
    if goal is not None and not any(math.dist((goal.x, goal.y), (g.x, g.y)) < 1e-9
                                    for g in world.goals):
        draw_goal(axes, goal, label="run goal")
    if paths:
        draw_paths(axes, trajectories_of(panel.document), world.robot.radius, colours=colours,
                   world=world)


def panel_colours(panels: Sequence[RunPanel]) -> dict[str, str]:
    """One colour per behaviour over all panels, by its place among the behaviours the runs'
    rulesets declare (then any other in order of appearance): the same behaviour has the same
    colour in every figure of its ruleset's runs, whichever controller ran."""
    return behaviour_colours([*(b for p in panels for b in p.document.get(
        "declared_behaviours", ())), *(a for p in panels for e in p.document["episodes"]
                                       for a in e.get("active", ()))])


def shared_legend(figure: Figure, axes: Sequence[Axes]) -> None:
    """One legend below the panels with every distinct entry of theirs (behaviours last), in
    as many columns as fit the figure's width."""
    entries: dict[str, Any] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            entries.setdefault(label, handle)
    labels = sorted(entries, key=lambda label: label.startswith("behaviour "))
    entry_inches = 0.6 + 0.062 * max(len(label) for label in labels)  # 8-point text
    columns = max(1, min(len(labels), int(figure.get_figwidth() / entry_inches)))
    figure.legend([entries[label] for label in labels], labels, loc="outside lower center",
                  ncols=columns, fontsize=8, frameon=False)


def figure_runs(panels: Sequence[RunPanel], *, title: str, columns: int = 2) -> Figure:
    """One panel per entry of ``panels`` (``columns`` per row), a shared legend, ``title``."""
    if not panels:
        raise ValueError("figure_runs needs at least one panel")
    columns = max(1, min(columns, len(panels)))
    rows = math.ceil(len(panels) / columns)
    figure = new_figure(max(6.0, 5.0 * columns), 5.7 * rows + 1.0)
    colours = panel_colours(panels)
    axes = []
    for k, panel in enumerate(panels):
        ax = figure.add_subplot(rows, columns, k + 1)
        draw_run(ax, panel, colours)
        axes.append(ax)
    shared_legend(figure, axes)
    figure.suptitle(title)
    return figure


def render_trajectory(world: World, document: Mapping[str, Any], path: str | Path,
                      title: str | None = None) -> Path:
    """Draw a trajectory document's episodes in ``world`` to ``path`` (.png, .svg or .pdf):
    one panel of :func:`figure_runs`, paths coloured by behaviour."""
    panel = RunPanel(world, document, title if title is not None else world.name)
    return save_figure(figure_runs([panel], title=run_title(document), columns=1), path)
