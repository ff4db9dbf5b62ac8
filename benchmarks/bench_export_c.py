"""The exported C of the navigator's 243-rule avoidance behaviour, and of its whole selector,
timed beside the engine.

    python benchmarks/bench_export_c.py [--rows N] [--steps M] [--runs K] [--json PATH]

Not part of the test suite (tests/test_export_c.py checks the C's numbers).  The behaviour
(rulesets/navigator/avoidance.yaml, the 27 expert seeds among its 243 rules) is exported with
``fuzzyengine export --to c``, compiled with ``cc -std=c99 -O2`` beside a driver that times
``avoidance_infer`` over ``--rows`` inputs drawn uniformly from the universes (every run the
same rows), and the median time per evaluation over ``--runs`` runs is set beside the
engine's single-sample path (``Engine.infer`` on one row, numpy and numba backends, CPU time)
and its batch (per row, numpy).  fuzzylite's C++ figure, 48 us per evaluation of the same
system, is the issue's (issue 16), not measured here.  The target is 5 us per evaluation.
The selector (rulesets/navigator/selector.yaml: the potential over 18 readings, both
behaviours) is exported with ``--controller navigator`` and ``navigator_step`` timed over
``--steps`` random observations of one robot, its state carried, beside the engine's
``SelectorController.act`` on one robot per call.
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
FUZZYLITE_CPP_US = 48.0
TARGET_US = 5.0

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "avoidance.h"

int main(int argc, char **argv) {
    long n = atol(argv[1]), i;
    int runs = atoi(argv[2]), run;
    double *x = malloc(sizeof(double) * AVOIDANCE_INPUTS * n), out[AVOIDANCE_OUTPUTS], sink = 0.0;
    for (i = 0; i < AVOIDANCE_INPUTS * n; i++)
        if (scanf("%lf", &x[i]) != 1) return 2;
    for (run = 0; run < runs; run++) {
        struct timespec t0, t1;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
        for (i = 0; i < n; i++) {
            avoidance_infer(x + AVOIDANCE_INPUTS * i, out);
            sink += out[0];
        }
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
        printf("%.6f\n", ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / n);
    }
    fprintf(stderr, "%g\n", sink);
    free(x);
    return 0;
}
"""


SELECTOR = ROOT / "rulesets" / "navigator" / "selector.yaml"
SELECTOR_DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "navigator.h"

int main(int argc, char **argv) {
    long n = atol(argv[1]), i, width = NAVIGATOR_INPUTS(atoi(argv[3]));
    int runs = atoi(argv[2]), sensors = atoi(argv[3]), run;
    double *x = malloc(sizeof(double) * width * n), out[NAVIGATOR_OUTPUTS], sink = 0.0;
    navigator_state s;
    for (i = 0; i < width * n; i++)
        if (scanf("%lf", &x[i]) != 1) return 2;
    for (run = 0; run < runs; run++) {
        struct timespec t0, t1;
        navigator_start(&s);
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
        for (i = 0; i < n; i++) {
            navigator_step(&s, sensors, x + width * i, out);
            sink += out[0];
        }
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
        printf("%.6f\n", ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / n);
    }
    fprintf(stderr, "%g\n", sink);
    free(x);
    return 0;
}
"""


def selector_microseconds(steps: int, runs: int, folder: Path) -> dict[str, float]:
    """CPU microseconds per step of one robot: the exported selector, and the engine's."""
    from fuzzyengine.control.controllers import load_controller
    from fuzzyengine.interop.c_controllers import export_controller
    from fuzzyengine.runs.episodes import world_inputs
    from fuzzyengine.world import load_world

    world = load_world(ROOT / "worlds" / "local_minimum.yaml")
    n, rng = world.sensors.count, np.random.default_rng(16)
    observations = []
    for _ in range(steps):
        readings = np.where(rng.random((1, n)) < 0.4, world.sensors.max_range,
                            rng.uniform(0.01, world.sensors.max_range, (1, n)))
        suits = rng.uniform(0.2, 1.8, 5)
        observations.append(world_inputs(world, {
            "readings": readings, "psi": rng.uniform(-np.pi, np.pi, 1),
            "z": rng.uniform(0, 12, 1), **{f"d{k + 1}": suits[k:k + 1] for k in range(5)}}, 1))
    unit = export_controller(SELECTOR)
    (folder / "navigator.h").write_text(unit.header)
    (folder / "navigator.c").write_text(unit.source)
    (folder / "bench_selector.c").write_text(SELECTOR_DRIVER)
    exe = folder / "bench_selector"
    subprocess.run(["cc", "-std=c99", "-O2", "-o", str(exe), str(folder / "bench_selector.c"),
                    str(folder / "navigator.c"), "-lm"], check=True)
    text = "\n".join(" ".join(repr(float(np.ravel(o[name])[0])) for name in unit.scalars) + " "
                     + " ".join(repr(float(v)) for name in unit.vectors for v in o[name][0])
                     for o in observations) + "\n"
    done = subprocess.run([str(exe), str(steps), str(runs), str(n)], input=text, text=True,
                          capture_output=True, check=True)
    controller = load_controller(SELECTOR)

    def episode() -> None:
        state = controller.start(1)
        for inputs in observations:
            state = controller.act(inputs, state).state

    return {"exported selector, navigator_step (cc -O2)":
            statistics.median(float(line) for line in done.stdout.split()) / 1000,
            "SelectorController.act, one robot (numpy)":
            1e6 * systems.median_time(episode, runs, time.process_time) / steps}


