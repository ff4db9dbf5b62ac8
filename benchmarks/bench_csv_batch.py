"""CSV batches end to end (issue 14, item 3): ``fuzzyengine infer --batch`` as a whole process
beside pyfuzzylite scoring the same rows in-process.

    python benchmarks/bench_csv_batch.py [--rows 100000 1000000] [--runs K] [--backends B...]
                                         [--json PATH]

Run in a virtualenv with pyfuzzylite 8 (it pins numpy < 2), e.g. ``python -m venv v && v/bin/pip
install -e '.[conformance,parquet]'``; without it only our side is timed.  Not part of the test
suite (tests/test_batch*.py check what the files hold).  The batch is the navigator's avoidance
behaviour (243 rules) on inputs uniform on [0.2, 1.8], written once per size as CSV (and, with
pyarrow, Parquet) in a temporary folder.  Ours: the median wall time of ``python -m
fuzzyengine.cli infer rulesets/navigator/avoidance.yaml --batch IN -o OUT --backend B`` in a
fresh process, start-up, reading and writing included, with each backend (numpy, and numba
where it imports: its compiled loops' start, numba's import and cache, counted) and, for CSV,
with the numbers read and printed by pyarrow (where it is installed: the ``parquet`` extra) and
by Python alone, as without it.  Theirs: the
median time of pyfuzzylite's ``engine.input_values = x; engine.process()`` on the same rows
already in memory (the FLL export of the behaviour, read by its FllImporter), nothing read or
written, up to ``--peer-rows`` rows.  Targets: 20x pyfuzzylite at 100,000 rows, >= 150,000
rows/s at 10^6.
"""

from __future__ import annotations

import argparse
import importlib.util
import itertools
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

from fuzzyengine.config.validation import load
from fuzzyengine.interop import export_ruleset

ROOT = Path(__file__).resolve().parent.parent
RULESET = ROOT / "rulesets" / "navigator" / "avoidance.yaml"


def write_inputs(folder: Path, rows: int) -> dict[str, Path]:
    """``rows`` uniform inputs of the avoidance behaviour as CSV (and Parquet with pyarrow)."""
    x = np.random.default_rng(14).uniform(0.2, 1.8, (rows, 5))
    files = {"csv": folder / f"in-{rows}.csv"}
    with files["csv"].open("w", encoding="utf-8") as out:
        out.write("d1,d2,d3,d4,d5\n")
        np.savetxt(out, x, delimiter=",", fmt="%.17g")
    if importlib.util.find_spec("pyarrow") is not None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        files["parquet"] = folder / f"in-{rows}.parquet"
        pq.write_table(pa.table({f"d{k + 1}": x[:, k] for k in range(5)}), files["parquet"])
    return files


PYTHON_NUMBERS = ("import sys; from fuzzyengine.commands import csv_numbers; "
                  "csv_numbers._arrow = lambda: None; from fuzzyengine.cli import main; "
                  "sys.exit(main(sys.argv[1:]))")
"""The command line's entry point with a CSV's numbers read and printed by Python alone, as
without pyarrow (the output is the same file)."""


def arrow_numbers() -> bool:
    """Whether this interpreter reads and prints a CSV batch's numbers with pyarrow."""
    from fuzzyengine.commands import csv_numbers

    return csv_numbers._arrow() is not None


def ours(source: Path, folder: Path, runs: int, backend: str, numbers: str) -> float:
    """Median wall seconds of the whole ``infer --batch`` process on ``source``, with bytecode
    as an installed package has it (:data:`systems.PROCESS_ENV`); ``numbers``: ``pyarrow`` (as
    installed) or ``python`` (:data:`PYTHON_NUMBERS`)."""
    target = folder / f"out{source.suffix}"
    entry = ["-m", "fuzzyengine.cli"] if numbers == "pyarrow" else ["-c", PYTHON_NUMBERS]
    seconds = []
    for _ in range(runs + 1):  # the first run writes the bytecode and the caches: not counted
        started = time.perf_counter()
        subprocess.run([sys.executable, *entry, "infer", str(RULESET),
                        "--batch", str(source), "-o", str(target), "--backend", backend],
                       check=True, cwd=ROOT, env=systems.PROCESS_ENV)
        seconds.append(time.perf_counter() - started)
    return statistics.median(seconds[1:])


def theirs(rows: int, runs: int) -> float | None:
    """Median seconds of pyfuzzylite scoring the same rows in memory; None without it."""
    if importlib.util.find_spec("fuzzylite") is None:
        return None
    import fuzzylite as fl

    engine = fl.FllImporter().from_string(export_ruleset(load(RULESET), "fll"))
    x = np.random.default_rng(14).uniform(0.2, 1.8, (rows, 5))
    seconds = []
    for _ in range(runs):
        started = time.perf_counter()
        engine.input_values = x
        engine.process()
        seconds.append(time.perf_counter() - started)
    return statistics.median(seconds)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rows", type=int, nargs="+", default=[100_000, 1_000_000])
    parser.add_argument("--runs", type=int, default=3, help="timed runs per configuration")
    parser.add_argument("--peer-rows", type=int, default=100_000,
                        help="time pyfuzzylite up to this many rows (10^6 take it minutes)")
    parser.add_argument("--backends", nargs="+", choices=["numpy", "numba"],
                        default=["numpy"] + (["numba"] if importlib.util.find_spec("numba")
                                             else []))
    parser.add_argument("--json", type=Path, help="also write the figures here")
    args = parser.parse_args()
    load_average = os.getloadavg()[0]
    print(f"load average {load_average:.2f} on {os.cpu_count()} CPUs; {RULESET.name}, "
          f"medians of {args.runs} runs")
    print(f"{'rows':>10} {'file':>8} {'numbers':>8} {'backend':>8} {'ours s':>8} "
          f"{'ours rows/s':>12} {'pyfuzzylite s':>14} {'ratio':>7}")
    results = []
    numbers = ["pyarrow", "python"] if arrow_numbers() else ["python"]
    with tempfile.TemporaryDirectory() as scratch:
        for rows in args.rows:
            files = write_inputs(Path(scratch), rows)
            reference = theirs(rows, args.runs) if rows <= args.peer_rows else None
            runs = [(kind, source, by, backend)
                    for (kind, source), backend in itertools.product(files.items(), args.backends)
                    for by in (numbers if kind == "csv" else ["pyarrow"])]
            for kind, source, by, backend in runs:
                seconds = ours(source, Path(scratch), args.runs, backend, by)
                ratio = "" if reference is None else f"{reference / seconds:7.1f}"
                shown = "" if reference is None else f"{reference:14.2f}"
                print(f"{rows:>10,} {kind:>8} {by:>8} {backend:>8} {seconds:8.2f} "
                      f"{rows / seconds:12,.0f} {shown:>14} {ratio:>7}", flush=True)
                results.append({"rows": rows, "file": kind, "numbers": by, "backend": backend,
                                "seconds": seconds, "rows_per_second": rows / seconds,
                                "pyfuzzylite_seconds": reference})
    if args.json:
        systems.write_json(args.json, {
            "command": "python benchmarks/bench_csv_batch.py --rows "
                       + " ".join(map(str, args.rows)) + " --backends " + " ".join(args.backends),
            "load_average": load_average, "runs": args.runs, "results": results})
    return 0


if __name__ == "__main__":
    sys.exit(main())
