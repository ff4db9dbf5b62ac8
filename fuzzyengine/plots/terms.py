"""Membership functions of a behaviour's variables, drawn with the engine's own shape kernels.

Input terms are evaluated by :func:`fuzzyengine.inference.evaluation.memberships` on the compiled tables,
output terms by the :data:`fuzzyengine.fuzzy.shapes.SHAPES` kernels from the tables' term parameters,
so a figure shows exactly what inference uses.  Each variable gets one panel: its terms (named
in the legend) over its universe plus a margin, the region outside the universe shaded.  An
output with per-rule sets (``rule_sets``) shows the set's shape at its initial centre and a tick
at every rule's centre (the compiled ones, or ``centres`` such as learned ones, eq. 26).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..arrays import Array
from ..compiler.behaviour import compile_behaviour
from ..compiler.tables import RULE_SET, BehaviourTables, OutputTables
from ..errors import InputError
from ..fuzzy.shapes import SHAPES, membership, rule_set_params
from ..inference.evaluation import memberships
from ..model.declarations import Behaviour, OutputVariable, RuleSetShape, Variable
from .style import axis_label, new_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_terms", "term_curves"]

MARGIN = 0.06
"""Each panel shows its universe widened by this fraction on both sides."""
POINT_SHAPES = ("singleton", "constant")
"""Output terms drawn as a stem at their value rather than as a curve."""


def _view(universe: Sequence[float], points: int) -> Array:
    low, high = float(universe[0]), float(universe[1])
    pad = MARGIN * (high - low)
    return np.linspace(low - pad, high + pad, points)


def term_curves(tables: BehaviourTables, name: str, points: int = 501
                ) -> tuple[Array, dict[str, Array]]:
    """Points xs (points,) over the universe of variable ``name`` (plus a margin) and each
    membership term's values there (height applied); value terms (``constant``, ``linear``,
    ``singleton``) are left out, having no curve."""
    if name in tables.input_names:
        i = tables.input_names.index(name)
        xs = _view(tables.inputs.universes[i], points)
        batch = np.tile(tables.inputs.universes.mean(axis=1), (points, 1))
        batch[:, i] = xs
        offsets = tables.inputs.term_offsets
        columns = memberships(tables, batch)[:, offsets[i]:offsets[i + 1]]
        return xs, dict(zip(tables.term_names[i], columns.T, strict=True))
    out = tables.outputs[tables.output_names.index(name)]
    xs = _view(out.universe, points)
    curves = {}
    for term, shape, params, height in zip(out.term_names, out.term_shapes, out.term_params,
                                           out.term_heights, strict=True):
        if not SHAPES[shape].value and shape not in POINT_SHAPES:
            curves[term] = membership(shape, xs, np.array([params]), np.array([height]))[:, 0]
    return xs, curves


def _mark_universe(ax: Axes, universe: Sequence[float], xs: Array) -> None:
    low, high = float(universe[0]), float(universe[1])
    ax.axvspan(xs[0], low, color="0.85", lw=0)
    ax.axvspan(high, xs[-1], color="0.85", lw=0)
    ax.axvline(low, color="0.4", lw=0.8, ls=":")
    ax.axvline(high, color="0.4", lw=0.8, ls=":")
    ax.set_xlim(xs[0], xs[-1])


def _point_terms(ax: Axes, out: OutputTables) -> None:
    """Singleton and constant terms as stems at their value; linear terms (whose value depends
    on the inputs) named in the legend only."""
    for term, shape, params, height in zip(out.term_names, out.term_shapes, out.term_params,
                                           out.term_heights, strict=True):
        if shape in POINT_SHAPES:
            ax.plot([params[0]] * 2, [0.0, height], "-o", lw=2.0, markevery=[1],
                    label=f"{term} = {params[0]:g}")
        elif shape == "linear":
            ax.plot([], [], " ", label=f"{term}: linear in the inputs")


def _rule_sets(ax: Axes, declared: RuleSetShape, out: OutputTables, xs: Array,
               centres: Array) -> None:
    """The per-rule set's shape at its initial centre, and a tick at every rule's centre
    (``centres`` (R,) this output's column)."""
    start, shape, width = declared.initial_centre, declared.shape, out.half_width
    if shape == "singleton":
        ax.vlines(start, 0.0, 1.0, colors="k", ls="--", label=f"rule set at {start:g}")
    else:
        params = rule_set_params(shape, np.array([start]), width)
        ax.plot(xs, membership(shape, xs, params, np.ones(1))[:, 0], "k--", lw=1.2,
                label=f"rule set at {start:g} (half width {width:g})")
    own = centres[out.rule_term == RULE_SET]
    own = own[np.isfinite(own)]
    if len(own):
        ax.vlines(np.unique(own), -0.06, 0.06, colors="tab:red", lw=1.5,
                  label=f"centres of {len(own)} rules")


def _panel(ax: Axes, tables: BehaviourTables, variable: Variable, centres: Array,
           points: int) -> None:
    xs, curves = term_curves(tables, variable.name, points)
    is_input = variable.name in tables.input_names
    universe = variable.universe
    _mark_universe(ax, universe, xs)
    for term, values in curves.items():
        ax.plot(xs, values, lw=1.8, label=term)
    if not is_input:
        o = tables.output_names.index(variable.name)
        _point_terms(ax, tables.outputs[o])
        if isinstance(variable, OutputVariable) and variable.rule_sets is not None:
            _rule_sets(ax, variable.rule_sets, tables.outputs[o], xs, centres[:, o])
    _legend(ax)
    ax.set_title(f"{'input' if is_input else 'output'} {variable.name}: "
                 f"universe [{universe[0]:g}, {universe[1]:g}]", fontsize=10)
    ax.set_xlabel(axis_label(variable))
    ax.set_ylabel("membership")
    ax.grid(alpha=0.3)


def _legend(ax: Axes) -> None:
    """The legend in a band above the curves (y > 1), in as many columns as fit the panel."""
    labels = ax.get_legend_handles_labels()[1]
    if not labels:
        return
    longest = max((len(label) for label in labels), default=1)
    columns = max(1, min(len(labels), 56 // (longest + 6)))
    rows = math.ceil(len(labels) / columns)
    ax.set_ylim(-0.08, 1.12 + 0.16 * rows)
    ax.set_yticks([0.0, 0.25, 0.5, 0.75, 1.0])
    ax.legend(loc="upper center", ncols=columns, fontsize=8, frameon=False,
              borderaxespad=0.2, handlelength=1.6, columnspacing=1.2)


def _variables(behaviour: Behaviour, names: Sequence[str] | None) -> list[Variable]:
    everything: list[Variable] = [*behaviour.inputs, *behaviour.outputs]
    if not names:
        return everything
    known = {v.name: v for v in everything}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise InputError(f"behaviour '{behaviour.name}' has no variable {', '.join(unknown)}; "
                         f"expected one of {', '.join(known)}")
    return [known[n] for n in names]


def plot_terms(behaviour: Behaviour, variables: Sequence[str] | None = None, *,
               tables: BehaviourTables | None = None, centres: Array | None = None,
               points: int = 501) -> Figure:
    """A figure with one panel per variable (default: every input, then every output).

    ``tables`` are compiled from ``behaviour`` when not given; ``centres`` (R, O) replaces the
    compiled per-rule set centres for the ticks (e.g. learned centres).
    """
    used = compile_behaviour(behaviour) if tables is None else tables
    chosen = _variables(behaviour, variables)
    rule_centres = used.consequents.centres if centres is None else np.asarray(centres, dtype=float)
    columns = 1 if len(chosen) == 1 else 2 if len(chosen) <= 4 else 3
    rows = math.ceil(len(chosen) / columns)
    figure = new_figure(4.6 * columns, 3.1 * rows + 0.4)
    for k, variable in enumerate(chosen):
        _panel(figure.add_subplot(rows, columns, k + 1), used, variable, rule_centres, points)
    figure.suptitle(f"Behaviour '{behaviour.name}': membership functions")
    return figure
