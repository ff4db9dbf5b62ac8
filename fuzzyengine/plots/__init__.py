"""Figures of rulesets, runs and learning (matplotlib optional).

``surface_values``, ``term_curves`` and the readers of :mod:`.run_files` compute or load the
plotted data without matplotlib; ``plot_terms``, ``plot_surface`` and the ``figure_*``
functions return a :class:`matplotlib.figure.Figure` (on an Agg canvas), ``save_run_gif``
writes an animation, and all raise :class:`PlottingUnavailableError` with the install hint when
matplotlib is missing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .animation import save_run_gif
    from .learning import SurfacePanel, figure_curves, figure_surface_grid, figure_trials
    from .run_files import curve_counts, read_trajectory, trained_behaviours, trial_steps
    from .runs import RunPanel, figure_runs
    from .style import FORMATS, STYLES, PlottingUnavailableError, axis_label, save_figure, unit_of
    from .surface import plot_surface, surface_inputs, surface_values
    from .terms import plot_terms, term_curves

__all__ = ["FORMATS", "STYLES", "PlottingUnavailableError", "RunPanel", "SurfacePanel", "axis_label",
           "curve_counts", "figure_curves", "figure_runs", "figure_surface_grid",
           "figure_trials", "plot_surface", "plot_terms", "read_trajectory", "save_figure",
           "save_run_gif", "surface_inputs", "surface_values", "term_curves",
           "trained_behaviours", "trial_steps", "unit_of"]

def __getattr__(name: str) -> Any:
    """A public name, from its submodule: they are all imported at the first use of one, so
    that ``from fuzzyengine.plots.style import FORMATS`` (the command line's choices) loads
    neither numpy, the compiler, the worlds nor the run files (tests/test_startup.py)."""
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from . import animation, learning, run_files, runs, style, surface, terms

    for module in (animation, learning, run_files, runs, style, surface, terms):
        globals().update({n: getattr(module, n) for n in __all__ if hasattr(module, n)})
    return globals()[name]


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
