"""``fuzzyengine suite``: run a controller over every world x start of a world family.

The family (``kind: world_family``) is generated (``--worlds``, ``--starts``, ``--seed``
override its numbers), every world checked reachable; the controller (``--controller``: the
ruleset's selector by default) runs each world's starts as one batch; the per-kind table says
how many episodes reached the goal without collision, collided, stalled or timed out, and the
median and maximum of path length over the shortest collision-free path
(:mod:`fuzzyengine.runs.suite`).  ``--out DIR`` writes results.json, results.csv, the worlds and
their trajectories.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..limits import MAX_FAMILY_WORLDS, MAX_STARTS_PER_WORLD
from ._common import UsageError, positive_int, ruleset_file, seed_number

# The simulator, the suite and the worlds are imported inside the handler: `fuzzyengine --help`
# does not need them (tests/test_startup.py).

DEFINITIONS = {
    "reached": "reached the goal with no collision",
    "collided": "collided at least once (whether or not it reached the goal after)",
    "stalled": "no collision; stayed within stall_distance of its position stall_window steps "
               "before, for all of them",
    "timed_out": "no collision; still going after max_steps",
    "path_ratio": "path length over the shortest collision-free path from its start into the "
                  "goal's tolerance disc (episodes that reached)",
}


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``suite`` sub-command."""
    parser = subparsers.add_parser(
        "suite", help="run a controller over the generated worlds of a world family",
        description="Generate a world family's worlds, run a ruleset's controller from every "
                    "start of each, and report per kind: reached collision-free, collided, "
                    "stalled, timed out, and path length over the shortest path.")
    parser.add_argument("family", metavar="FAMILY", help="a world family YAML file")
    parser.add_argument("--ruleset", required=True, metavar="RULESET",
                        help="a ruleset YAML file or folder (untrained or learned/exported)")
    parser.add_argument("--controller", metavar="NAME",
                        help="the selector, a behaviour or an expression controller, by name "
                             "('-' reads as '_'); default: the ruleset's selector")
    parser.add_argument("--worlds", type=positive_int, metavar="K",
                        help="K worlds of every kind (default: the family's numbers)")
    parser.add_argument("--starts", type=positive_int, metavar="S",
                        help="S starts per world (default: the family's)")
    parser.add_argument("--seed", type=seed_number, metavar="N", help="the family's seed (default: its own)")
    parser.add_argument("--max-steps", type=positive_int, default=2000, metavar="N",
                        help="end an episode after N steps (default 2000)")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="write results.json, results.csv, worlds/ and trajectories/ here")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.set_defaults(handler=handle_suite)


def _check(args: argparse.Namespace, kinds: int) -> None:
    if args.worlds is not None and args.worlds * kinds > MAX_FAMILY_WORLDS:
        raise UsageError(f"--worlds {args.worlds} x {kinds} kinds is over {MAX_FAMILY_WORLDS} "
                         "worlds")
    if args.starts is not None and args.starts > MAX_STARTS_PER_WORLD:
        raise UsageError(f"--starts must be <= {MAX_STARTS_PER_WORLD}; found {args.starts}")


def handle_suite(args: argparse.Namespace) -> int:
    """Generate, run, print the per-kind table (and write the results with --out)."""
    from ..control.controllers import declared_behaviours, load_controller
    from ..runs.episodes import EpisodeLimits
    from ..runs.suite import episode_rows, run_suite, summarize_suite, summary_table, write_suite
    from ..world.family import generate, load_family

    family = load_family(args.family)
    _check(args, len(family.kinds))
    family = family.overridden(worlds=args.worlds, starts=args.starts, seed=args.seed)
    path = ruleset_file(args.ruleset)
    name = args.controller.replace("-", "_") if args.controller else None
    controller = load_controller(path, name)
    worlds = generate(family)
    limits = EpisodeLimits.for_robot(family.template.robot, args.max_steps)
    runs = run_suite(controller, worlds, limits)
    summary = summarize_suite(episode_rows(runs))
    about = {"family": args.family, "family_name": family.name, "seed": family.seed,
             "ruleset": str(path), "controller": controller.name,
             "starts_per_world": family.starts_per_world, "definitions": DEFINITIONS}
    if args.out is not None:
        write_suite(args.out, runs, {**about, "declared_behaviours": declared_behaviours(path)},
                    limits)
    if args.json:
        print(json.dumps({**about, "max_steps": args.max_steps, "summary": summary}, indent=2))
    else:
        print(f"family {family.name} (seed {family.seed}): {len(worlds)} worlds x "
              f"{family.starts_per_world} starts, controller {controller.name}, "
              f"at most {args.max_steps} steps")
        print(summary_table(summary))
    return 0
