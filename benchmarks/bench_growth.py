"""How fuzzyengine's cost grows with rules, inputs and batch size, beside pyfuzzylite where cheap.

Run ``python benchmarks/bench_growth.py`` (not part of the test suite; ``--quick`` for fewer
repeats, ``--wall`` for wall time instead of CPU time, ``--json PATH`` to also write the
figures, e.g. ``docs/performance/growth.json``, which docs/performance.md renders and
``tools/performance_page.py plot`` draws).

- Rules and inputs: full grid rule bases of 2..6 inputs x 3..5 terms (:func:`systems.grid`, 9 to
  15,625 rules): compile time, seconds per single evaluation and rows/s in batches of 10,000.
  At most two terms of an input overlap, so a row fires at most 2^inputs rules however many
  terms there are: the terms grow the table, the inputs grow the work per row.
- Batch size: rows/s on batches of 1 to 100,000 rows of the 243-rule avoidance and the 28-rule
  goal systems (a small batch is timed over enough calls to make 10,000 rows).

pyfuzzylite (if it imports) runs beside on the rule bases of at most ``PEER_RULES`` rules and
the batches it takes at most ``PEER_SECONDS`` to evaluate; its outputs are checked equal to
ours in ``bench_inference.py``, not here.
Figures are medians of repeats; the ratios are computed from the same run.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import systems
from bench_inference import BATCH, Clock, Fuzzylite, Ours, mean_fired, per_call, rows_per_second

from fuzzyengine.compiler.behaviour import compile_behaviour

INPUTS, TERMS = range(2, 7), range(3, 6)
SIZES = (1, 10, 100, 1_000, 10_000, 100_000)
PEER_RULES, PEER_SECONDS = 300, 2.0
TIMING = 0.2  # seconds: a small batch is timed over as many calls as take about this long


def calls_for(run: Callable[[np.ndarray], object], xs: np.ndarray, clock: Clock) -> tuple[int, float]:
    """How many calls of ``run`` on ``xs`` take about ``TIMING`` seconds, and one call's time."""
    start = clock()
    run(xs)
    once = clock() - start
    return max(1, int(TIMING / max(once, 1e-7))), once


def grid_point(inputs: int, terms: int, repeats: int, clock: Clock, peer: bool) -> dict[str, Any]:
    """One grid rule base's figures (pyfuzzylite's too if ``peer`` and cheap enough)."""
    system = systems.grid(inputs, terms)
    rules = len(system.cells)
    model = systems.behaviour(system)
    ours = Ours(system)
    xs = systems.sample_inputs(system, BATCH, seed=14)
    point: dict[str, Any] = {
        "inputs": inputs, "terms": terms, "rules": rules,
        "fired": mean_fired(ours, xs[:2000]),
        "compile": systems.median_time(lambda: compile_behaviour(model), 1 if rules > 1000 else repeats,
                                       clock),
        "single": per_call(ours.single, xs[:500], repeats, clock),
        "batched": rows_per_second(ours.batch, xs, repeats, clock),
        "pyfuzzylite": None}
    if peer and rules <= PEER_RULES:
        theirs = Fuzzylite(system)
        point["pyfuzzylite"] = {"single": per_call(theirs.single, xs[:10], repeats, clock),
                                "batched": rows_per_second(theirs.batch, xs, repeats, clock)}
        point["pyfuzzylite"]["batched_x"] = point["batched"] / point["pyfuzzylite"]["batched"]
    return point


def batch_sizes(system: systems.System, repeats: int, clock: Clock, peer: bool) -> dict[str, Any]:
    """Rows/s of ``system`` per batch size (pyfuzzylite's too if ``peer`` and cheap enough)."""
    xs = systems.sample_inputs(system, max(SIZES), seed=15)
    ours = Ours(system)
    theirs = Fuzzylite(system) if peer else None
    sizes = []
    for n in SIZES:
        calls, _ = calls_for(ours.batch, xs[:n], clock)
        size: dict[str, Any] = {"rows": n, "fuzzyengine": rows_per_second(ours.batch, xs[:n], repeats,
                                                                          clock, calls),
                                "pyfuzzylite": None}
        if theirs is not None:
            calls, once = calls_for(theirs.batch, xs[:n], clock)
            if once <= PEER_SECONDS:
                size["pyfuzzylite"] = rows_per_second(theirs.batch, xs[:n], repeats, clock, calls)
                size["batched_x"] = size["fuzzyengine"] / size["pyfuzzylite"]
        sizes.append(size)
        print(f"  {system.name:10} {n:>7,} rows: {size['fuzzyengine']:>12,.0f} rows/s"
              + (f", pyfuzzylite {size['pyfuzzylite']:>10,.0f}" if size["pyfuzzylite"] else ""),
              flush=True)
    return {"system": system.name, "rules": len(system.cells), "sizes": sizes}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--no-peers", action="store_true", help="time fuzzyengine only")
    parser.add_argument("--wall", action="store_true", help="wall time (default: CPU time)")
    parser.add_argument("--json", type=Path, help="also write the figures here (docs/performance/)")
    args = parser.parse_args()
    clock = time.perf_counter if args.wall else time.process_time
    repeats = 3 if args.quick else 7
    peer = not args.no_peers and importlib.util.find_spec("fuzzylite") is not None
    warnings.simplefilter("ignore")
    print(f"{'inputs':>6} {'terms':>5} {'rules':>7} {'fired':>6} {'compile ms':>10} {'single us':>9} "
          f"{'rows/s':>11} {'pyfuzzylite':>11}")
    grid = []
    for inputs in INPUTS:
        for terms in TERMS:
            p = grid_point(inputs, terms, repeats, clock, peer)
            grid.append(p)
            theirs = f"{p['pyfuzzylite']['batched']:>11,.0f}" if p["pyfuzzylite"] else ""
            print(f"{inputs:>6} {terms:>5} {p['rules']:>7,} {p['fired']:>6.1f} "
                  f"{p['compile'] * 1e3:>10.1f} {p['single'] * 1e6:>9.1f} {p['batched']:>11,.0f} "
                  f"{theirs}", flush=True)
    batches = [batch_sizes(system, repeats, clock, peer) for system in (systems.avoidance(), systems.goal())]
    if args.json:
        flags = [f for f, on in (("--quick", args.quick), ("--no-peers", args.no_peers),
                                 ("--wall", args.wall)) if on]
        systems.write_json(args.json, {
            "command": " ".join(["python benchmarks/bench_growth.py", *flags]),
            "clock": "wall" if args.wall else "cpu", "batch": BATCH,
            "units": {"single": "seconds per evaluation", "batched": "rows per second",
                      "compile": "seconds"},
            "grid": grid, "batch_sizes": batches})


if __name__ == "__main__":
    main()
