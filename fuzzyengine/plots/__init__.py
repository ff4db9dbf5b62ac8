"""Figures of rulesets, runs and learning (matplotlib optional).

``surface_values``, ``term_curves`` and the readers of :mod:`.run_files` compute or load the
plotted data without matplotlib; ``plot_terms``, ``plot_surface`` and the ``figure_*``
functions return a :class:`matplotlib.figure.Figure` (on an Agg canvas), ``save_run_gif``
writes an animation, and all raise :class:`PlottingUnavailableError` with the install hint when
matplotlib is missing.
"""

from __future__ import annotations

import importlib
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

_HOMES = {
    "save_run_gif": "animation",
    **dict.fromkeys(("SurfacePanel", "figure_curves", "figure_surface_grid", "figure_trials"),
                    "learning"),
    **dict.fromkeys(("curve_counts", "read_trajectory", "trained_behaviours", "trial_steps"),
                    "run_files"),
    **dict.fromkeys(("RunPanel", "figure_runs"), "runs"),
    **dict.fromkeys(("FORMATS", "STYLES", "PlottingUnavailableError", "axis_label", "save_figure",
                     "unit_of"), "style"),
    **dict.fromkeys(("plot_surface", "surface_inputs", "surface_values"), "surface"),
    **dict.fromkeys(("plot_terms", "term_curves"), "terms"),
}
"""The submodule each public name is defined in.  They are imported when a name is first
used, so that ``from fuzzyengine.plots.style import FORMATS`` (the command line's choices)
does not load numpy, the compiler, the simulator's worlds and the run files
(tests/test_startup.py)."""


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{home}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
