"""``fuzzyengine run``: drive a robot world with a ruleset's controller, and report.

One episode from a start pose (``--start``), or ``--episodes K`` at once (``--random-starts``:
drawn over the free space from ``--seed``), batched through the simulator; results as text or
``--json``, the trajectories optionally saved (``--trajectory``) for ``plot run``.  What
"stalled" and "failed" mean is in :mod:`fuzzyengine.runs.episodes` and printed with the results.
"""

from __future__ import annotations

import argparse
import json
import math
from typing import TYPE_CHECKING, Any

from ..errors import InputError
from ..limits import MAX_EPISODES
from ._common import (
    UsageError,
    number_in,
    positive_int,
    ruleset_file,
    seed_number,
    whole_at_least,
)

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from ..runs.episodes import Episode
    from ..world import Goal, World

# numpy, the simulator and the worlds are imported inside the handler: `fuzzyengine --help`
# does not need them (tests/test_startup.py).

START_GOAL_DISTANCE = 1.0
"""Random starts lie at least this far (m) from the goal."""

DEFINITIONS = {
    "stalled": "stayed within stall_distance of its position stall_window steps before, for "
               "all of them; ends the episode",
    "failed": "a collision, or a near collision: a reading below near_collision (eq. 17)",
    "cells_visited": "distinct cell_size cells of the world the robot's centre was in",
}
"""What the results mean, printed with every JSON result and trajectory."""


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``run`` sub-command."""
    parser = subparsers.add_parser(
        "run", help="drive a robot world with a ruleset's selector, behaviour or controller",
        description="Run a ruleset's controller (its selector by default) in a robot world "
                    "and report whether it reached the goal, collisions, stalls, path length.")
    parser.add_argument("ruleset", metavar="RULESET",
                        help="a ruleset YAML file or folder (untrained or learned/exported)")
    parser.add_argument("--world", required=True, metavar="WORLD", help="a world YAML file")
    parser.add_argument("--controller", metavar="NAME",
                        help="the selector, a behaviour or an expression controller, by name "
                             "('-' reads as '_': force-field = force_field); default: the "
                             "ruleset's selector")
    parser.add_argument("--start", metavar="NAME", help="the world's start pose (default: its "
                                                        "only one)")
    parser.add_argument("--goal", metavar="NAME|X,Y,TOL",
                        help="the world's goal by name (default: its only one), or a point "
                             "and its tolerance in metres")
    parser.add_argument("--seed", type=seed_number, help="seed of the random starts and sensor noise "
                                                 "(default: the world's noise seed, or 0)")
    parser.add_argument("--max-steps", type=positive_int, default=2000, metavar="M",
                        help="end an episode after M steps (default 2000)")
    parser.add_argument("--episodes", type=whole_at_least(1, MAX_EPISODES), default=1,
                        metavar="K",
                        help="run K episodes at once (default 1)")
    parser.add_argument("--random-starts", action="store_true",
                        help=f"start each episode at a random free pose (rim >= "
                             f"the robot's radius from obstacles, >= {START_GOAL_DISTANCE} m "
                             "from the goal, uniform heading)")
    parser.add_argument("--stall-window", type=positive_int, default=40, metavar="W",
                        help="stalled: within --stall-distance of its position W steps "
                             "before, for all of them (default 40)")
    parser.add_argument("--stall-distance", type=number_in(0, math.inf, low_open=True),
                        metavar="X",
                        help="metres (default: the world robot's radius R)")
    parser.add_argument("--near-collision", type=number_in(0, math.inf, low_open=True),
                        metavar="D",
                        help="a reading below D metres is a near collision "
                             "(eq. 17: eps R; default R / 10, eps = 0.1)")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--trajectory", metavar="OUT.json",
                        help="save poses, active behaviours, collisions and records as JSON")
    parser.set_defaults(handler=handle_run)


def handle_run(args: argparse.Namespace) -> int:
    """Run the episodes and print their results (and a summary when there are several)."""
    from ..control.controllers import declared_behaviours, load_controller
    from ..runs.episodes import EpisodeLimits, limits_dict, run_episodes, save_trajectory
    from ..world import load_world

    _check_starts(args)
    path = ruleset_file(args.ruleset)
    world = load_world(args.world)
    name = args.controller.replace("-", "_") if args.controller else None
    controller = load_controller(path, name)
    goal = _goal(world, args.goal)
    starts = _starts(world, args, goal)
    limits = EpisodeLimits.for_robot(world.robot, args.max_steps, stall_window=args.stall_window,
                                     stall_distance=args.stall_distance,
                                     near_collision=args.near_collision)
    episodes = run_episodes(controller, world, starts, goal, limits, args.seed)
    about = {"ruleset": str(path), "world": args.world, "controller": controller.name,
             "seed": args.seed, "goal": {"x": goal.x, "y": goal.y, "tolerance": goal.tolerance},
             "limits": limits_dict(limits), "definitions": DEFINITIONS}
    if args.trajectory:
        save_trajectory(args.trajectory, episodes, **about,
                        declared_behaviours=declared_behaviours(path))
    print(_report(episodes, starts, about, args.json))
    return 0


def _check_starts(args: argparse.Namespace) -> None:
    if args.random_starts and args.start:
        raise UsageError("give --start or --random-starts, not both")


def _goal(world: World, given: str | None) -> Goal:
    """The goal named or given as X,Y,TOL; the world's only goal when none is given."""
    if given is not None and "," in given:
        try:
            x, y, tolerance = (float(part) for part in given.split(","))
        except ValueError:
            raise UsageError(f"--goal must be a name or X,Y,TOL (three numbers); found "
                             f"'{given}'") from None
        from ..world import Goal

        return Goal("given", x, y, tolerance)
    names = ", ".join(g.name for g in world.goals) or "none"
    if given is None:
        if len(world.goals) != 1:
            raise InputError(f"world '{world.name}' has goals: {names}; name one with --goal "
                             "(or give X,Y,TOL)")
        return world.goals[0]
    goal = world.goal(given)
    if goal is None:
        raise InputError(f"world '{world.name}' has no goal '{given}' (it has: {names})")
    return goal


