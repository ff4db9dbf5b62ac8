"""``fuzzyengine plot terms|surface|run|learning|family``: figures as PNG/SVG/PDF (and GIF).

``terms`` and ``surface`` draw a ruleset's membership functions and control surfaces; ``run``
a trajectory file of ``fuzzyengine run --trajectory`` in its world (``--gif``: animated);
``learning`` the learning curves or steps per trial of ``fuzzyengine train`` folders, with the
spread over them; ``family`` one generated world per kind of a world family with its shortest
paths.  matplotlib is optional: without it the command says how to install it and
exits 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError
from ..limits import MAX_SURFACE_POINTS
from ..plots.style import FORMATS, STYLES, PlottingUnavailableError
from ._common import UsageError, parse_assignments, ruleset_file, whole_at_least

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..compiler.tables import BehaviourTables
    from ..model.declarations import Behaviour
    from ..world import World


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``plot`` sub-command with its ``terms``, ``surface``, ``run``, ``learning``,
    ``family`` and ``world`` figures."""
    plot = subparsers.add_parser(
        "plot", help="draw membership functions, control surfaces, runs or learning curves",
        description="Draw a figure of a ruleset, a run or a training (needs matplotlib: pip "
                    "install 'fuzzyengine[plot]').")
    figures = plot.add_subparsers(dest="figure", metavar="FIGURE", required=True)
    terms = figures.add_parser(
        "terms", help="every term of each variable, over its universe",
        description="One panel per variable: its terms, its universe, per-rule sets and centres.")
    _common_arguments(terms)
    terms.add_argument("--variable", action="append", metavar="NAME", dest="variables",
                       help="a variable to draw; repeat for several (default: every input and "
                            "output of the behaviour)")
    terms.set_defaults(handler=handle_plot_terms)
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
    surface.set_defaults(handler=handle_plot_surface)
    _register_run(figures)
    _register_learning(figures)
    _register_family(figures)
    _register_world(figures)


