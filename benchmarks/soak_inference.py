"""Soak test: a million inferences of the shipped navigator's avoidance behaviour, memory flat.

Run ``python benchmarks/soak_inference.py`` (not part of the test suite; ``--count N`` for a
shorter run).  The behaviour is loaded from ``rulesets/navigator`` as users load it and
evaluated on N input vectors drawn from a seeded generator (uniform over the universes), first
one at a time (``infer_one``, the simulator's per-step path), then in batches (``evaluate``).
Memory is reported as peak RSS (``resource.getrusage``) at the start and the end of each phase,
and as current RSS every tenth of a phase (``/proc/self/statm`` where there is one): a leak
would show as growth after the warm-up.  Outputs are checked finite, inside their universes,
and the same by both paths on a sample.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from fuzzyengine.compiler.tables import BehaviourTables
from fuzzyengine.config.validation import load
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.inference.evaluation import evaluate, infer_one

NAVIGATOR = Path(__file__).resolve().parent.parent / "rulesets" / "navigator" / "ruleset.yaml"
SEED = 20260613
CHUNK = 10_000
"""Input vectors drawn at a time (and the batch size of the batched phase)."""


def peak_rss_mb() -> float:
    """Peak resident set size of this process so far, in MB (ru_maxrss is KB on Linux)."""
    scale = 1 if sys.platform != "darwin" else 1 / 1024  # bytes on macOS
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * scale / 1024


def current_rss_mb() -> float | None:
    """Current resident set size in MB, where /proc tells it (else None)."""
    try:
        with open("/proc/self/statm", encoding="ascii") as statm:
            pages = int(statm.read().split()[1])
    except OSError:
        return None
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def inputs(rng: np.random.Generator, tables: BehaviourTables, count: int) -> np.ndarray:
    """``count`` input vectors uniform over the behaviour's universes."""
    low, high = tables.inputs.universes[:, 0], tables.inputs.universes[:, 1]
    return rng.uniform(low, high, size=(count, len(low)))


def check(tables: BehaviourTables, outputs: np.ndarray) -> None:
    """Outputs finite and inside their universes (a centroid is a mean of grid points)."""
    low = np.array([o.universe[0] for o in tables.outputs])
    high = np.array([o.universe[1] for o in tables.outputs])
    if not (np.isfinite(outputs).all() and (outputs >= low).all() and (outputs <= high).all()):
        raise SystemExit("soak: an output is not finite or leaves its universe")


def soak(name: str, tables: BehaviourTables, count: int,
         run: Callable[[np.ndarray], np.ndarray]) -> None:
    """Evaluate ``count`` vectors CHUNK at a time through ``run``; print time and memory."""
    rng = np.random.default_rng(SEED)
    run(inputs(rng, tables, min(CHUNK, count)))  # warm-up: caches, first allocations
    start_peak, start = peak_rss_mb(), time.perf_counter()
    samples = []
    done = 0
    while done < count:
        outputs = run(inputs(rng, tables, min(CHUNK, count - done)))
        check(tables, outputs)
        done += len(outputs)
        if done % max(count // 10, 1) < CHUNK:
            samples.append(current_rss_mb())
    seconds = time.perf_counter() - start
    print(f"{name}: {count:,} inferences in {seconds:.1f} s ({seconds / count * 1e6:.2f} us "
          f"each); peak RSS {start_peak:.1f} MB at the start, {peak_rss_mb():.1f} MB at the end")
    if all(s is not None for s in samples):
        print("  current RSS by tenths (MB): " + " ".join(f"{s:.1f}" for s in samples))


def main() -> None:
    """Parse options, load the navigator, run both phases."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=1_000_000, help="inferences per phase")
    args = parser.parse_args()
    print(f"peak RSS before loading: {peak_rss_mb():.1f} MB")
    tables = compile_ruleset(load(NAVIGATOR)).behaviour("avoidance")
    print(f"avoidance: {tables.n_rules} rules, inputs {', '.join(tables.input_names)}, outputs "
          f"{', '.join(tables.output_names)}; peak RSS after compiling: {peak_rss_mb():.1f} MB")
    sample = inputs(np.random.default_rng(SEED), tables, 1000)
    if not np.allclose(np.array([infer_one(tables, x) for x in sample]),
                       evaluate(tables, sample).outputs, rtol=0, atol=1e-12):
        raise SystemExit("soak: the single-sample and batch paths disagree")
    soak("single", tables, args.count,
         lambda xs: np.array([infer_one(tables, x) for x in xs]))
    soak(f"batches of {CHUNK:,}", tables, args.count, lambda xs: evaluate(tables, xs).outputs)


if __name__ == "__main__":
    main()