def _starts(world: World, args: argparse.Namespace, goal: Goal) -> NDArray[np.float64]:
    import numpy as np

    from ..runs.episodes import random_starts

    if args.random_starts:
        seed = np.random.SeedSequence(args.seed if args.seed is not None else 0)
        rng = np.random.default_rng(seed.spawn(1)[0])  # apart from the noise stream
        return random_starts(world, args.episodes, rng, goal, clearance=world.robot.radius,
                             goal_distance=START_GOAL_DISTANCE)
    names = ", ".join(p.name for p in world.starts) or "none"
    if args.start is None and len(world.starts) != 1:
        raise InputError(f"world '{world.name}' has start poses: {names}; name one with "
                         "--start, or use --random-starts")
    pose = world.starts[0] if args.start is None else world.start(args.start)
    if pose is None:
        raise InputError(f"world '{world.name}' has no start pose '{args.start}' (it has: "
                         f"{names})")
    return np.tile([pose.x, pose.y, pose.heading], (args.episodes, 1))


def _report(episodes: list[Episode], starts: NDArray[np.float64], about: dict[str, Any],
            as_json: bool) -> str:
    from ..runs.episodes import summarize

    results = [{"start": [round(float(v), 4) for v in start], **e.metrics()}
               for start, e in zip(starts, episodes, strict=True)]
    if as_json:
        body: dict[str, Any] = results[0] if len(results) == 1 else \
            {"results": results, "summary": summarize(episodes)}
        return json.dumps({**body, **{k: about[k] for k in ("controller", "world", "seed",
                                                          "limits", "definitions")}}, indent=2)
    lines = [_line(i, r) for i, r in enumerate(results, 1)]
    if len(results) > 1:
        s = summarize(episodes)
        lines.append(f"summary: {s['episodes']} episodes, {s['reached_goal']} reached the goal, "
                     f"{s['failed']} failed, {s['collided']} collided, {s['stalled']} stalled")
    return "\n".join(lines)


def _line(number: int, r: dict[str, Any]) -> str:
    outcome = {"reached": "reached the goal", "stalled": "stalled",
               "max_steps": "stopped at --max-steps"}[r["end"]]
    return (f"episode {number}: {outcome} after {r['steps']} steps, {r['path_length_m']:.2f} m, "
            f"{r['collisions']} collisions, {r['near_collisions']} near collisions, "
            f"{r['switches']} switches, min clearance {r['min_clearance_m']:.3f} m, "
            f"{r['cells_visited']} cells")

