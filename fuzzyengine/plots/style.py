"""What every figure shares: the lazy matplotlib import, axis labels with units, saving.

matplotlib is an optional extra (``pip install 'fuzzyengine[plot]'``).  It is imported only when a
figure is drawn, and figures are made as :class:`matplotlib.figure.Figure` objects on an Agg
canvas, never through ``pyplot``: no global backend is switched and no window is opened, so
plotting works headless and leaves a caller's own matplotlib set-up alone.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import FuzzyEngineError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..model.declarations import Variable

__all__ = ["FORMATS", "STYLES", "PlottingUnavailableError", "axis_label", "new_figure",
           "save_figure", "unit_of"]

FORMATS = (".png", ".svg", ".pdf")
"""File types a figure can be written as (by the file name's suffix)."""
STYLES = ("3d", "heatmap")
"""How :func:`~fuzzyengine.plots.surface.plot_surface` draws a surface; here, with FORMATS, so
that the command line's choices need neither numpy nor the compiler."""

INSTALL_HINT = "plotting needs matplotlib: pip install 'fuzzyengine[plot]'"


class PlottingUnavailableError(FuzzyEngineError, ImportError):
    """matplotlib, the optional plotting dependency, is not installed."""


_UNIT_ATOM = r"(?:m|cm|mm|km|s|ms|min|h|rad|deg|degrees|°|N|kg|Hz|V|A|W|%|px)(?:\^-?\d+)?"
_UNIT = re.compile(rf"{_UNIT_ATOM}(?:[/*·]{_UNIT_ATOM})*")


def unit_of(description: str) -> str | None:
    """The unit a variable's description names, or None.

    Descriptions name units as one clause between commas or semicolons ("Speed command, m/s.",
    "Heading change per step, rad (positive = to the left)."); a trailing parenthesis and full
    stop are ignored, and only unit-like clauses (SI symbols, rad, deg, %, combined with
    ``/``, ``*`` or ``^n``) count, so ordinary words are never mistaken for units.
    """
    for clause in re.split(r"[,;]|\.\s", description):
        text = re.sub(r"\(.*$", "", clause).strip().rstrip(".").strip()
        if text and _UNIT.fullmatch(text):
            return text
    return None


def axis_label(variable: Variable) -> str:
    """``name (unit)`` when the variable's description gives a unit, else the name."""
    unit = unit_of(variable.description)
    return f"{variable.name} ({unit})" if unit else variable.name


def new_figure(width: float, height: float) -> Figure:
    """An empty figure of ``width`` x ``height`` inches on an Agg canvas (PlottingUnavailableError
    with the install hint when matplotlib is missing)."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise PlottingUnavailableError(INSTALL_HINT) from None
    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def save_figure(figure: Figure, path: str | Path) -> Path:
    """Write ``figure`` to ``path`` (.png at 150 dpi, .svg or .pdf, by the suffix)."""
    target = Path(path)
    if target.suffix.lower() not in FORMATS:
        raise ValueError(f"a figure is written as {', '.join(FORMATS)}; found '{target.name}'")
    from ..atomic import write_atomic  # not at import: `fuzzyengine --help` loads this module

    write_atomic(target, lambda handle: figure.savefig(handle, dpi=150,
                                                       format=target.suffix.lower()[1:]))
    return target
