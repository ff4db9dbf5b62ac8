"""Batch scoring on a Dask cluster: rows/s in this process and on local clusters of 1 and 2
workers (issue 15, item 6), each a whole ``fuzzyengine infer --batch`` process.

    python benchmarks/bench_scaling.py [--rows N] [--runs K] [--json PATH]

Not part of the test suite (tests/test_cluster.py checks the outputs are the same).  The
batch is a Parquet file of ``--rows`` uniform inputs of the navigator's avoidance behaviour
(243 rules), written once into a temporary folder; each configuration runs ``--runs`` times
and the median wall time counts (a cluster's start-up included: it is what a user waits for).
Wall time, not CPU time: the work happens in other processes.  On a machine with fewer free
cores than workers, the workers share them.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import systems

ROOT = Path(__file__).resolve().parent.parent
RULESET = ROOT / "rulesets" / "navigator" / "avoidance.yaml"
CONFIGURATIONS = {"this process": [], "LocalCluster, 1 worker": ["--workers", "1"],
                  "LocalCluster, 2 workers": ["--workers", "2"]}


def write_batch(path: Path, rows: int) -> None:
    """``rows`` uniform inputs of the avoidance behaviour as Parquet, in row groups of 65,536."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from fuzzyengine import compile_ruleset, load

    tables = compile_ruleset(load(RULESET)).behaviour()
    x = np.random.default_rng(41).uniform(tables.inputs.universes[:, 0],
                                          tables.inputs.universes[:, 1],
                                          (rows, len(tables.input_names)))
    pq.write_table(pa.table({n: x[:, k] for k, n in enumerate(tables.input_names)}), path,
                   row_group_size=65_536)


def timed(command: list[str]) -> float:
    """Wall seconds of one run of ``command``."""
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rows", type=int, default=1_000_000, help="rows in the batch")
    parser.add_argument("--runs", type=int, default=3, help="runs of each configuration")
    parser.add_argument("--json", type=Path, help="also write the figures here (docs/performance/)")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print(f"load average {load:.2f} on {os.cpu_count()} CPUs; {args.rows:,} rows, "
          f"{args.runs} runs each, median wall time of the whole process")
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        batch = Path(folder) / "batch.parquet"
        write_batch(batch, args.rows)
        for label, options in CONFIGURATIONS.items():
            command = [sys.executable, "-m", "fuzzyengine.cli", "infer", str(RULESET), "--batch",
                       str(batch), "-o", str(Path(folder) / "out.parquet"), *options]
            seconds = statistics.median(timed(command) for _ in range(args.runs))
            rows.append({"configuration": label, "seconds": seconds,
                         "rows_per_second": args.rows / seconds})
            print(f"{label:<26} {seconds:7.2f} s {args.rows / seconds:>12,.0f} rows/s", flush=True)
    if args.json:
        systems.write_json(args.json, {"command": "python benchmarks/bench_scaling.py",
                                       "rows": args.rows, "runs": args.runs,
                                       "load_average": load, "configurations": rows})


if __name__ == "__main__":
    main()
