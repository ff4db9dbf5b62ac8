"""A sample of a world family: one generated world per kind, its starts, goal and shortest paths.

:func:`figure_family` draws each :class:`~fuzzyengine.world.family.GeneratedWorld` in its own
panel (:func:`~fuzzyengine.plots.world.draw_world`) with the shortest collision-free path of
each start (:mod:`fuzzyengine.world.reachability`) dashed, and its length in the title.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..world.family import GeneratedWorld
from .runs import shared_legend
from .style import new_figure
from .world import draw_world

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def figure_family(sample: Sequence[GeneratedWorld], *, title: str, columns: int = 3) -> Figure:
    """One panel per generated world (``columns`` per row), shortest paths dashed."""
    if not sample:
        raise ValueError("figure_family needs at least one world")
    columns = max(1, min(columns, len(sample)))
    rows = math.ceil(len(sample) / columns)
    figure = new_figure(4.6 * columns, 4.9 * rows + 1.0)
    axes = []
    for k, generated in enumerate(sample):
        ax = figure.add_subplot(rows, columns, k + 1)
        lengths = ", ".join(f"{p.length:.1f}" for p in generated.paths)
        draw_world(ax, generated.world, title=f"{generated.kind} {generated.index}\n"
                                              f"shortest paths {lengths} m")
        ax.title.set_fontsize(9)
        for i, path in enumerate(generated.paths):
            ax.plot(path.points[:, 0], path.points[:, 1], linestyle="--", color="tab:red",
                    linewidth=1.1, label="shortest path" if i == 0 else "_")
        axes.append(ax)
    shared_legend(figure, axes)
    figure.suptitle(title)
    return figure
