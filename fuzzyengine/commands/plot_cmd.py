"""``fuzzyengine plot terms|surface``: membership functions and control surfaces as PNG/SVG/PDF.

matplotlib is optional: without it the command says how to install it and exits 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ..plots import FORMATS, STYLES, PlottingUnavailable
from ._common import parse_assignments, ruleset_file

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..model import Behaviour
    from ..tables import BehaviourTables


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``plot`` sub-command with its ``terms`` and ``surface`` figures."""
    plot = subparsers.add_parser(
        "plot", help="draw a ruleset's membership functions or control surfaces",
        description="Draw a figure of a ruleset (needs matplotlib: pip install "
                    "'fuzzyengine[plot]').")
    figures = plot.add_subparsers(dest="figure", metavar="FIGURE", required=True)
    terms = figures.add_parser(
        "terms", help="every term of each variable, over its universe",
        description="One panel per variable: its terms, its universe, per-rule sets and centres.")
    _common_arguments(terms)
    terms.add_argument("--variable", action="append", metavar="NAME", dest="variables",
                       help="a variable to draw; repeat for several (default: every input and "
                            "output of the behaviour)")
    terms.set_defaults(handler=run_terms)
    surface = figures.add_parser(
        "surface", help="outputs over a grid of two inputs, the others fixed",
        description="The control surface of a behaviour: its outputs over (X, Y), computed in "
                    "one batched evaluation; every other input must be fixed with --fix.")
    _common_arguments(surface)
    surface.add_argument("--x", required=True, metavar="INPUT", help="the input along x")
    surface.add_argument("--y", required=True, metavar="INPUT", help="the input along y")
    surface.add_argument("--output-var", action="append", metavar="OUTPUT", dest="output_vars",
                         help="an output to draw; repeat for several (default: every output)")
    surface.add_argument("--fix", action="append", type=_assignment, default=[],
                         metavar="NAME=VALUE", help="the value of an input off the axes; repeat")
    surface.add_argument("--rest-at-middle", action="store_true",
                         help="hold every input not fixed at the middle of its universe")
    surface.add_argument("--points", type=_points, default=41, metavar="N",
                         help="grid points per axis (default 41)")
    surface.add_argument("--style", choices=STYLES, default="3d",
                         help="3d surface (default) or heatmap with contours")
    surface.set_defaults(handler=run_surface)


def _common_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("ruleset", metavar="RULESET", help="a ruleset YAML file or folder")
    parser.add_argument("--behaviour", metavar="NAME",
                        help="which behaviour (needed when the ruleset has several)")
    parser.add_argument("-o", "--output", required=True, type=_figure_path,
                        metavar="OUT" + "|".join(FORMATS), help="the file to write")


def _figure_path(text: str) -> Path:
    path = Path(text)
    if path.suffix.lower() not in FORMATS:
        raise argparse.ArgumentTypeError(
            f"the figure file must end in {', '.join(FORMATS)}; found '{text}'")
    return path


def _assignment(text: str) -> tuple[str, float]:
    ((name, value),) = parse_assignments([text], "--fix").items()
    return name, value


def _points(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 2:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 2; found '{text}'")
    return value


def _behaviour(args: argparse.Namespace) -> tuple[Behaviour, BehaviourTables]:
    """The chosen behaviour's model (for descriptions) and its compiled tables."""
    from ..compiler import compile_ruleset
    from ..validate import load

    ruleset = load(ruleset_file(args.ruleset))
    tables = compile_ruleset(ruleset).behaviour(args.behaviour)
    behaviour = ruleset.behaviour(tables.name)
    assert behaviour is not None
    return behaviour, tables


def _write(args: argparse.Namespace, draw: Callable[[], Figure]) -> int:
    """Draw and save the figure; exit 2 with the install hint when matplotlib is missing."""
    from ..plots import save_figure

    try:
        figure = draw()
    except PlottingUnavailable as exc:
        print(f"fuzzyengine plot: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {save_figure(figure, args.output)}")
    return 0


def run_terms(args: argparse.Namespace) -> int:
    """Write the membership functions of the chosen variables."""
    from ..plots import plot_terms

    behaviour, tables = _behaviour(args)
    return _write(args, lambda: plot_terms(behaviour, args.variables, tables=tables))


def run_surface(args: argparse.Namespace) -> int:
    """Write the control surface over (--x, --y)."""
    from ..plots import plot_surface

    behaviour, tables = _behaviour(args)
    fixed = dict(args.fix)
    if len(fixed) < len(args.fix):
        names = [name for name, _ in args.fix]
        twice = sorted({n for n in names if names.count(n) > 1})
        print(f"fuzzyengine plot: error: --fix given more than once for {', '.join(twice)}",
              file=sys.stderr)
        return 2
    return _write(args, lambda: plot_surface(
        behaviour, args.x, args.y, fixed, outputs=args.output_vars, points=args.points,
        style=args.style, rest_at_middle=args.rest_at_middle, tables=tables))
