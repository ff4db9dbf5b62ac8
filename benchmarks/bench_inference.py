"""Inference benchmark: fuzzyengine beside pyfuzzylite, simpful and scikit-fuzzy, one process.

Run ``python benchmarks/bench_inference.py`` (not part of the test suite; ``--quick`` for a
short run).  Systems are in :mod:`systems`: the paper-shaped 243-rule avoidance behaviour, the
28-rule goal behaviour (scikit-fuzzy only here: its build of the 243-rule one takes minutes)
and a 15,625-rule scaling case.  Every engine gets the same inputs; outputs are checked equal
(fuzzylite exactly, on its own midpoint grid; the others within their discretisation) so that
the same computation is timed.  Figures are medians of repeats.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import systems

from fuzzyengine.compiler.behaviour import compile_behaviour
from fuzzyengine.inference.evaluation import evaluate, infer_one

BATCH = 10_000


def per_call(run: Callable[[np.ndarray], object], xs: np.ndarray, repeats: int) -> float:
    """Median seconds per single evaluation, looping ``run`` over the rows of ``xs``."""
    return systems.median_time(lambda: [run(x) for x in xs], repeats) / len(xs)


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
            for a, (_, _, terms), t in zip(antecedents[1:], system.inputs[1:], cell[1:], strict=True):
                premise = premise & a[terms[t].name]
            rules.append(ctrl.Rule(premise, tuple(c[f"r{r}"] for c in consequents)))
        self.sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)
        self.inputs = [name for name, _, _ in system.inputs]
        self.outputs = [name for name, _, _ in system.outputs]

    def single(self, x: np.ndarray) -> np.ndarray:
        for name, value in zip(self.inputs, x, strict=True):
            self.sim.input[name] = float(value)
        self.sim.compute()
        return np.array([self.sim.output[n] for n in self.outputs])


def check(label: str, ours: np.ndarray, theirs: np.ndarray, tolerance: np.ndarray | float) -> str:
    """'ok' if every output agrees within its ``tolerance`` (O,), else a loud MISMATCH."""
    gap = np.nanmax(np.abs(ours - theirs), axis=0)
    verdict = "ok" if np.all(gap <= tolerance) else "MISMATCH"
    gaps = ", ".join(f"{g:.1e}" for g in gap)
    limits = ", ".join(f"{t:.1e}" for t in np.broadcast_to(tolerance, gap.shape))
    return f"  check {label}: {verdict} (max |diff| per output {gaps}; tolerance {limits})"


def bench_system(system: systems.System, peers: list[str], quick: bool) -> list[tuple[str, float, float]]:
    """Rows (engine, us per single evaluation, batched evals/s) for one system; prints checks."""
    repeats = 3 if quick else 7
    xs = systems.sample_inputs(system, BATCH, seed=11)
    ours = Ours(system)
    rows = [("fuzzyengine", per_call(ours.single, xs[:2000], repeats) * 1e6,
             BATCH / systems.median_time(lambda: ours.batch(xs), repeats))]
    single = np.array([ours.single(x) for x in xs[:200]])
    assert np.array_equal(single, ours.batch(xs[:200])), "single and batched paths differ"
    dx = np.array([(high - low) / 100 for _, (low, high), _ in system.outputs])  # grid spacing
    if "pyfuzzylite" in peers:
        peer, mid = Fuzzylite(system), Ours(system, "centroid_midpoint", 101)
        print(check("pyfuzzylite = fuzzyengine centroid_midpoint(101)", mid.batch(xs[:500]),
                    peer.batch(xs[:500]), 1e-9))
        print(check("pyfuzzylite vs fuzzyengine centroid(101 points)", ours.batch(xs[:500]),
                    peer.batch(xs[:500]), dx))
        n = 1000 if quick else BATCH
        rows.append((peer.name, per_call(peer.single, xs[:20], repeats) * 1e6,
                     n / systems.median_time(lambda: peer.batch(xs[:n]), 1 if quick else 3)))
    for name, make in (("simpful", Simpful), ("scikit-fuzzy", Skfuzzy)):
        if name not in peers:
            continue
        start = time.perf_counter()
        peer = make(system)
        print(f"  {name}: built in {time.perf_counter() - start:.1f} s")
        print(check(f"{name} vs fuzzyengine", ours.batch(xs[:20]),
                    np.array([peer.single(x) for x in xs[:20]]), 2 * dx))
        per = per_call(peer.single, xs[:10 if system.name == "avoidance" else 100], repeats)
        rows.append((f"{name}*", per * 1e6, 1 / per))
    return rows


def print_table(title: str, rows: list[tuple[str, float, float]]) -> None:
    """Our figures and each peer's, with ratios (peer time / our time)."""
    print(f"\n{title}  (* no batch API: evals/s of a loop of single calls)")
    print(f"  {'engine':<14}{'us/single':>12}{'evals/s batched':>18}{'single x':>11}{'batch x':>10}")
    _, our_single, our_rate = rows[0]
    for name, single, rate in rows:
        print(f"  {name:<14}{single:>12.1f}{rate:>18,.0f}"
              f"{single / our_single:>11.1f}{our_rate / rate:>10.1f}")