def _register_world(figures: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    world = figures.add_parser(
        "world", help="a world: its obstacles, bounds, starts and goals",
        description="A world file drawn as runs draw it: obstacles, bounds, start poses and "
                    "goals with their tolerance.")
    world.add_argument("world", metavar="WORLD", help="a world YAML file")
    _output_argument(world)
    world.set_defaults(handler=handle_plot_world)


def _output_argument(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    """The ``-o/--output`` option of a figure: a file whose suffix names a format."""
    parser.add_argument("-o", "--output", required=required, type=_figure_path,
                        metavar="OUT" + "|".join(FORMATS), help="the figure to write")


def _register_family(figures: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    family = figures.add_parser(
        "family", help="a sample of a world family: one generated world per kind",
        description="One generated world of each kind of a world family, with its starts, "
                    "goal and each start's shortest collision-free path.")
    family.add_argument("family", metavar="FAMILY", help="a world family YAML file")
    _output_argument(family)
    family.add_argument("--index", type=whole_at_least(0), default=0, metavar="K",
                        help="which world of each kind (default 0, the first)")
    family.add_argument("--seed", type=whole_at_least(0), metavar="N",
                        help="the family's seed (default: its own)")
    family.set_defaults(handler=handle_plot_family)


def _register_run(figures: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    run = figures.add_parser(
        "run", help="a trajectory file of 'fuzzyengine run --trajectory' in its world",
        description="The episodes of a trajectory file over their world: obstacles, bounds, "
                    "starts, the goal and its tolerance, each path coloured by the active "
                    "behaviour, collisions marked; --gif animates it.")
    run.add_argument("trajectory", metavar="RUN_JSON_OR_DIR",
                     help="a file written by fuzzyengine run --trajectory, or a folder of them "
                          "(one panel each)")
    run.add_argument("--world", metavar="WORLD",
                     help="the world file (default: the one the trajectory names)")
    _output_argument(run, required=False)
    run.add_argument("--gif", type=_gif_path, metavar="OUT.gif", help="an animation to write")
    run.add_argument("--frames", type=whole_at_least(2), default=120, metavar="N",
                     help="at most N frames in the GIF (default 120)")
    run.add_argument("--title", help="the panel's title (default: the world's name); with a "
                     "folder, the figure's (default: 'Runs in FOLDER')")
    run.set_defaults(handler=handle_plot_run)


def _register_learning(figures: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    learning = figures.add_parser(
        "learning", help="learning curves or steps per trial of training folders",
        description="Failures per 1,000 steps against learning steps (a behaviour with curve "
                    "files), or steps to the goal per trial for each start (an episodic "
                    "protocol): the mean over the folders (seeds) and their min-max spread.")
    learning.add_argument("run_dirs", nargs="+", metavar="RUN_DIR",
                          help="folders written by fuzzyengine train (one per seed)")
    _output_argument(learning)
    learning.add_argument("--behaviour", metavar="NAME",
                          help="which trained behaviour (needed when the runs trained several)")
    learning.add_argument("--window", type=whole_at_least(1), metavar="N",
                          help="the curve window in steps (default: the smallest written)")
    learning.set_defaults(handler=handle_plot_learning)


def _common_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("ruleset", metavar="RULESET", help="a ruleset YAML file or folder")
    parser.add_argument("--behaviour", metavar="NAME",
                        help="which behaviour (needed when the ruleset has several)")
    _output_argument(parser)


def _figure_path(text: str) -> Path:
    path = Path(text)
    if path.suffix.lower() not in FORMATS:
        raise argparse.ArgumentTypeError(
            f"the figure file must end in {', '.join(FORMATS)}; found '{text}'")
    return path


def _assignment(text: str) -> tuple[str, float]:
    """An argparse type: one NAME=VALUE of --fix (a repeated name is caught by the handler)."""
    try:
        ((name, value),) = parse_assignments([text], "--fix").items()
    except UsageError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return name, value


def _gif_path(text: str) -> Path:
    path = Path(text)
    if path.suffix.lower() != ".gif":
        raise argparse.ArgumentTypeError(f"the animation file must end in .gif; found '{text}'")
    return path


_points = whole_at_least(2, MAX_SURFACE_POINTS)


def _behaviour(args: argparse.Namespace) -> tuple[Behaviour, BehaviourTables]:
    """The chosen behaviour's model (for descriptions) and its compiled tables."""
    from ..config.validation import load
    from ..inference.engine import compile_ruleset

    ruleset = load(ruleset_file(args.ruleset))
    tables = compile_ruleset(ruleset).behaviour(args.behaviour)
    behaviour = ruleset.behaviour(tables.name)
    assert behaviour is not None
    return behaviour, tables


def _write(args: argparse.Namespace, draw: Callable[[], Figure]) -> int:
    """Draw and save the figure; exit 2 with the install hint when matplotlib is missing."""
    from ..plots import save_figure

    return _drawn(lambda: save_figure(draw(), args.output))


def _drawn(write: Callable[[], Path]) -> int:
    """Run ``write`` and say what it wrote; exit 2 with the install hint when matplotlib is
    missing."""
    try:
        written = write()
    except PlottingUnavailableError as exc:
        print(f"fuzzyengine plot: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {written}")
    return 0


def handle_plot_terms(args: argparse.Namespace) -> int:
    """Write the membership functions of the chosen variables."""
    from ..plots import plot_terms

    behaviour, tables = _behaviour(args)
    return _write(args, lambda: plot_terms(behaviour, args.variables, tables=tables))


def handle_plot_surface(args: argparse.Namespace) -> int:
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


def _run_world(given: str | None, document: dict[str, object], trajectory: Path) -> World:
    """The world of ``--world``, else the one the trajectory names (as given, or beside the
    trajectory file); FileNotFoundError saying to give --world when neither is a file."""
    from ..world import load_world

    if given is not None:
        return load_world(given)
    named = document.get("world")
    if not isinstance(named, str) or not named:
        raise FileNotFoundError(f"'{trajectory}' names no world file; give it with --world")
    for candidate in (Path(named), trajectory.parent / named):
        if candidate.is_file():
            return load_world(candidate)
    raise FileNotFoundError(f"'{trajectory}' names world '{named}', which is no file here nor "
                            f"beside the trajectory; give the world file with --world")


def handle_plot_run(args: argparse.Namespace) -> int:
    """Write the run's figure (--output) and animation (--gif)."""
    from ..plots import RunPanel, figure_runs, read_trajectory, save_figure, save_run_gif
    from ..plots.runs import run_title

    if args.output is None and args.gif is None:
        print("fuzzyengine plot run: error: give --output FIGURE, --gif ANIMATION or both",
              file=sys.stderr)
        return 2
    trajectory = Path(args.trajectory)
    files = sorted(trajectory.glob("*.json")) if trajectory.is_dir() else [trajectory]
    if not files:
        raise FileNotFoundError(f"'{trajectory}' holds no trajectory files (*.json written by "
                                "fuzzyengine run --trajectory)")
    if len(files) > 1 and args.gif is not None:
        print(f"fuzzyengine plot run: error: --gif animates one run; '{trajectory}' holds "
              f"{len(files)}: give one of its files", file=sys.stderr)
        return 2
    documents = [read_trajectory(file) for file in files]
    panels = []
    for file, document in zip(files, documents, strict=True):
        world = _run_world(args.world, document, file)
        title = (args.title or world.name) if len(files) == 1 else f"{file.stem} ({world.name})"
        panels.append(RunPanel(world, document, title))
    if args.output is not None:
        title = run_title(documents[0]) if len(files) == 1 else (args.title
                                                                 or f"Runs in {trajectory}")
        code = _drawn(lambda: save_figure(
            figure_runs(panels, title=title, columns=min(len(panels), 2)), args.output))
        if code:
            return code
    if args.gif is not None:
        return _drawn(lambda: save_run_gif(panels[0], args.gif, max_frames=args.frames))
    return 0


def _chosen_behaviour(kinds: dict[str, str], given: str | None) -> str:
    names = ", ".join(kinds) or "none"
    if given is None:
        if len(kinds) != 1:
            raise InputError(f"the runs trained {len(kinds)} behaviours ({names}); choose one "
                             "with --behaviour")
        return next(iter(kinds))
    if given not in kinds:
        raise InputError(f"the runs trained no behaviour '{given}'; they trained: {names}")
    return given


def handle_plot_world(args: argparse.Namespace) -> int:
    """Write the world."""
    from ..plots.world import figure_world
    from ..world.build import load_world

    world = load_world(args.world)
    return _write(args, lambda: figure_world(world, title=f"World '{world.name}'"))


def handle_plot_family(args: argparse.Namespace) -> int:
    """Write one generated world per kind of the family, with the shortest paths."""
    from ..plots.family import figure_family
    from ..world.family import generate_world, load_family

    family = load_family(args.family).overridden(seed=args.seed)
    sample = [generate_world(family, spec, args.index) for spec in family.kinds]
    return _write(args, lambda: figure_family(
        sample, title=f"World family '{family.name}' (seed {family.seed}), world {args.index} "
                      "of each kind"))


def handle_plot_learning(args: argparse.Namespace) -> int:
    """Write the learning curve (a behaviour with curve files) or the steps per trial (any
    other: to the goal per start of an episodic protocol, else until each trial ended) over the
    run folders."""
    from ..plots import curve_counts, figure_curves, figure_trials, trained_behaviours, trial_steps

    kinds = trained_behaviours(args.run_dirs)
    behaviour = _chosen_behaviour(kinds, args.behaviour)
    if kinds[behaviour] == "curve":
        window, counts, notes = curve_counts(args.run_dirs, behaviour, args.window)
        runs = len(counts)
        draw = partial(figure_curves, {behaviour: counts}, window=window,
                       title=f"Learning curve of '{behaviour}' over {runs} "
                             f"run{'s' * (runs > 1)}")
    else:
        if args.window is not None:
            raise InputError(f"'{behaviour}' has no learning curve (steps per trial; declare "
                             f"training.behaviours.{behaviour}.curve.windows for one); --window "
                             "applies to learning curves")
        steps, notes = trial_steps(args.run_dirs, behaviour)
        runs = max(len(s) for s in steps.values())
        to = " to the goal" if all(steps) else ""
        draw = partial(figure_trials, steps,
                       title=f"'{behaviour}': steps{to} per trial over {runs} "
                             f"run{'s' * (runs > 1)}")
    for note in notes:
        print(f"note: {note}", file=sys.stderr)
    return _write(args, draw)
