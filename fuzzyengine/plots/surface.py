"""Control surfaces: a behaviour's outputs over a grid of two inputs, the others held fixed.

As the paper's Figs. 10, 11 and 15 (the avoidance behaviour's v and dtheta over (d1, d3) with the
other suits at 3R, 5R, 7R).  :func:`surface_values` computes the grid with one
:func:`~fuzzyengine.inference.evaluation.infer_batch` call and needs no matplotlib;
:func:`plot_surface` draws it as a 3-D surface or a heatmap.  Every input off the axes must be
given a value: the middle of its universe is used only when asked for (``rest_at_middle``),
never silently.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..arrays import Array
from ..compiler.behaviour import compile_behaviour
from ..compiler.tables import BehaviourTables
from ..errors import InputError
from ..inference.evaluation import infer_batch
from ..model.declarations import Behaviour, Variable
from .style import STYLES, axis_label, new_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["STYLES", "draw_surface_panel", "output_variables", "plot_surface", "surface_inputs",
           "surface_values"]


def _universe(tables: BehaviourTables, name: str) -> tuple[float, float]:
    low, high = tables.inputs.universes[tables.input_names.index(name)]
    return float(low), float(high)


def _check_axes(tables: BehaviourTables, x: str, y: str) -> None:
    unknown = [n for n in (x, y) if n not in tables.input_names]
    if unknown:
        raise InputError(f"behaviour '{tables.name}' has no input {', '.join(unknown)}; "
                         f"expected one of {', '.join(tables.input_names)}")
    if x == y:
        raise InputError(f"a surface needs two different inputs; found '{x}' for both axes")


def _check_fixed(tables: BehaviourTables, x: str, y: str, fixed: Mapping[str, float]) -> None:
    unknown = [n for n in fixed if n not in tables.input_names]
    if unknown:
        raise InputError(f"behaviour '{tables.name}' has no input {', '.join(unknown)} to fix; "
                         f"expected one of {', '.join(tables.input_names)}")
    on_axes = [n for n in fixed if n in (x, y)]
    if on_axes:
        raise InputError(f"input {', '.join(on_axes)} is an axis of the surface and cannot "
                         "also be fixed")
    for name, value in fixed.items():
        low, high = _universe(tables, name)
        if not low <= value <= high:
            raise InputError(f"fixed input '{name}' = {value:g} is outside its universe "
                             f"[{low:g}, {high:g}]")


def surface_inputs(tables: BehaviourTables, x: str, y: str, fixed: Mapping[str, float], *,
                   rest_at_middle: bool = False) -> dict[str, float]:
    """The value of every input off the axes ``x``, ``y``: ``fixed``, plus the middle of its
    universe for each other one when ``rest_at_middle``.  InputError names the inputs that
    lack a value, and unknown, doubly-used or out-of-universe ones."""
    _check_axes(tables, x, y)
    _check_fixed(tables, x, y, fixed)
    rest = [n for n in tables.input_names if n not in (x, y) and n not in fixed]
    if rest and not rest_at_middle:
        needs = ", ".join(f"{n} in [{_universe(tables, n)[0]:g}, {_universe(tables, n)[1]:g}]"
                          for n in rest)
        raise InputError(f"the surface of behaviour '{tables.name}' over ({x}, {y}) needs a "
                         f"value for every other input; fix {needs} (CLI: --fix NAME=VALUE), "
                         "or ask for the middle of their universes (CLI: --rest-at-middle)")
    values = {n: float(v) for n, v in fixed.items()}
    values.update({n: sum(_universe(tables, n)) / 2.0 for n in rest})
    return {n: values[n] for n in tables.input_names if n in values}


def surface_values(tables: BehaviourTables, x: str, y: str, fixed: Mapping[str, float],
                   points: int = 41, *, rest_at_middle: bool = False,
                   centres: Array | None = None) -> tuple[Array, Array, dict[str, Array]]:
    """The grid X, Y (points, points) over the universes of inputs ``x`` and ``y``
    (``X[j, i]`` = i-th x, ``Y[j, i]`` = j-th y) and every output Z[name] on it.

    One :func:`~fuzzyengine.inference.evaluation.infer_batch` over all points x points rows;
    the other inputs as :func:`surface_inputs` resolves them; ``centres`` (R, O) as in ``infer_batch``.
    """
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise InputError(f"a surface needs at least 2 points per axis; found {points!r}")
    others = surface_inputs(tables, x, y, fixed, rest_at_middle=rest_at_middle)
    xs, ys = np.linspace(*_universe(tables, x), points), np.linspace(*_universe(tables, y), points)
    grid_x, grid_y = np.meshgrid(xs, ys)
    batch = np.empty((grid_x.size, len(tables.input_names)))
    for i, name in enumerate(tables.input_names):
        batch[:, i] = grid_x.ravel() if name == x else grid_y.ravel() if name == y else others[name]
    outputs = infer_batch(tables, batch, centres)
    return grid_x, grid_y, {name: outputs[:, o].reshape(grid_x.shape)
                            for o, name in enumerate(tables.output_names)}


def _colour_map(universe: tuple[float, float]) -> str:
    """A diverging map for outputs whose universe straddles 0 (a turn left/right), else viridis."""
    return "coolwarm" if universe[0] < 0 < universe[1] else "viridis"


def _contours(ax: Axes, grid: tuple[Array, Array, Array], universe: tuple[float, float]) -> None:
    """Labelled contours at round values inside the output's universe; values are rounded to
    1e-9 of the universe first, so float noise on a flat surface draws no lines."""
    from matplotlib.ticker import MaxNLocator

    low, high = universe
    levels = [v for v in MaxNLocator(8).tick_values(low, high) if low < v < high]
    step = 1e-9 * (high - low)
    lines = ax.contour(grid[0], grid[1], np.round(grid[2] / step) * step, levels=levels,
                       colors="k", linewidths=0.6)
    ax.clabel(lines, fontsize=7, fmt="%.3g")


def draw_surface_panel(figure: Figure, slot: tuple[int, int, int], style: str,
                       grid: tuple[Array, Array, Array],
                       variables: tuple[Variable, Variable, Variable]) -> Axes:
    """One output's panel (its Axes, returned): a shaded 3-D surface or a heatmap with
    contours, and a colour bar, coloured over the output's whole universe so that panels
    compare."""
    from matplotlib.ticker import MaxNLocator

    grid_x, grid_y, z = grid
    vx, vy, vz = variables
    low, high = vz.universe
    cmap = _colour_map((low, high))
    if style == "3d":
        ax = figure.add_subplot(*slot, projection="3d")
        shown = ax.plot_surface(grid_x, grid_y, z, rstride=1, cstride=1, linewidth=0.15,
                                edgecolor="0.3", antialiased=True, cmap=cmap, vmin=low,
                                vmax=high)
        ax.set_zlim(low, high)
        ax.set_zlabel(axis_label(vz))
        ax.view_init(elev=28, azim=-125)
        ax.set_box_aspect(None, zoom=0.9)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(5))
    else:
        ax = figure.add_subplot(*slot)
        shown = ax.pcolormesh(grid_x, grid_y, z, shading="nearest", cmap=cmap, vmin=low,
                              vmax=high)
        _contours(ax, grid, (low, high))
    ax.set_xlabel(axis_label(vx))
    ax.set_ylabel(axis_label(vy))
    ax.set_title(f"output {vz.name}", fontsize=11)
    figure.colorbar(shown, ax=ax, shrink=0.6 if style == "3d" else 0.9, pad=0.02,
                    label=axis_label(vz))
    panel: Axes = ax
    return panel


def output_variables(behaviour: Behaviour, names: Sequence[str] | None) -> list[Variable]:
    """The outputs called ``names`` (default: all) of ``behaviour``; InputError names unknown
    ones."""
    if not names:
        return list(behaviour.outputs)
    known = {v.name: v for v in behaviour.outputs}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise InputError(f"behaviour '{behaviour.name}' has no output {', '.join(unknown)}; "
                         f"expected one of {', '.join(known)}")
    return [known[n] for n in names]


def _describe_fixed(values: Mapping[str, float], given: Mapping[str, float]) -> str:
    return ", ".join(f"{n} = {v:g}" + ("" if n in given else " (middle)")
                     for n, v in values.items())


def plot_surface(behaviour: Behaviour, x: str, y: str, fixed: Mapping[str, float] | None = None,
                 *, outputs: Sequence[str] | None = None, points: int = 41, style: str = "3d",
                 rest_at_middle: bool = False, tables: BehaviourTables | None = None,
                 centres: Array | None = None) -> Figure:
    """A figure with one panel per output (default: all) of ``behaviour`` over (``x``, ``y``).

    ``style`` is ``3d`` (a surface, as the paper's figures) or ``heatmap``; the other arguments
    as :func:`surface_values` (``tables`` are compiled from ``behaviour`` when not given).
    """
    if style not in STYLES:
        raise InputError(f"style must be one of {', '.join(STYLES)}; found '{style}'")
    used = compile_behaviour(behaviour) if tables is None else tables
    given = dict(fixed or {})
    chosen = output_variables(behaviour, outputs)
    others = surface_inputs(used, x, y, given, rest_at_middle=rest_at_middle)
    grid_x, grid_y, z = surface_values(used, x, y, given, points, rest_at_middle=rest_at_middle,
                                       centres=centres)
    axes = (behaviour.input(x), behaviour.input(y))
    assert axes[0] is not None and axes[1] is not None
    figure = new_figure(5.6 * len(chosen), 4.8 if style == "3d" else 4.4)
    for k, variable in enumerate(chosen):
        draw_surface_panel(figure, (1, len(chosen), k + 1), style,
                           (grid_x, grid_y, z[variable.name]), (axes[0], axes[1], variable))
    held = f"\nother inputs held at {_describe_fixed(others, given)}" if others else ""
    figure.suptitle(f"Behaviour '{behaviour.name}': control surface over ({x}, {y}){held}")
    return figure