def c_nanoseconds(rows: np.ndarray, runs: int, folder: Path) -> list[float]:
    """Nanoseconds per evaluation of the exported C, one figure per run."""
    subprocess.run([sys.executable, "-m", "fuzzyengine.cli", "export", str(RULESET), "--to", "c",
                    "-o", str(folder)], check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
    (folder / "bench.c").write_text(DRIVER)
    exe = folder / "bench"
    subprocess.run(["cc", "-std=c99", "-O2", "-o", str(exe), str(folder / "bench.c"),
                    str(folder / "avoidance.c"), "-lm"], check=True)
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in rows) + "\n"
    done = subprocess.run([str(exe), str(len(rows)), str(runs)], input=text, text=True,
                          capture_output=True, check=True)
    return [float(line) for line in done.stdout.split()]


def engine_microseconds(rows: np.ndarray, runs: int) -> dict[str, float]:
    """CPU microseconds per row of the engine: one row at a time (numpy, numba), and batched."""
    from fuzzyengine import Engine, compile_ruleset, load

    found = {}
    backends = ["numpy"]
    try:
        import numba  # noqa: F401

        backends.append("numba")
    except ImportError:
        pass
    single = rows[:2000]
    for backend in backends:
        engine = compile_ruleset(load(RULESET), backend=backend)
        engine.infer(single[0])  # compile (numba) and warm up

        def one_by_one(e: Engine = engine) -> None:
            for row in single:
                e.infer(row)

        found[f"Engine.infer, one row ({backend})"] = 1e6 * systems.median_time(
            one_by_one, runs, time.process_time) / len(single)
    engine = compile_ruleset(load(RULESET))
    found["Engine.infer, batch of all rows (numpy)"] = 1e6 * systems.median_time(
        lambda: engine.infer(rows), runs, time.process_time) / len(rows)
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rows", type=int, default=100_000, help="inputs evaluated per run")
    parser.add_argument("--steps", type=int, default=2000,
                        help="selector steps (one robot) per run")
    parser.add_argument("--runs", type=int, default=5, help="runs (the median counts)")
    parser.add_argument("--json", type=Path, help="also write the figures here (docs/performance/)")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    rows = np.random.default_rng(16).uniform(0.2, 1.8, (args.rows, 5))
    with tempfile.TemporaryDirectory() as folder:
        c = statistics.median(c_nanoseconds(rows, args.runs, Path(folder))) / 1000
        selector = selector_microseconds(args.steps, args.runs, Path(folder))
    figures = {"exported C (cc -O2)": c, **engine_microseconds(rows, args.runs)}
    print(f"load average {load:.2f}; {args.rows:,} uniform inputs, median of {args.runs} runs, "
          "CPU time per evaluation")
    print(f"{'path':<42}{'us/eval':>10}{'x fuzzylite C++':>17}")
    for name, value in figures.items():
        print(f"{name:<42}{value:>10.3f}{FUZZYLITE_CPP_US / value:>17.1f}")
    print(f"{'fuzzylite C++ (the issue, not measured)':<42}{FUZZYLITE_CPP_US:>10.3f}{1:>17.1f}")
    print(f"\nthe navigator's selector, {args.steps:,} random steps of one robot")
    print(f"{'path':<42}{'us/step':>10}")
    for name, value in selector.items():
        print(f"{name:<42}{value:>10.3f}")
    if args.json:
        systems.write_json(args.json, {
            "command": "python benchmarks/bench_export_c.py", "rows": args.rows,
            "runs": args.runs, "load_average": load, "target_us": TARGET_US,
            "fuzzylite_cpp_us": FUZZYLITE_CPP_US,
            "paths": [{"path": k, "microseconds": v} for k, v in figures.items()],
            "selector_steps": args.steps,
            "selector": [{"path": k, "microseconds": v} for k, v in selector.items()]})


if __name__ == "__main__":
    main()
