"""Start-up of the command line (issue 14, item 2), each command run in a fresh process.

    python benchmarks/bench_startup.py [--runs N] [--no-peers] [--json PATH]

Not part of the test suite: tests/test_startup.py asserts which modules ``import
fuzzyengine.cli`` leaves unloaded (by name), never a time, which depends on the machine and its
load.  Targets, on a quiet machine: ``fuzzyengine --help`` <= 0.3 s, ``validate`` of the tipper
<= 0.5 s, ``validate rulesets worlds`` <= 2 s.

Figures are medians over the runs of the wall time of each process, with the CPU time of the
process beside it (user + system, from ``wait4``): on a loaded machine the wall time waits for
a CPU, the CPU time much less.  The first run of each command is not counted (it may write
lark's parser cache, ``~/.cache/fuzzyengine``, and the bytecode: the runs have bytecode as an
installed package does, even under PYTHONDONTWRITEBYTECODE).  pyfuzzylite's import time is
given for reference when it is installed (``--no-peers``: not).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import systems

ROOT = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-c", "import sys; from fuzzyengine.cli import main; sys.exit(main())"]
"""What the ``fuzzyengine`` console script runs, with this checkout's package (PYTHONPATH)."""
TARGETS = {"fuzzyengine --help": 0.3, "fuzzyengine validate rulesets/examples/tipper.yaml": 0.5,
           "fuzzyengine validate rulesets worlds": 2.0}
"""Wall seconds on a quiet machine (issue 14, item 2)."""
COMMANDS = {
    "fuzzyengine --help": [*CLI, "--help"],
    "fuzzyengine validate rulesets/examples/tipper.yaml": [*CLI, "validate",
                                                           "rulesets/examples/tipper.yaml"],
    "fuzzyengine validate rulesets worlds": [*CLI, "validate", "rulesets", "worlds"],
    "python -c pass (the interpreter alone)": [sys.executable, "-c", "pass"],
}
PEERS = {"python -c 'import fuzzylite' (pyfuzzylite)": ("fuzzylite",
                                                        [sys.executable, "-c", "import fuzzylite"])}


def timed(command: list[str]) -> tuple[float, float]:
    """(wall, CPU) seconds of one run of ``command`` in ROOT, its output discarded."""
    start = time.perf_counter()
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, env=systems.PROCESS_ENV)
    _, status, usage = os.wait4(process.pid, 0)
    wall = time.perf_counter() - start
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode not in (0, 1):  # 1: the configs hold an error, still a full run
        raise SystemExit(f"{' '.join(command)} exited {process.returncode}")
    return wall, usage.ru_utime + usage.ru_stime


def measure(label: str, command: list[str], runs: int) -> dict[str, Any]:
    """Print and return the median wall and CPU seconds of ``runs`` runs of ``command``."""
    timed(command)  # warm: bytecode and lark's cache written, files in the page cache
    walls, cpus = zip(*(timed(command) for _ in range(runs)), strict=True)
    wall, cpu = statistics.median(walls), statistics.median(cpus)
    print(f"{label:<58} wall {wall:6.3f} s   cpu {cpu:6.3f} s   ({runs} runs)")
    return {"command": label, "wall": wall, "cpu": cpu, "runs": runs,
            "target": TARGETS.get(label)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=7, help="runs of each command (default 7)")
    parser.add_argument("--no-peers", action="store_true", help="skip pyfuzzylite")
    parser.add_argument("--json", type=Path, help="also write the figures here (docs/performance/)")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print(f"load average {load:.2f} on {os.cpu_count()} CPUs; Python {sys.version.split()[0]}")
    rows = [measure(label, command, args.runs) for label, command in COMMANDS.items()]
    for label, (module, command) in PEERS.items():
        if args.no_peers:
            continue
        if importlib.util.find_spec(module) is None:
            print(f"{label:<58} not installed (pip install pyfuzzylite)")
        else:
            rows.append(measure(label, command, args.runs))
    if args.json:
        systems.write_json(args.json, {
            "command": "python benchmarks/bench_startup.py" + (" --no-peers" if args.no_peers else ""),
            "load_average": load, "commands": rows})


if __name__ == "__main__":
    main()
