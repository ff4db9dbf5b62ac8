"""Inference benchmark: fuzzyengine beside pyfuzzylite, simpful and scikit-fuzzy, one process.

Run ``python benchmarks/bench_inference.py`` (not part of the test suite; ``--quick`` for a
short run, ``--wall`` for wall time instead of CPU time, ``--json PATH`` to also write the
figures, e.g. ``docs/performance/inference.json``, which docs/performance.md renders).
Systems are in :mod:`systems`: the paper-shaped 243-rule avoidance behaviour, the 28-rule goal
behaviour and a 15,625-rule scaling case.  Every engine gets the same inputs; outputs are
checked equal (fuzzylite exactly, on its own midpoint grid; the others within their
discretisation) so that the same computation is timed.  Simpful and scikit-fuzzy have no batch
API: their batched rate is a loop of single calls.  scikit-fuzzy takes minutes to build the
243-rule system (``--no-slow-builds`` leaves it out there).  Figures are medians of repeats;
ratios are the peer's cost over ours (> 1: fuzzyengine is faster), from the same run.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import systems

from fuzzyengine.compiler.behaviour import compile_behaviour
from fuzzyengine.inference.evaluation import evaluate, infer_one

BATCH = 10_000
Clock = Callable[[], float]


def per_call(run: Callable[[np.ndarray], object], xs: np.ndarray, repeats: int, clock: Clock) -> float:
    """Median seconds per single evaluation, looping ``run`` over the rows of ``xs``."""
    return systems.median_time(lambda: [run(x) for x in xs], repeats, clock) / len(xs)


def rows_per_second(run: Callable[[np.ndarray], object], xs: np.ndarray, repeats: int, clock: Clock,
                    calls: int = 1) -> float:
    """Median rows per second of ``run`` on the batch ``xs``; ``calls`` calls per timing, so
    that a small batch is timed over more than the clock's resolution."""
    return calls * len(xs) / systems.median_time(lambda: [run(xs) for _ in range(calls)], repeats,
                                                 clock)


class Ours:
    """fuzzyengine: the compiled tables and its two entry points."""

    name = "fuzzyengine"

    def __init__(self, system: systems.System, method: str = "centroid", n: int = 101) -> None:
        self.tables = compile_behaviour(systems.behaviour(system, method, n))

    def single(self, x: np.ndarray) -> np.ndarray:
        return infer_one(self.tables, x)

    def batch(self, x: np.ndarray) -> np.ndarray:
        return evaluate(self.tables, x).outputs


class Fuzzylite:
    """pyfuzzylite 8 from the system's FuzzyLite Language text (Centroid at resolution n)."""

    name = "pyfuzzylite"

    def __init__(self, system: systems.System, n: int = 101) -> None:
        import fuzzylite as fl
        self.engine = fl.FllImporter().from_string(systems.fll(system, n))

    def single(self, x: np.ndarray) -> np.ndarray:
        return self.batch(x[None, :])[0]

    def batch(self, x: np.ndarray) -> np.ndarray:
        self.engine.input_values = x
        self.engine.process()
        return np.atleast_2d(self.engine.output_values)