def scaling(quick: bool) -> None:
    """6 inputs x 5 terms = 15,625 rules: compile time and batched throughput."""
    system = systems.scaling()
    model = systems.behaviour(system)
    compile_s = systems.median_time(lambda: compile_behaviour(model), 1 if quick else 3)
    tables = compile_behaviour(model)
    xs = systems.sample_inputs(system, BATCH, seed=12)
    rate = BATCH / systems.median_time(lambda: evaluate(tables, xs), 3)
    single = per_call(lambda x: infer_one(tables, x), xs[:500], 3) * 1e6
    print(f"\nscaling: {len(model.rules):,} rules: compile {compile_s:.2f} s (target < 2 s), "
          f"batched {rate:,.0f} evals/s (target >= 10,000/s), single {single:.1f} us")


def worst_case(quick: bool) -> None:
    """The 243-rule system with every input inside the overlaps: 32 rules fire per sample."""
    system = systems.avoidance()
    ours = Ours(system)
    xs = np.random.default_rng(13).uniform(3 * systems.R, 7 * systems.R, (BATCH, 5))
    repeats = 3 if quick else 7
    single = per_call(ours.single, xs[:2000], repeats) * 1e6
    rate = BATCH / systems.median_time(lambda: ours.batch(xs), repeats)
    print(f"\navoidance, every input in an overlap (32 of 243 rules fire; uniform inputs fire "
          f"{_mean_fired(ours):.1f} on average): single {single:.1f} us, batched {rate:,.0f} evals/s")


def _mean_fired(ours: Ours) -> float:
    xs = systems.sample_inputs(systems.avoidance(), 2000, seed=11)
    return len(evaluate(ours.tables, xs).firing.rows) / len(xs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller peer batches")
    parser.add_argument("--no-peers", action="store_true", help="time fuzzyengine only")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}; medians of repeats; "
          f"batches of {BATCH:,}; ratios = peer time / fuzzyengine time")
    avoidance_peers = [] if args.no_peers else ["pyfuzzylite", "simpful"]
    goal_peers = [] if args.no_peers else ["pyfuzzylite", "simpful", "scikit-fuzzy"]
    print("\navoidance (243 rules, 5 inputs x 3 terms, 2 outputs, per-rule triangles, centroid 101)")
    rows = bench_system(systems.avoidance(), avoidance_peers, args.quick)
    print_table("avoidance: targets single <= 30 us, batched >= 200,000 evals/s", rows)
    print("\ngoal (28 rules, 7 x 4 terms)")
    print_table("goal", bench_system(systems.goal(), goal_peers, args.quick))
    worst_case(args.quick)
    scaling(args.quick)
    if not math.isfinite(rows[0][1]):
        raise SystemExit("benchmark failed")


if __name__ == "__main__":
    main()
