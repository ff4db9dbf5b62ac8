"""Soak test: a million training steps of the cart-pole, memory flat (issue 8, item 6).

Run ``nice python benchmarks/soak_training.py`` (not part of the test suite; ``--steps N`` for
a shorter run).  The Barto-Sutton-Anderson cart-pole (``rulesets/cartpole`` in
``worlds/cartpole.yaml``) trains as ``fuzzyengine train`` trains it, through
:func:`fuzzyengine.training.resumable.train` with checkpoints, metrics.jsonl and the divergence
check, for a budget of N steps; a trial that balances for the world's 100,000 steps is cut
and the run goes on (``stop_at_max_steps`` off), so all N steps are trained.  Memory is
reported as peak RSS at the start and the end and as current RSS at every tenth of the run
(:mod:`soak_inference`'s readings): a leak would show as growth after the first tenth.  What
does grow, by design, is the list of trial records (a few hundred here), which checkpoints
keep.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from soak_inference import current_rss_mb, peak_rss_mb

from fuzzyengine.learning.session import Context, Session, TrialRecord
from fuzzyengine.training.resumable import TrialLimits
from fuzzyengine.training.train import train
from fuzzyengine.training.worlds import load_training_world

ROOT = Path(__file__).resolve().parent.parent
RULESET = ROOT / "rulesets" / "cartpole" / "cartpole.yaml"
WORLD = ROOT / "worlds" / "cartpole.yaml"
SEED = 0


class Readings:
    """A training monitor noting steps, time and memory at every tenth of the budget."""

    def __init__(self, budget: int) -> None:
        self.budget, self.started = budget, time.perf_counter()
        self.rows: list[tuple[int, int, float, float | None, float]] = []

    def __call__(self, context: Context, session: Session, records: Sequence[TrialRecord],
                 limits: TrialLimits) -> None:
        steps = int(session.counters["total_steps"].sum())
        if steps >= (len(self.rows) + 1) * self.budget // 10:
            self.rows.append((steps, len(records), time.perf_counter() - self.started,
                              current_rss_mb(), peak_rss_mb()))
            print(f"  {steps:>9,} steps, {len(records):>4} trials, "
                  f"{self.rows[-1][2]:7.1f} s, RSS {_mb(self.rows[-1][3])}, "
                  f"peak {self.rows[-1][4]:.1f} MB", flush=True)


def _mb(value: float | None) -> str:
    return "?" if value is None else f"{value:.1f} MB"


def main() -> None:
    """Parse options, train, print the readings."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000, help="the step budget")
    parser.add_argument("--checkpoint-every", type=int, default=10_000, metavar="N",
                        help="batched steps between checkpoints (default 10,000)")
    args = parser.parse_args()
    world = replace(load_training_world(WORLD), stop_at_max_steps=False)
    print(f"peak RSS at the start: {peak_rss_mb():.1f} MB (current {_mb(current_rss_mb())})")
    readings = Readings(args.steps)
    with tempfile.TemporaryDirectory(prefix="soak-training-") as out:
        started = time.perf_counter()
        result = train(RULESET, out, SEED, world=world, steps=args.steps,
                       checkpoint_every=args.checkpoint_every, monitor=readings)
        seconds = time.perf_counter() - started
        jsonl = sum(1 for _ in (Path(out) / "metrics.jsonl").open(encoding="utf-8"))
    records = result.trained[0].records
    longest = max((r.steps for r in records), default=0)
    print(f"{args.steps:,} steps in {seconds:.1f} s ({args.steps / seconds:,.0f} steps/s); "
          f"{len(records)} trials ({sum(r.failed for r in records)} failures, longest "
          f"{longest:,} steps), {jsonl} metrics.jsonl rows; peak RSS at the end: "
          f"{peak_rss_mb():.1f} MB (current {_mb(current_rss_mb())})")
    if jsonl != len(records):
        raise SystemExit("soak: metrics.jsonl does not hold one row per trial")


if __name__ == "__main__":
    main()