class Simpful:
    """simpful: one output term per rule, Mamdani inference on its own integration grid."""

    name = "simpful"

    def __init__(self, system: systems.System) -> None:
        import simpful as sf
        self.fs = sf.FuzzySystem(show_banner=False, verbose=False)
        self.inputs = [name for name, _, _ in system.inputs]
        for name, (low, high), terms in system.inputs:
            sets = [sf.FuzzySet(function=_simpful_mf(sf, t, low, high), term=t.name) for t in terms]
            self.fs.add_linguistic_variable(
                name, sf.LinguisticVariable(sets, universe_of_discourse=[low, high]))
        for o, (name, (low, high), half) in enumerate(system.outputs):
            sets = [sf.FuzzySet(function=sf.Triangular_MF(c - half, c, c + half), term=f"r{r}")
                    for r, c in enumerate(system.centres[:, o])]
            self.fs.add_linguistic_variable(
                name, sf.LinguisticVariable(sets, universe_of_discourse=[low, high]))
        rules = []
        for r, cell in enumerate(system.cells):
            premise = " AND ".join(f"({n} IS {terms[t].name})"
                                   for (n, _, terms), t in zip(system.inputs, cell, strict=True))
            rules += [f"IF {premise} THEN ({name} IS r{r})" for name, _, _ in system.outputs]
        self.fs.add_rules(rules)
        self.outputs = [name for name, _, _ in system.outputs]

    def single(self, x: np.ndarray) -> np.ndarray:
        for name, value in zip(self.inputs, x, strict=True):
            self.fs.set_variable(name, float(value), verbose=False)
        result = self.fs.Mamdani_inference(self.outputs, ignore_warnings=True)
        return np.array([result[n] for n in self.outputs])


def _simpful_mf(sf: object, term: object, low: float, high: float) -> object:
    p = term.params  # type: ignore[attr-defined]
    shape = term.shape  # type: ignore[attr-defined]
    if shape == "left_shoulder":
        return sf.Trapezoidal_MF(low - 2, low - 1, p[0], p[1])  # type: ignore[attr-defined]
    if shape == "right_shoulder":
        return sf.Trapezoidal_MF(p[0], p[1], high + 1, high + 2)  # type: ignore[attr-defined]
    return sf.Triangular_MF(*p)  # type: ignore[attr-defined]


class Skfuzzy:
    """scikit-fuzzy's control API, universes sampled like ours (101 output points)."""

    name = "scikit-fuzzy"

    def __init__(self, system: systems.System) -> None:
        import skfuzzy as fuzz
        from skfuzzy import control as ctrl
        antecedents = []
        for name, (low, high), terms in system.inputs:
            a = ctrl.Antecedent(np.linspace(low, high, 401), name)
            for t in terms:
                p = t.params
                points = {"left_shoulder": [low - 2, low - 1, p[0], p[1]],
                          "right_shoulder": [p[0], p[1], high + 1, high + 2]}.get(t.shape)
                a[t.name] = fuzz.trapmf(a.universe, points) if points else fuzz.trimf(a.universe, list(p))
            antecedents.append(a)
        consequents = []
        for o, (name, (low, high), half) in enumerate(system.outputs):
            c = ctrl.Consequent(np.linspace(low, high, 101), name)
            for r, centre in enumerate(system.centres[:, o]):
                c[f"r{r}"] = fuzz.trimf(c.universe, [centre - half, centre, centre + half])
            consequents.append(c)
        rules = []
        for r, cell in enumerate(system.cells):
            premise = antecedents[0][system.inputs[0][2][cell[0]].name]
            for a, (_, _, terms), k in zip(antecedents[1:], system.inputs[1:], cell[1:], strict=True):
                premise = premise & a[terms[k].name]
            rules.append(ctrl.Rule(premise, tuple(c[f"r{r}"] for c in consequents)))
        self.sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)
        self.inputs = [name for name, _, _ in system.inputs]
        self.outputs = [name for name, _, _ in system.outputs]

    def single(self, x: np.ndarray) -> np.ndarray:
        for name, value in zip(self.inputs, x, strict=True):
            self.sim.input[name] = float(value)
        self.sim.compute()
        return np.array([self.sim.output[n] for n in self.outputs])


def check(label: str, ours: np.ndarray, theirs: np.ndarray, tolerance: np.ndarray | float) -> bool:
    """Whether every output agrees within its ``tolerance`` (O,); prints the gaps, and a loud
    MISMATCH if not."""
    gap = np.nanmax(np.abs(ours - theirs), axis=0)
    agrees = bool(np.all(gap <= tolerance))
    gaps = ", ".join(f"{g:.1e}" for g in gap)
    limits = ", ".join(f"{t:.1e}" for t in np.broadcast_to(tolerance, gap.shape))
    print(f"  check {label}: {'ok' if agrees else 'MISMATCH'} (max |diff| per output {gaps}; "
          f"tolerance {limits})")
    return agrees


