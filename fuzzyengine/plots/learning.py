"""What learning did: learning curves, steps per trial, learned control surfaces.

Plain data in, a :class:`matplotlib.figure.Figure` out (the reproduction and ``plot learning``
call these):

- :func:`figure_curves`: failures per 1,000 steps against learning steps, the mean over seeds
  and the min-max band, one line per label (the paper's Fig. 9);
- :func:`figure_trials`: steps per trial (to the goal: one line and band per start, Fig. 14);
- :func:`figure_surface_grid`: heat maps of a behaviour's outputs over pairs of inputs, one
  panel per :class:`SurfacePanel` (Figs. 10, 11, 15), from
  :func:`~fuzzyengine.plots.surface.surface_values`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..compiler.behaviour import compile_behaviour
from ..errors import InputError
from ..model.declarations import Behaviour
from .style import new_figure
from .surface import draw_surface_panel, output_variables, surface_values

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["SurfacePanel", "figure_curves", "figure_surface_grid", "figure_trials"]

RATE_STEPS = 1000
"""Curves show failures per this many steps."""


@dataclass(frozen=True)
class SurfacePanel:
    """One heat map: ``output`` over (``x``, ``y``), every other input held at ``fixed``."""

    output: str
    x: str
    y: str
    fixed: Mapping[str, float]
    title: str


def _series(label: str, values: ArrayLike) -> NDArray[np.float64]:
    """``values`` as (seeds, points): a 1-D array is one seed; InputError if empty."""
    array = np.atleast_2d(np.asarray(values, dtype=float))
    if array.ndim != 2 or not array.size:
        raise InputError(f"'{label}' must be a non-empty 2-D array (seeds x points); found "
                         f"shape {np.shape(values)}")
    return array


Entry = tuple[tuple[Any, Any], str, int]
"""A legend entry: (band, line) handles drawn as one, its label and its number of seeds."""


def _mean_and_band(ax: Axes, x: NDArray[Any], series: NDArray[np.float64], label: str,
                   colour: Any) -> Entry:
    """The mean over the rows (seeds) of ``series`` as a line with markers and their min-max
    as a band behind it (a bar at a single point); its legend entry."""
    from matplotlib.patches import Patch

    low, high = series.min(axis=0), series.max(axis=0)
    if len(x) == 1:  # a band needs two points: the spread of one point as a bar
        ax.vlines(x, low, high, color=colour, alpha=0.35, linewidth=6)
    else:
        ax.fill_between(x, low, high, color=colour, alpha=0.2, linewidth=0)
    (line,) = ax.plot(x, series.mean(axis=0), color=colour, marker="o", markersize=3,
                      linewidth=1.5)
    return (Patch(color=colour, alpha=0.2), line), label, len(series)


def _legend(ax: Axes, entries: Sequence[Entry], prefix: str = "", *,
            outside: bool = False) -> None:
    """One entry per line and band; the title says what they show (and the number of seeds,
    unless it differs between entries, which then name theirs)."""
    from matplotlib.legend_handler import HandlerTuple

    seeds = {n for _, _, n in entries}
    labels = [label if len(seeds) == 1 else f"{label} ({n} seed{'s' * (n > 1)})"
              for _, label, n in entries]
    counted = f"mean of {next(iter(seeds))} seed{'s' * (max(seeds) > 1)}" \
        if len(seeds) == 1 else "mean over seeds"
    title = f"{prefix}{counted}" + (", band: min-max" if max(seeds) > 1 else "")
    place = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0)} if outside else {"loc": "best"}
    ax.legend([h for h, _, _ in entries], labels, handler_map={tuple: HandlerTuple(ndivide=1)},
              fontsize=8, title=title, title_fontsize=8, **place)


def figure_curves(curves: Mapping[str, ArrayLike], *, window: int, title: str,
                  ylabel: str = "failures per 1,000 steps",
                  xlabel: str = "learning steps") -> Figure:
    """Learning curves: ``curves[label]`` holds failure counts (seeds x windows) per window
    of ``window`` steps, drawn as failures per 1,000 steps at each window's last step."""
    if isinstance(window, bool) or not isinstance(window, int) or window < 1:
        raise InputError(f"window must be a whole number of steps >= 1; found {window!r}")
    if not curves:
        raise InputError("figure_curves needs at least one curve")
    figure = new_figure(7.5, 4.6)
    ax = figure.add_subplot()
    entries = []
    for k, (label, values) in enumerate(curves.items()):
        rates = _series(label, values) * (RATE_STEPS / window)
        ends = window * np.arange(1, rates.shape[1] + 1)
        entries.append(_mean_and_band(ax, ends, rates, label, f"C{k % 10}"))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, 1.06 * ax.get_ylim()[1])
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    _legend(ax, entries, f"{window}-step windows; ")
    figure.suptitle(title)
    return figure


def figure_trials(steps: Mapping[str, ArrayLike], *, title: str) -> Figure:
    """Steps per trial: ``steps[start]`` (seeds x trials), one mean line and min-max band per
    start (to the goal), or for ``steps[""]`` (trials without a start) until each trial ended,
    trials numbered from 1."""
    from matplotlib.ticker import MaxNLocator

    if not steps:
        raise InputError("figure_trials needs the trials of at least one start")
    figure = new_figure(8.5, 4.8)
    ax = figure.add_subplot()
    entries = []
    for k, (start, values) in enumerate(steps.items()):
        series = _series(start, values)
        entries.append(_mean_and_band(ax, np.arange(1, series.shape[1] + 1), series,
                                      f"start {start}" if start else "every trial",
                                      f"C{k % 10}"))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("trial")
    ax.set_ylabel("steps to the goal" if all(steps) else "steps per trial")
    ax.set_ylim(0, 1.06 * ax.get_ylim()[1])
    ax.grid(alpha=0.3)
    _legend(ax, entries, outside=True)
    figure.suptitle(title)
    return figure


def figure_surface_grid(behaviour: Behaviour, panels: Sequence[SurfacePanel], *, title: str,
                        centres: ArrayLike | None = None, points: int = 41,
                        columns: int | None = None) -> Figure:
    """One heat map with contours and a colour bar per panel (``columns`` per row, default
    up to three), titled with the panel's title and the inputs it holds fixed, on the
    behaviour's rules with ``centres`` (R, O) as their output centres (e.g. learned ones, as
    :func:`~fuzzyengine.inference.evaluation.evaluate` takes them; default: the compiled ones)."""
    if not panels:
        raise InputError("figure_surface_grid needs at least one panel")
    tables = compile_behaviour(behaviour)
    given = None if centres is None else np.asarray(centres, dtype=float)
    columns = max(1, min(columns or 3, len(panels)))
    rows = math.ceil(len(panels) / columns)
    figure = new_figure(4.6 * columns, 3.9 * rows + 0.5)
    for k, panel in enumerate(panels):
        (output,) = output_variables(behaviour, [panel.output])
        grid_x, grid_y, z = surface_values(tables, panel.x, panel.y, panel.fixed, points,
                                           centres=given)
        x, y = behaviour.input(panel.x), behaviour.input(panel.y)
        assert x is not None and y is not None  # surface_values checked the names
        ax = draw_surface_panel(figure, (rows, columns, k + 1), "heatmap",
                                (grid_x, grid_y, z[output.name]), (x, y, output))
        held = ", ".join(f"{name} = {value:g}" for name, value in panel.fixed.items())
        ax.set_title(f"{panel.title}\n{held}" if held else panel.title, fontsize=10)
    figure.suptitle(title)
    return figure
