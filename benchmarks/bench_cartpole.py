"""Barto, Sutton & Anderson's (1983) cart-pole, learned with rulesets/cartpole: the classic result.

Runs ``--sets`` sets of 10 runs; each set is 10 agents stepping together (one batched loop), a
run being up to 100 trials, ending early when a trial balances the pole for 100,000 steps
(Sutton & Anderson's pole.c protocol, declared in worlds/cartpole.yaml).  Reports, per set, how
many runs reached 100,000 steps, the median trial length over the first 10 trials, the wall
time, and the mean log10 trial length per trial over all runs (their Fig. 4).

Reference (an independent re-implementation run on this machine): 6, 6 and 8 of 10 runs reached
100,000 steps within 100 trials (20 of 30), with medians of 17-50 steps over the first 10 trials.

    python benchmarks/bench_cartpole.py [--sets 3] [--seed 0] [--csv out.csv]
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

from fuzzyengine.learning.loop import prepare, run
from fuzzyengine.learning.session import Session, TrialRecord

ROOT = Path(__file__).resolve().parent.parent
RULESET = ROOT / "rulesets" / "cartpole" / "cartpole.yaml"
WORLD = ROOT / "worlds" / "cartpole.yaml"
RUNS, TRIALS = 10, 100


def run_set(seed: int) -> tuple[list[TrialRecord], float]:
    """One set of RUNS runs as RUNS agents of one batched loop; its records and wall time."""
    context = prepare(RULESET, WORLD, seed)
    assert context.world.max_steps is not None
    session = Session.start(context, range(RUNS))
    start = time.perf_counter()
    records = run(context, session, TRIALS)
    return records, time.perf_counter() - start


def summary(records: list[TrialRecord], cap: int) -> tuple[int, float]:
    """(runs that reached ``cap`` steps, median trial length over their first 10 trials)."""
    solved = {r.agent for r in records if not r.failed and r.steps >= cap}
    first = [r.steps for r in records if r.trial <= 10]
    return len(solved), float(np.median(first))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sets", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0, help="seed of the first set")
    parser.add_argument("--csv", type=Path, help="write every trial record here")
    args = parser.parse_args(argv)
    everything: list[tuple[int, TrialRecord]] = []
    total_solved = 0
    for k in range(args.sets):
        records, seconds = run_set(args.seed + k)
        solved, median = summary(records, 100_000)
        total_solved += solved
        steps = max(r.total_steps for r in records)
        print(f"set {k} (seed {args.seed + k}): {solved}/{RUNS} runs reached 100,000 steps; "
              f"median of the first 10 trials {median:g} steps; {seconds:.1f} s "
              f"({seconds / steps * 1e6:.0f} us per batched step, {steps} steps)", flush=True)
        everything += [(args.seed + k, r) for r in records]
    print(f"all: {total_solved}/{RUNS * args.sets} runs reached 100,000 steps "
          f"(reference: 20/30; target 15-25)")
    curve = [np.mean([np.log10(r.steps) for _, r in everything if r.trial == t] or [np.nan])
             for t in range(1, TRIALS + 1)]
    print("mean log10(steps) per trial (runs still going):",
          " ".join(f"{c:.2f}" for c in curve[::5]), "(every 5th trial)")
    if args.csv:
        with args.csv.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["seed", "agent", "trial", "steps", "failed", "total_steps"])
            writer.writerows([s, r.agent, r.trial, r.steps, int(r.failed), r.total_steps]
                             for s, r in everything)
    return 0


if __name__ == "__main__":
    sys.exit(main())
