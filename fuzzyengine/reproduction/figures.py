"""The reproduction's figures: one per experiment that draws, as PNG and SVG.

Drawn with :mod:`fuzzyengine.plots` from what was measured (the curves and trials of every
seed; the trajectories and surfaces of the first seed).  matplotlib is optional:
:func:`write_figures` then writes none and says so (:data:`~fuzzyengine.plots.style.INSTALL_HINT`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..world import load_world
from .evaluations import learned_behaviour
from .runner import Gathered, learned_path
from .spec import Experiment, Spec

if TYPE_CHECKING:
    from matplotlib.figure import Figure

SUFFIXES = (".png", ".svg")
Drawer = Callable[[Experiment, Gathered, Sequence[int], Path], "Figure"]


def _curves(experiment: Experiment, gathered: Gathered, seeds: Sequence[int], out: Path
            ) -> Figure:
    from ..plots.learning import figure_curves

    curves = {label: _rectangular(gathered.series[experiment.name, label])
              for label in experiment.data["variants"]}
    return figure_curves(curves, window=experiment.data["window"], title=experiment.title)


def _rectangular(rows: Sequence[Sequence[float]]) -> np.ndarray:
    """Per-seed sequences cut to the shortest, as (seeds, points)."""
    length = min(len(row) for row in rows)
    return np.array([list(row)[:length] for row in rows], float)


def _trials(experiment: Experiment, gathered: Gathered, seeds: Sequence[int], out: Path
            ) -> Figure:
    from ..plots.learning import figure_trials

    label = next(iter(experiment.data["variants"]))
    per_seed = gathered.series[experiment.name, label]
    steps = {start: _rectangular([seed_steps[start] for seed_steps in per_seed])
             for start in per_seed[0]}
    return figure_trials(steps, title=f"{experiment.title} ({label})")


def _runs(experiment: Experiment, gathered: Gathered, seeds: Sequence[int], out: Path
          ) -> Figure:
    from ..plots.runs import RunPanel, figure_runs

    runs = experiment.data["runs"]
    controllers = experiment.data.get("controllers")
    panels = []
    for label in controllers or [None]:
        for name, run in runs.items():
            group = f"{label}_in_{name}" if label else name
            title = run.get("title", name) + (f": {label}" if label else "")
            panels.append(RunPanel(load_world(run["world"]),
                                   gathered.documents[experiment.name, group, seeds[0]],
                                   f"{title} (seed {seeds[0]})"))
    return figure_runs(panels, title=experiment.title, columns=min(len(runs), 3))


def _surfaces(experiment: Experiment, gathered: Gathered, seeds: Sequence[int], out: Path
              ) -> Figure:
    from ..plots.learning import SurfacePanel, figure_surface_grid

    data = experiment.data
    behaviour = learned_behaviour(learned_path(out, data["variant"], seeds[0]),
                                  data["behaviour"])
    panels = [SurfacePanel(p["output"], p["x"], p["y"], p["fixed"],
                           p.get("title", f"{p['output']} over {p['x']}, {p['y']}"))
              for p in data["panels"]]
    return figure_surface_grid(behaviour, panels, title=f"{experiment.title} (seed {seeds[0]})")


DRAWERS: Mapping[str, Drawer] = {"learning_curve": _curves, "episodic_trials": _trials,
                                 "trajectories": _runs, "comparison": _runs,
                                 "surfaces": _surfaces}
"""Experiment kind -> its figure (random_starts draws none)."""


def write_figures(spec: Spec, gathered: Gathered, seeds: Sequence[int], out: Path
                  ) -> tuple[list[Path], str | None]:
    """Every experiment's figure as OUT/NAME.png and .svg; the files, and why none were
    drawn (None when matplotlib is there)."""
    from ..plots.style import PlottingUnavailableError, save_figure

    files: list[Path] = []
    for experiment in spec.experiments:
        draw = DRAWERS.get(experiment.kind)
        if draw is None:
            continue
        try:
            figure = draw(experiment, gathered, seeds, out)
        except PlottingUnavailableError as exc:
            return files, str(exc)
        files += [save_figure(figure, out / f"{experiment.name}{suffix}")
                  for suffix in SUFFIXES]
    return files, None


def figure_names(spec: Spec) -> list[str]:
    """The figures a spec draws (file stems), in order."""
    return [e.name for e in spec.experiments if e.kind in DRAWERS]

