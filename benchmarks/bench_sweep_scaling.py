"""A declared sweep on one and two workers: rulesets/navigator/sweep.yaml (5 seeds x 4 variants,
20 tasks), each a whole ``fuzzyengine sweep`` process (issue 15, item 6).

    python benchmarks/bench_sweep_scaling.py [--runs K] [--json PATH]

Not part of the test suite (tests/test_sweep.py checks the results are the same everywhere).
Each configuration runs ``--runs`` times into a fresh folder and the median wall time counts (a
cluster's start-up included: it is what a user waits for); the speed-up is over one process.
The task files of every run are compared with the first's: the numbers must not depend on
where the tasks ran.  Wall time, not CPU time: the work happens in other processes.  On a
machine with fewer free cores than workers, the workers share them (the load average is
recorded).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import systems

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "rulesets" / "navigator" / "sweep.yaml"
CONFIGURATIONS = {"this process": [], "2 local processes (--jobs 2)": ["--jobs", "2"],
                  "LocalCluster, 1 worker": ["--workers", "1"],
                  "LocalCluster, 2 workers": ["--workers", "2"]}


def task_metrics(out: Path) -> dict[str, object]:
    """Every task file's metrics, by its path (the timings are the run's, left out)."""
    return {str(p.relative_to(out)): json.loads(p.read_text())["metrics"]
            for p in sorted(out.glob("tasks/**/*.json"))}


def timed(options: list[str], out: Path) -> float:
    """Wall seconds of one sweep into ``out``."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "fuzzyengine.cli", "sweep", str(SPEC), "--out",
                    str(out), "--quiet", *options], check=True, stdout=subprocess.DEVNULL,
                   cwd=ROOT)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=1, help="runs of each configuration")
    parser.add_argument("--json", type=Path, help="also write the figures here (docs/performance/)")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print(f"load average {load:.2f} on {os.cpu_count()} CPUs; {SPEC.relative_to(ROOT)}, "
          f"{args.runs} run(s) each, median wall time of the whole process")
    rows, reference = [], None
    with tempfile.TemporaryDirectory() as folder:
        for label, options in CONFIGURATIONS.items():
            times = []
            for run in range(args.runs):
                out = Path(folder) / f"{len(rows)}-{run}"
                times.append(timed(options, out))
                metrics = task_metrics(out)
                reference = reference or metrics
                assert metrics == reference, f"{label}: other numbers than the first run's"
            seconds = statistics.median(times)
            here = rows[0]["seconds"] if rows else seconds
            rows.append({"configuration": label, "seconds": seconds, "speedup": here / seconds})
            print(f"{label:<30} {seconds:7.1f} s  x{here / seconds:5.2f}", flush=True)
    assert reference is not None and len(reference) == 20
    if args.json:
        systems.write_json(args.json, {"command": "python benchmarks/bench_sweep_scaling.py",
                                       "spec": str(SPEC.relative_to(ROOT)), "tasks": len(reference),
                                       "runs": args.runs, "load_average": load,
                                       "load_average_after": os.getloadavg()[0],
                                       "configurations": rows})


if __name__ == "__main__":
    main()
