"""Figures of a ruleset: membership functions and control surfaces (matplotlib optional).

``surface_values`` and ``term_curves`` compute the plotted arrays without matplotlib;
``plot_terms`` and ``plot_surface`` return a :class:`matplotlib.figure.Figure` (on an Agg
canvas) and raise :class:`PlottingUnavailable` with the install hint when matplotlib is missing.
"""

from __future__ import annotations

from .style import FORMATS, PlottingUnavailable, axis_label, save_figure, unit_of
from .surface import STYLES, plot_surface, surface_inputs, surface_values
from .terms import plot_terms, term_curves

__all__ = ["FORMATS", "STYLES", "PlottingUnavailable", "axis_label", "plot_surface",
           "plot_terms", "save_figure", "surface_inputs", "surface_values", "term_curves",
           "unit_of"]
