"""The benchmark systems, built as fuzzyengine model objects and as FuzzyLite Language text.

- ``avoidance``: the paper's avoidance behaviour shape: five suit distances d1..d5 on [R, 9R]
  (R = 0.2 m), each {VN, NR, FR} (left shoulder, triangle, right shoulder, overlapping so at
  most two are non-zero), the full grid of 3^5 = 243 rules, two outputs v and dtheta with one
  triangular set per rule (centres drawn from a seeded generator), min/min/max, centroid on
  101 points.
- ``goal``: goal seeking, psi on [-pi, pi] with 7 terms x z on [0, 10] with 4 terms = 28 rules.
- ``scaling``: 6 inputs x 5 terms = 15,625 rules, same output layout; ``grid``: any inputs x terms.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import statistics
import string
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyengine.dsl.statements import And, Atom, Consequent, Rule
from fuzzyengine.model.declarations import (
    Behaviour,
    Defuzzifier,
    NoFirePolicy,
    Operators,
    OutputVariable,
    RuleSetShape,
    Term,
    Variable,
)

R = 0.2
ROOT = Path(__file__).resolve().parent.parent
PROCESS_ENV = {**{k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"},
               "PYTHONPATH": str(ROOT),
               "PYTHONPYCACHEPREFIX": str(Path(tempfile.gettempdir()) / "fuzzyengine-bench-pycache")}
"""The environment of a timed command in a fresh process, as installed: with bytecode (pip
writes it at install; compiling the package's modules afresh costs ~0.2 s a run), kept apart
from the source tree, and this checkout's package."""


def environment() -> dict[str, Any]:
    """What a measurement ran on: the machine, Python and the libraries, and when."""
    import datetime
    import platform
    from importlib import metadata

    model = next((line.split(":", 1)[1].strip() for line in
                  Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("model name")),
                 platform.processor()) if Path("/proc/cpuinfo").exists() else platform.processor()
    versions = {}
    for package in ("fuzzyengine", "numpy", "pyfuzzylite", "simpful", "scikit-fuzzy", "pyarrow",
                    "numba"):
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            continue
    return {"date": datetime.date.today().isoformat(), "commit": STARTED_AT, "cpu": model,
            "cores": os.cpu_count(), "python": platform.python_version(), **versions}


def _commit() -> str:
    """The checkout's commit (short), or "unknown" outside git."""
    import subprocess

    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True, cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


STARTED_AT = _commit()
"""The commit the benchmark started at (read on import: a long run outlives later commits)."""


def write_json(path: Path, data: dict[str, Any]) -> None:
    """``data`` and :func:`environment` as ``path`` (written whole, then renamed)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps({"environment": environment(), **data}, indent=1) + "\n",
                   encoding="utf-8")
    os.replace(tmp, path)


def median_time(run: Callable[[], object], repeats: int,
                clock: Callable[[], float] = time.perf_counter) -> float:
    """Median time of ``run`` over ``repeats`` calls (after one warm-up), by ``clock`` (wall
    time; ``time.process_time`` for CPU time, steadier on a shared machine)."""
    run()
    times = []
    for _ in range(repeats):
        start = clock()
        run()
        times.append(clock() - start)
    return statistics.median(times)


@dataclass(frozen=True)
class System:
    """A benchmark system: inputs as (name, universe, terms), outputs as (name, universe,
    half_width) and one centre per rule and output (rules in grid order, last input fastest)."""

    name: str
    inputs: tuple[tuple[str, tuple[float, float], tuple[Term, ...]], ...]
    outputs: tuple[tuple[str, tuple[float, float], float], ...]
    centres: np.ndarray

    @property
    def cells(self) -> list[tuple[int, ...]]:
        """The term indices of every rule, first input slowest."""
        return list(itertools.product(*(range(len(t)) for _, _, t in self.inputs)))


def partition(names: tuple[str, ...], low: float, high: float) -> tuple[Term, ...]:
    """Evenly spaced terms: left shoulder, triangles, right shoulder (at most two non-zero)."""
    n = len(names)
    step = (high - low) / (n + 1)
    peaks = [low + step * (k + 1) for k in range(n)]
    terms = [Term(names[0], "left_shoulder", (peaks[0], peaks[1]))]
    terms += [Term(names[k], "triangle", (peaks[k - 1], peaks[k], peaks[k + 1])) for k in range(1, n - 1)]
    terms.append(Term(names[-1], "right_shoulder", (peaks[-2], peaks[-1])))
    return tuple(terms)


def _outputs(n_rules: int, seed: int
             ) -> tuple[tuple[tuple[str, tuple[float, float], float], ...], np.ndarray]:
    rng = np.random.default_rng(seed)
    outputs = (("v", (0.0, 0.4), 0.05), ("dtheta", (-math.pi / 2, math.pi / 2), 0.2))
    centres = np.stack([rng.uniform(0.07, 0.33, n_rules), rng.uniform(-1.3, 1.3, n_rules)], axis=1)
    return outputs, centres


def avoidance(seed: int = 1) -> System:
    """The 243-rule avoidance system."""
    terms = partition(("VN", "NR", "FR"), R, 9 * R)
    outputs, centres = _outputs(3 ** 5, seed)
    return System("avoidance", tuple((f"d{i}", (R, 9 * R), terms) for i in range(1, 6)), outputs, centres)


def goal(seed: int = 2) -> System:
    """The 28-rule goal-seeking system."""
    psi = partition(("NB", "NM", "NS", "ZZ", "PS", "PM", "PB"), -math.pi * 4 / 3, math.pi * 4 / 3)
    z = partition(("VN", "NR", "FR", "VF"), -2.0, 12.0)
    outputs, centres = _outputs(28, seed)
    return System("goal", (("psi", (-math.pi, math.pi), psi), ("z", (0.0, 10.0), z)), outputs, centres)


def grid(inputs: int, terms: int, seed: int = 3, name: str = "") -> System:
    """``inputs`` inputs on [0, 1], each with ``terms`` evenly spaced terms (A, B, ...), and the
    full grid of terms^inputs rules: the rule bases whose cost growth the benchmarks measure."""
    partitioned = partition(tuple(string.ascii_uppercase[:terms]), 0.0, 1.0)
    outputs, centres = _outputs(terms ** inputs, seed)
    return System(name or f"grid_{inputs}x{terms}",
                  tuple((f"x{i}", (0.0, 1.0), partitioned) for i in range(1, inputs + 1)),
                  outputs, centres)


def scaling(seed: int = 3) -> System:
    """6 inputs x 5 terms = 15,625 rules."""
    return grid(6, 5, seed, "scaling")


def behaviour(system: System, method: str = "centroid", n: int = 101) -> Behaviour:
    """The system as a fuzzyengine Behaviour (defuzzifier ``method`` on ``n`` points)."""
    inputs = tuple(Variable(name, universe, terms) for name, universe, terms in system.inputs)
    defuzzifier = (Defuzzifier(method, points=n) if method == "centroid"
                   else Defuzzifier(method, resolution=n))
    outputs = tuple(OutputVariable(name, universe, (), defuzzifier=defuzzifier,
                                   no_rule_fired=NoFirePolicy("default", 0.0),
                                   rule_sets=RuleSetShape("triangle", half, 0.0))
                    for name, universe, half in system.outputs)
    rules = []
    for r, cell in enumerate(system.cells):
        atoms = tuple(Atom(v.name, v.terms[t].name) for v, t in zip(inputs, cell, strict=True))
        then = tuple(Consequent(name, centre=float(system.centres[r, o]))
                     for o, (name, _, _) in enumerate(system.outputs))
        rules.append(Rule(And(atoms), then))
    return Behaviour(system.name, inputs, outputs, tuple(rules), Operators("min", "max", "min", "max"))


def _fl_term(term: Term) -> str:
    p = term.params
    if term.shape == "left_shoulder":
        return f"term: {term.name} Ramp {p[1]!r} {p[0]!r}"
    if term.shape == "right_shoulder":
        return f"term: {term.name} Ramp {p[0]!r} {p[1]!r}"
    return f"term: {term.name} Triangle {' '.join(repr(v) for v in p)}"


def fll(system: System, resolution: int = 101) -> str:
    """The system in the FuzzyLite Language (one output term per rule, ``r<k>``)."""
    lines = [f"Engine: {system.name}"]
    for name, (low, high), terms in system.inputs:
        lines += [f"InputVariable: {name}", "  enabled: true", f"  range: {low!r} {high!r}",
                  "  lock-range: false"] + [f"  {_fl_term(t)}" for t in terms]
    for o, (name, (low, high), half) in enumerate(system.outputs):
        lines += [f"OutputVariable: {name}", "  enabled: true", f"  range: {low!r} {high!r}",
                  "  lock-range: false", "  aggregation: Maximum",
                  f"  defuzzifier: Centroid {resolution}", "  default: 0.0", "  lock-previous: false"]
        lines += [f"  term: r{r} Triangle {c - half!r} {c!r} {c + half!r}"
                  for r, c in enumerate(system.centres[:, o])]
    lines += ["RuleBlock: rules", "  enabled: true", "  conjunction: Minimum",
              "  disjunction: Maximum", "  implication: Minimum", "  activation: General"]
    for r, cell in enumerate(system.cells):
        premise = " and ".join(f"{name} is {terms[t].name}"
                               for (name, _, terms), t in zip(system.inputs, cell, strict=True))
        then = " and ".join(f"{name} is r{r}" for name, _, _ in system.outputs)
        lines.append(f"  rule: if {premise} then {then}")
    return "\n".join(lines) + "\n"


def sample_inputs(system: System, n: int, seed: int = 0) -> np.ndarray:
    """``n`` input vectors drawn uniformly over the universes (seeded)."""
    rng = np.random.default_rng(seed)
    return np.stack([rng.uniform(low, high, n) for _, (low, high), _ in system.inputs], axis=1)
