"""Front-end speed: reading and checking rule bases, beside pyfuzzylite and simpful.

    python benchmarks/bench_validation.py [--quick] [--no-peers]

Not part of the test suite, which bounds the work these do by counting calls and bytes read
(a time depends on the machine and its load); the speeds it once asserted are measured here.

- Reading a rule base: the systems of :mod:`systems` (28 and 243 rules) as rule DSL text
  (``parse_rules``) and as a whole ruleset file (``validate``: schema, model and semantic
  checks), beside pyfuzzylite reading the same system as FuzzyLite Language and simpful
  parsing its rule strings (neither checks what fuzzyengine checks: the figures say what each
  costs, not who does more).
- fuzzyengine only: the navigator's rule base (the 243-rule grid statement and 27 seed rules;
  target < 25 ms), eq. 17 on 256 samples (target < 100 us a call), the semantic checks of a
  6-input 5-term grid (15,625 rules; target < 1 s), and refusing a gigabyte config and a
  10-million-rule grid (target < 2 s each).

Figures are medians of repeats, wall-clock time.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import warnings
from collections.abc import Callable
from itertools import product
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_inference
import systems

from fuzzyengine.config.source import parse_yaml
from fuzzyengine.config.validation import validate
from fuzzyengine.dsl.parser import parse_rules
from fuzzyengine.expressions.expression import parse_expression
from fuzzyengine.model.build import build_ruleset
from fuzzyengine.semantics.checks import check_ruleset


def rules_text(system: systems.System) -> str:
    """The system's rules in the rule DSL, one numeric consequent per output."""
    names = [name for name, _, _ in system.outputs]
    lines = []
    for r, cell in enumerate(system.cells):
        premise = " and ".join(f"{name} is {terms[t].name}"
                               for (name, _, terms), t in zip(system.inputs, cell, strict=True))
        then = ", ".join(f"{n} is {float(system.centres[r, o])!r}" for o, n in enumerate(names))
        lines.append(f"if {premise} then {then}")
    return "\n".join(lines) + "\n"


def ruleset_yaml(system: systems.System) -> str:
    """The system as a ruleset file (per-rule triangular output sets, min/max, centroid)."""
    lines = ["kind: ruleset", f"name: {system.name}", "behaviours:", f"  {system.name}:",
             "    inputs:"]
    for name, (low, high), terms in system.inputs:
        lines += [f"      {name}:", f"        universe: [{low!r}, {high!r}]", "        terms:"]
        lines += [f"          {t.name}: {{shape: {t.shape}, params: {list(t.params)!r}}}"
                  for t in terms]
    lines.append("    outputs:")
    for name, (low, high), half in system.outputs:
        lines += [f"      {name}:", f"        universe: [{low!r}, {high!r}]",
                  f"        rule_sets: {{shape: triangle, half_width: {half!r}, "
                  f"initial_centre: {(low + high) / 2!r}}}",
                  "        no_rule_fired: {action: default, value: 0.0}"]
    lines += ["    operators: {conjunction: min, disjunction: max, implication: min, "
              "aggregation: max}", "    rules: |"]
    lines += [f"      {line}" for line in rules_text(system).splitlines()]
    return "\n".join(lines) + "\n"


def read_fuzzylite(system: systems.System) -> Callable[[], object]:
    """The peer pyfuzzylite reading the system's FuzzyLite Language text (bench_inference's engine)."""
    import fuzzylite  # noqa: F401 - ImportError here: no such peer
    return lambda: bench_inference.Fuzzylite(system)


def read_simpful(system: systems.System) -> Callable[[], object]:
    """The peer simpful building the system from rule strings (bench_inference's system)."""
    import simpful  # noqa: F401 - ImportError here: no such peer
    return lambda: bench_inference.Simpful(system)


