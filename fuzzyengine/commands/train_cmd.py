"""``fuzzyengine train RULESET --out DIR``: learn rule bases by reinforcement, resumably.

A ruleset with a ``training:`` section trains each declared behaviour in its declared world
and protocol (:func:`fuzzyengine.learning.declared.train_declared`); ``--world`` replaces the
world of ``--behaviour`` (without it, of the first declared behaviour), ``--steps`` the step
budget of continuing protocols, ``--trials`` the trials per start of episodic ones.  A ruleset
without one (or a ``--behaviour`` it does not declare) trains in ``--world``, a world that
declares its own trial protocol, e.g. the cart-pole, for ``--trials`` trials
(:func:`fuzzyengine.learning.train.train`).  Running the same command again resumes from the
checkpoints in DIR.  Progress goes to stderr every few seconds (``--quiet``: none); the files
written are listed on stdout.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ._common import ruleset_file

if TYPE_CHECKING:
    from ..learning.session import Context, Session, TrialRecord
    from ..learning.train import Limits

PROGRESS_SECONDS = 3.0
"""Seconds between progress lines."""


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``train`` sub-command."""
    parser = subparsers.add_parser(
        "train", help="learn rule bases by reinforcement in a world (resumable)",
        description="Train the learning behaviours of a ruleset; resume from DIR's checkpoints.")
    parser.add_argument("ruleset", metavar="RULESET", help="a ruleset YAML file or folder")
    parser.add_argument("--world", metavar="WORLD",
                        help="the world file (replaces the declared world of --behaviour, or of "
                             "the first declared behaviour; required without a training section)")
    parser.add_argument("--steps", type=_positive, metavar="N",
                        help="step budget of continuing protocols (robot worlds)")
    parser.add_argument("--trials", type=_positive, metavar="N",
                        help="trials per start (episodic protocols), or trials in all (a world "
                             "with its own protocol, e.g. the cart-pole)")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="the seed of every random draw (default 0)")
    parser.add_argument("--behaviour", metavar="NAME", help="train only this behaviour")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="folder for checkpoints, learned.yaml and metrics")
    parser.add_argument("--checkpoint-every", type=_positive, default=2000, metavar="N",
                        help="save a checkpoint every N steps (default 2000)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.set_defaults(handler=run)


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, found '{text}'") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, found {value}")
    return value


def run(args: argparse.Namespace) -> int:
    """Train as declared (or in ``--world``), then list the files written."""
    from ..learning.declared import declared_trainings, train_declared
    from ..learning.train import train

    path = ruleset_file(args.ruleset)
    declared = [t.behaviour for t in declared_trainings(path)]
    monitor = None if args.quiet else Progress()
    if declared and (args.behaviour is None or args.behaviour in declared):
        files: Sequence[Path] = train_declared(
            path, args.out, args.seed, behaviour=args.behaviour, world=args.world,
            steps=args.steps, trials=args.trials, monitor=monitor,
            checkpoint_every=args.checkpoint_every).files
    elif args.world is None or args.trials is None and args.steps is None:
        what = (f"behaviour '{args.behaviour}' has no declared training (the ruleset "
                f"trains {', '.join(declared)})" if declared
                else "the ruleset declares no training")
        print(f"fuzzyengine train: error: {what}: give --world and --trials (or --steps)",
              file=sys.stderr)
        return 2
    else:
        files = train(path, args.world, args.trials or 2**62, args.seed, args.out,
                      behaviour=args.behaviour, checkpoint_every=args.checkpoint_every,
                      steps=args.steps, monitor=monitor).files
    if monitor is not None:
        monitor.finish()
    for file in files:
        print(file)
    return 0


class Progress:
    """Prints a line to stderr every :data:`PROGRESS_SECONDS` and when a behaviour is done:
    the behaviour, steps done (and the budget), the rate, failures and other trial ends so
    far, and the time left."""

    def __init__(self) -> None:
        self.started = self.printed = time.monotonic()
        self.first: dict[str, tuple[float, int, int]] = {}

    def __call__(self, context: Context, session: Session, records: Sequence[TrialRecord],
                 limits: Limits) -> None:
        now = time.monotonic()
        steps = int(session.counters["total_steps"].sum())
        trials = int(session.counters["trials"].sum())
        name = context.behaviour.name
        since, steps0, trials0 = self.first.setdefault(name, (now, steps, trials))
        counters = session.counters
        complete = bool((counters["trials"] >= limits.trials).all() or (
            limits.steps is not None and (counters["total_steps"] >= limits.steps).all()))
        if now - self.printed < PROGRESS_SECONDS and not complete:
            return
        self.printed = now
        rate = (steps - steps0) / max(now - since, 1e-9)
        failures = sum(r.failed for r in records)
        causes = sorted({r.cause for r in records if not r.failed and r.cause})
        others = "".join(f", {sum(r.cause == c for r in records)} {c}" for c in causes)
        if limits.steps is not None:
            budget = f"{steps:,}/{limits.steps:,} steps"
            left = (limits.steps - steps) / rate if rate > 0 else None
        else:
            budget = f"trial {trials}/{limits.trials}, {steps:,} steps"
            done = trials - trials0
            left = (limits.trials - trials) * (now - since) / done if done else None
        eta = f"{left:.0f} s" if left is not None else "?"
        print(f"train {name}: {budget}, {rate:,.0f} steps/s, {failures} failures{others}, "
              f"ETA {eta}", file=sys.stderr, flush=True)

    def finish(self) -> None:
        """Print the total time."""
        print(f"trained in {time.monotonic() - self.started:.1f} s", file=sys.stderr)