def with_ratios(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``rows`` (ours first) with each engine's cost over ours: ``single_x`` of times per call,
    ``batched_x`` of rates (> 1: fuzzyengine is faster)."""
    ours = rows[0]
    return [{**row, "single_x": row["single"] / ours["single"],
             "batched_x": ours["batched"] / row["batched"]} for row in rows]


def bench_system(system: systems.System, peers: list[str], quick: bool, clock: Clock
                 ) -> dict[str, Any]:
    """One system's figures: per engine, seconds per single evaluation, batched rows/s, whether
    its outputs agree with ours, and the ratios; prints the checks."""
    repeats = 3 if quick else 7
    xs = systems.sample_inputs(system, BATCH, seed=11)
    ours = Ours(system)
    single = np.array([ours.single(x) for x in xs[:200]])
    rows = [{"engine": ours.name, "single": per_call(ours.single, xs[:2000], repeats, clock),
             "batched": rows_per_second(ours.batch, xs, repeats, clock), "batch_api": True,
             "agrees": bool(np.array_equal(single, ours.batch(xs[:200])))}]
    dx = np.array([(high - low) / 100 for _, (low, high), _ in system.outputs])  # grid spacing
    if "pyfuzzylite" in peers:
        peer, mid = Fuzzylite(system), Ours(system, "centroid_midpoint", 101)
        exact = check("pyfuzzylite = fuzzyengine centroid_midpoint(101)", mid.batch(xs[:500]),
                      peer.batch(xs[:500]), 1e-9)
        close = check("pyfuzzylite vs fuzzyengine centroid(101 points)", ours.batch(xs[:500]),
                      peer.batch(xs[:500]), dx)
        n = 1000 if quick else BATCH
        rows.append({"engine": peer.name, "single": per_call(peer.single, xs[:20], repeats, clock),
                     "batched": rows_per_second(peer.batch, xs[:n], 1 if quick else 3, clock),
                     "batch_api": True, "agrees": exact and close})
    for name, make in (("simpful", Simpful), ("scikit-fuzzy", Skfuzzy)):
        if name not in peers:
            continue
        start = time.perf_counter()
        slow = make(system)
        print(f"  {name}: built in {time.perf_counter() - start:.1f} s", flush=True)
        agrees = check(f"{name} vs fuzzyengine", ours.batch(xs[:20]),
                       np.array([slow.single(x) for x in xs[:20]]), 2 * dx)
        per = per_call(slow.single, xs[:10 if len(system.cells) > 100 else 100], 3, clock)
        rows.append({"engine": name, "single": per, "batched": 1 / per, "batch_api": False,
                     "agrees": agrees})
    return {"system": system.name, "rules": len(system.cells), "inputs": len(system.inputs),
            "fired": mean_fired(ours, xs[:2000]), "engines": with_ratios(rows)}


def mean_fired(ours: Ours, xs: np.ndarray) -> float:
    """Rules that fire per row of ``xs``, on average."""
    return len(evaluate(ours.tables, xs).firing.rows) / len(xs)


def print_table(title: str, result: dict[str, Any]) -> None:
    """Our figures and each peer's, with ratios (peer cost / our cost)."""
    print(f"\n{title}  (* no batch API: evals/s of a loop of single calls)")
    print(f"  {'engine':<14}{'us/single':>12}{'evals/s batched':>18}{'single x':>11}{'batch x':>10}")
    for row in result["engines"]:
        name = row["engine"] + ("" if row["batch_api"] else "*")
        print(f"  {name:<14}{row['single'] * 1e6:>12.1f}{row['batched']:>18,.0f}"
              f"{row['single_x']:>11.1f}{row['batched_x']:>10.1f}")


def scaling(quick: bool, clock: Clock) -> dict[str, Any]:
    """6 inputs x 5 terms = 15,625 rules: compile time, single and batched figures."""
    system = systems.scaling()
    model = systems.behaviour(system)
    compile_s = systems.median_time(lambda: compile_behaviour(model), 1 if quick else 3, clock)
    ours = Ours(system)
    xs = systems.sample_inputs(system, BATCH, seed=12)
    case: dict[str, Any] = {
        "case": "scaling: 6 inputs x 5 terms", "rules": len(model.rules),
        "fired": mean_fired(ours, xs[:2000]), "compile": compile_s,
        "single": per_call(ours.single, xs[:500], 3, clock),
        "batched": rows_per_second(ours.batch, xs, 3, clock),
        "target": {"compile": 2.0, "batched": 10_000}}
    print(f"\nscaling: {case['rules']:,} rules: compile {compile_s:.2f} s (target < 2 s), "
          f"batched {case['batched']:,.0f} evals/s (target >= 10,000/s), "
          f"single {case['single'] * 1e6:.1f} us")
    return case


def worst_case(quick: bool, clock: Clock) -> dict[str, Any]:
    """The 243-rule system with every input inside the overlaps: 32 rules fire per sample."""
    ours = Ours(systems.avoidance())
    xs = np.random.default_rng(13).uniform(3 * systems.R, 7 * systems.R, (BATCH, 5))
    repeats = 3 if quick else 7
    case: dict[str, Any] = {
        "case": "avoidance, every input in an overlap", "rules": 243,
        "fired": mean_fired(ours, xs[:2000]), "compile": None,
        "single": per_call(ours.single, xs[:2000], repeats, clock),
        "batched": rows_per_second(ours.batch, xs, repeats, clock),
        "target": {"single": 30e-6, "batched": 200_000}}
    print(f"\navoidance, every input in an overlap ({case['fired']:.0f} of 243 rules fire): "
          f"single {case['single'] * 1e6:.1f} us, batched {case['batched']:,.0f} evals/s")
    return case


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller peer batches")
    parser.add_argument("--no-peers", action="store_true", help="time fuzzyengine only")
    parser.add_argument("--no-slow-builds", action="store_true",
                        help="leave out scikit-fuzzy on the 243-rule system (minutes to build)")
    parser.add_argument("--wall", action="store_true", help="wall time (default: CPU time)")
    parser.add_argument("--json", type=Path, help="also write the figures here (docs/performance/)")
    args = parser.parse_args()
    clock = time.perf_counter if args.wall else time.process_time
    warnings.simplefilter("ignore")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}; medians of repeats; "
          f"batches of {BATCH:,}; ratios = peer cost / fuzzyengine cost")
    goal_peers = [] if args.no_peers else ["pyfuzzylite", "simpful", "scikit-fuzzy"]
    avoidance_peers = [p for p in goal_peers if not (args.no_slow_builds and p == "scikit-fuzzy")]
    print("\navoidance (243 rules, 5 inputs x 3 terms, 2 outputs, per-rule triangles, centroid 101)")
    results = [bench_system(systems.avoidance(), avoidance_peers, args.quick, clock)]
    print_table("avoidance: targets single <= 30 us, batched >= 200,000 evals/s", results[0])
    print("\ngoal (28 rules, 7 x 4 terms)")
    results.append(bench_system(systems.goal(), goal_peers, args.quick, clock))
    print_table("goal", results[1])
    cases = [worst_case(args.quick, clock), scaling(args.quick, clock)]
    if args.json:
        flags = [f for f, on in (("--quick", args.quick), ("--no-peers", args.no_peers),
                                 ("--no-slow-builds", args.no_slow_builds), ("--wall", args.wall)) if on]
        systems.write_json(args.json, {
            "command": " ".join(["python benchmarks/bench_inference.py", *flags]),
            "clock": "wall" if args.wall else "cpu", "batch": BATCH,
            "units": {"single": "seconds per evaluation", "batched": "rows per second",
                      "compile": "seconds"},
            "systems": results, "cases": cases})


if __name__ == "__main__":
    main()