def reading(folder: Path, peers: bool, quick: bool) -> None:
    """The table of reading each system, ours beside the peers'."""
    print(f"\nreading a rule base: ms, median of repeats{'' if peers else ' (no peers)'}")
    print(f"  {'system':<11}{'rules':>8}{'parse_rules':>13}{'validate':>11}"
          f"{'pyfuzzylite':>13}{'simpful':>10}")
    for system in (systems.goal(), systems.avoidance()):
        repeats = 1 if quick else 5
        text = rules_text(system)
        path = folder / f"{system.name}.yaml"
        path.write_text(ruleset_yaml(system), encoding="utf-8")
        errors = [d.render() for d in validate(path) if d.severity == "error"]
        if errors:
            raise SystemExit(f"{len(errors)} errors in {path.name}; the first:\n{errors[0]}")
        cells = [systems.median_time(lambda text=text: parse_rules(text), repeats),
                 systems.median_time(lambda path=path: validate(path), repeats)]
        for make in (read_fuzzylite, read_simpful):
            try:
                run = make(system) if peers else None
            except ImportError:
                run = None
            cells.append(systems.median_time(run, repeats) if run is not None else float("nan"))
        figures = "".join(f"{c * 1e3:>{w}.1f}" if c == c else f"{'-':>{w}}"
                          for c, w in zip(cells, (13, 11, 13, 10), strict=True))
        print(f"  {system.name:<11}{len(system.cells):>8,}{figures}")


def ours(folder: Path, quick: bool) -> None:
    """The figures of fuzzyengine alone, each beside the bound the tests once asserted."""
    repeats = 3 if quick else 7
    rows: list[tuple[str, float, float]] = []
    seeds = [" and ".join(f"d{i} is {t}" for i, t in enumerate((a, b, c, b, a), 1))
             for a, b, c in product(("VN", "NR", "FR"), repeat=3)]
    navigator = "\n".join(["grid d1, d2, d3, d4, d5 then v is ?, dtheta is ?",
                           *(f"if {p} then v is 0.15, dtheta is 0.0" for p in seeds)])
    rows.append(("parse the navigator rule base", systems.median_time(
        lambda: parse_rules(navigator), repeats), 0.025))
    expr = parse_expression("-1.0 when min(d1, d2, d3, d4, d5) < R * (1 + eps) else 0")
    rng = np.random.default_rng(17)
    env = {f"d{i}": rng.uniform(0.0, 1.0, 256) for i in range(1, 6)} | {"R": 0.2, "eps": 0.1}
    rows.append(("eq. 17 on 256 samples", systems.median_time(
        lambda: [expr.evaluate(env) for _ in range(200)], repeats) / 200, 100e-6))
    grid = build_ruleset(parse_yaml(_grid_yaml(5, 6), "g"))[0]
    rows.append(("check a 15,625-rule grid", systems.median_time(lambda: check_ruleset(grid), 1
                                                         if quick else 3), 1.0))
    huge = folder / "huge.yaml"
    with huge.open("wb") as handle:
        handle.truncate(1 << 30)  # sparse: nothing is written
    rows.append(("refuse a 1 GiB config", systems.median_time(lambda: validate(huge), repeats), 2.0))
    big = folder / "big.yaml"
    big.write_text(_grid_yaml(10, 7), encoding="utf-8")
    rows.append(("refuse a 10,000,000-rule grid", systems.median_time(lambda: validate(big), repeats),
                 2.0))
    print(f"\nfuzzyengine only\n  {'what':<32}{'median':>12}{'target':>12}")
    for what, seconds, target in rows:
        verdict = "" if seconds < target else "  (misses)"
        print(f"  {what:<32}{_duration(seconds):>12}{'< ' + _duration(target):>12}{verdict}")


def _grid_yaml(terms: int, inputs: int) -> str:
    """A ruleset of one grid statement over ``inputs`` inputs of ``terms`` triangles each."""
    axes = ", ".join(f"d{i}" for i in range(1, inputs + 1))
    variables = "".join(
        f"      d{i}:\n        universe: [0, {terms - 1}]\n        terms:\n" + "".join(
            f"          t{k}: {{shape: triangle, params: [{k - 1}, {k}, {k + 1}]}}\n"
            for k in range(terms)) for i in range(1, inputs + 1))
    return (f"kind: ruleset\nname: g\nbehaviours:\n  b:\n    inputs:\n{variables}"
            "    outputs:\n      v:\n        universe: [0, 1]\n"
            "        rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.5}\n"
            f"        no_rule_fired: {{action: error}}\n    rules: \"grid {axes} then v is ?\"\n")


def _duration(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} us"
    return f"{seconds * 1e3:.1f} ms" if seconds < 1 else f"{seconds:.2f} s"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--no-peers", action="store_true", help="time fuzzyengine only")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}; wall-clock medians")
    with tempfile.TemporaryDirectory() as folder:
        reading(Path(folder), not args.no_peers, args.quick)
        ours(Path(folder), args.quick)


if __name__ == "__main__":
    main()
