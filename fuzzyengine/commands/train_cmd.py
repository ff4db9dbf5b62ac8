"""``fuzzyengine train RULESET --out DIR``: learn rule bases by reinforcement, resumably.

One call of :func:`fuzzyengine.training.train.train`.  A ruleset with a ``training:`` section
trains each declared behaviour in its declared world and protocol; ``--world`` replaces the
world of ``--behaviour`` (without it, of the first declared behaviour), ``--steps`` the step
budget of continuing protocols, ``--trials`` the trials per start of episodic ones.  A ruleset
without one (or a ``--behaviour`` it does not declare) trains in ``--world``, a world that
declares its own trials, e.g. the cart-pole, for ``--trials`` trials (or ``--steps`` steps).
Running the same command again resumes from the checkpoints in DIR.  ``--seeds 0-9`` (or
``0,3,5``) trains those seeds as the agents of one batch, each into ``DIR/seed-S`` with exactly
the files ``--seed S --out DIR/seed-S`` writes (:func:`~fuzzyengine.training.train.train`).
Progress goes to stderr (``--quiet``: none), one bar per behaviour on a terminal, a line every
few seconds elsewhere (:mod:`fuzzyengine.progress`); at the end, a summary line per behaviour
(per seed and behaviour with ``--seeds``; with ``--quiet`` too) and a warning where learning
did not take (:mod:`fuzzyengine.training.summary`); the files written are listed on stdout.
Ctrl-C (SIGINT) or SIGTERM saves a checkpoint at the current step (each seed's), says where,
and exits with 128 + the signal's number (130 for Ctrl-C, 143 for SIGTERM).
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..progress import Progress
from ._common import positive_int, ruleset_file, seed_list, seed_number

if TYPE_CHECKING:
    from ..learning.session import Context, Session, TrialRecord
    from ..training.resumable import TrialLimits
    from ..training.train import TrainingResult


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``train`` sub-command."""
    parser = subparsers.add_parser(
        "train", help="learn rule bases by reinforcement in a world (resumable)",
        description="Train the learning behaviours of a ruleset; resume from DIR's checkpoints.")
    parser.add_argument("ruleset", metavar="RULESET", help="a ruleset YAML file or folder")
    parser.add_argument("--world", metavar="WORLD",
                        help="the world file (replaces the declared world of --behaviour, or of "
                             "the first declared behaviour; required without a training section)")
    parser.add_argument("--steps", type=positive_int, metavar="N",
                        help="step budget of continuing protocols (robot worlds)")
    parser.add_argument("--trials", type=positive_int, metavar="N",
                        help="trials per start (episodic protocols), or trials in all (a world "
                             "with its own protocol, e.g. the cart-pole)")
    seeding = parser.add_mutually_exclusive_group()
    seeding.add_argument("--seed", type=seed_number, metavar="S",
                         help="the seed of every random draw (default 0)")
    seeding.add_argument("--seeds", type=seed_list, metavar="LIST",
                         help="several seeds, e.g. 0-9 or 0,3,5, trained in one batch; each "
                              "into DIR/seed-S, with the files --seed S writes there")
    parser.add_argument("--behaviour", metavar="NAME", help="train only this behaviour")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="folder for checkpoints, learned.yaml and metrics")
    parser.add_argument("--checkpoint-every", type=positive_int, default=2000, metavar="N",
                        help="save a checkpoint every N steps (default 2000)")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress lines (the summary per behaviour is still printed)")
    parser.set_defaults(handler=handle_train)


def handle_train(args: argparse.Namespace) -> int:
    """Train as declared (or in ``--world``), then list the files written."""
    from ..training.resumable import TrainingInterrupted
    from ..training.summary import summarize

    monitor = None if args.quiet else TrainingProgress()
    try:
        result = _train(args, monitor)
    except TrainingInterrupted as stop:
        if monitor is not None:
            monitor.close()
        print(f"fuzzyengine train: stopped by {signal.Signals(stop.signal_number).name} after "
              f"{stop.steps:,} steps; {stop.saved}; run the same command again to resume",
              file=sys.stderr)
        return 128 + stop.signal_number
    if result is None:
        return 2
    if monitor is not None:
        monitor.finish()
    for trained in result.trained:
        summary = summarize(trained)
        seed = f"seed {trained.context.seed}: " if args.seeds is not None else ""
        print(f"{seed}{summary.line}", file=sys.stderr)
        if summary.warning is not None:
            print(f"fuzzyengine train: warning: {seed}{summary.warning}", file=sys.stderr)
    for file in result.files:
        print(file)
    return 0


def _train(args: argparse.Namespace, monitor: TrainingProgress | None
           ) -> TrainingResult | None:
    """Train; the result, or None (after saying why) if the arguments do not say how."""
    from ..training.train import TrainingRequestError, train

    try:
        return train(ruleset_file(args.ruleset), args.out, args.seed, seeds=args.seeds,
                     behaviour=args.behaviour, world=args.world, steps=args.steps,
                     trials=args.trials, monitor=monitor, checkpoint_every=args.checkpoint_every)
    except TrainingRequestError as exc:
        print(f"fuzzyengine train: error: {exc} (--world, --trials, --steps)", file=sys.stderr)
        return None


class TrainingProgress:
    """A training monitor showing one :class:`~fuzzyengine.progress.Progress` per behaviour:
    steps of the budget (or trials of the total, without one), with the failures and other
    trial ends so far, on stderr; and the total time at the end."""

    def __init__(self) -> None:
        self.started = time.monotonic()
        self.behaviour: str | None = None
        self.progress: Progress | None = None

    def __call__(self, context: Context, session: Session, records: Sequence[TrialRecord],
                 limits: TrialLimits) -> None:
        """Show the run so far (the monitor of :func:`~fuzzyengine.training.train.train`)."""
        agents = len(session.agents)
        by_steps = limits.steps is not None
        if context.behaviour.name != self.behaviour or self.progress is None:
            self.close()
            self.behaviour = context.behaviour.name
            total = (limits.steps if limits.steps is not None else limits.trials) * agents
            self.progress = Progress(f"train {self.behaviour}", total,
                                     "steps" if by_steps else "trials")
        steps = int(session.counters["total_steps"].sum())
        ends: dict[str, int] = {"failures": 0}
        for record in records:
            cause = "failures" if record.failed else record.cause
            if cause:
                ends[cause] = ends.get(cause, 0) + 1
        if by_steps:
            self.progress.update(steps, **ends)
        else:
            self.progress.update(int(session.counters["trials"].sum()), steps=steps, **ends)

    def close(self) -> None:
        """End the current behaviour's progress."""
        if self.progress is not None:
            self.progress.close()
            self.progress = None

    def finish(self) -> None:
        """End the last behaviour's progress and print the total time."""
        self.close()
        print(f"trained in {time.monotonic() - self.started:.1f} s", file=sys.stderr)
