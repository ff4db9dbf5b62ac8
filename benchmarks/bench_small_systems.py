"""Small systems through the public API, beside pyfuzzylite: every shipped ruleset and corpus engine.

Run in a virtualenv with pyfuzzylite 8 (it pins numpy < 2), e.g. ``python
benchmarks/bench_small_systems.py`` (``--quick`` for fewer repeats, ``--only tipper`` to
filter, ``--wall`` for wall time instead of CPU time).  Not part of the test suite.

Systems: each behaviour of every ruleset under ``rulesets/`` that loads (pyfuzzylite runs its
FLL export; a behaviour exported as an earlier one, but for its names, is skipped) and every engine of
pyfuzzylite's own examples (read in place from the installed wheel, never copied) that our
importer takes (pyfuzzylite runs the file).  Per system, what a
user calls: ``Engine.infer`` on a ``{name: float}`` dict, on one row (I,), and on batches of
10,000 and 100,000 rows (N, I); pyfuzzylite sets each input variable's value and calls
``process()`` for one sample, or sets ``engine.input_values`` to the batch.  Inputs are drawn
uniformly inside the universes, the same for both.  Figures are medians (``median_time``);
ratios are pyfuzzylite's time over ours (> 1: we are faster).  Shipped rulesets sample their
own grids (101 points) where pyfuzzylite exports use its resolution, so the outputs are not
compared here (tests/test_conformance.py does that on the corpus).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import systems

from fuzzyengine import Engine, compile_ruleset, load
from fuzzyengine.interop import export_ruleset, import_ruleset

ROOT = Path(__file__).resolve().parent.parent
SIZES = (10_000, 100_000)


@dataclass
class Case:
    """One system: our engine and behaviours, and the same engine in pyfuzzylite."""

    name: str
    engine: Engine
    behaviours: tuple[str, ...]
    theirs: object


def cases() -> Iterator[Case]:
    """The shipped rulesets' behaviours, then the corpus engines, that both sides load."""
    import fuzzylite as fl

    seen: set[str] = set()  # the ablations repeat the navigator's behaviours: each once
    for path in sorted((ROOT / "rulesets").rglob("*.yaml")):
        try:
            ruleset = load(path)
            engine = compile_ruleset(ruleset)
        except Exception:  # not a ruleset (a selector, a world...)
            continue
        for b in ruleset.behaviours:
            try:
                fll = export_ruleset(ruleset, "fll", behaviour=b.name)
                theirs = fl.FllImporter().from_string(fll)
            except Exception:  # what FLL cannot express
                continue
            same = "\n".join(line for line in fll.splitlines()  # but the names and comments
                             if not line.lstrip().startswith(("#", "Engine:", "description:")))
            if same in seen:
                continue
            seen.add(same)
            yield Case(f"{path.relative_to(ROOT / 'rulesets').with_suffix('')}/{b.name}", engine,
                       (b.name,), theirs)
    examples = Path(str(resources.files("fuzzylite") / "examples"))
    for path in sorted(examples.rglob("*.fll")):
        try:
            engine = compile_ruleset(import_ruleset(path))
        except Exception:  # a feature we lack (tests/test_conformance.py names them)
            continue
        theirs = fl.FllImporter().from_string(path.read_text(encoding="utf-8"))
        yield Case(f"fl:{path.relative_to(examples).with_suffix('')}", engine,
                   tuple(engine.tables), theirs)


def inputs(case: Case, n: int, seed: int = 0) -> np.ndarray:
    """(n, I) inputs inside the universes (infinite ends replaced by +-10)."""
    universes = case.engine.behaviour(case.behaviours[0]).inputs.universes
    low = np.where(np.isfinite(universes[:, 0]), universes[:, 0], -10.0)
    high = np.where(np.isfinite(universes[:, 1]), universes[:, 1], 10.0)
    return np.random.default_rng(seed).uniform(low, high, (n, len(low)))


def ours(case: Case, x: np.ndarray) -> dict[str, Callable[[], object]]:
    """Our four calls on ``x`` (the single ones on its first rows, one call per row)."""
    names = case.engine.behaviour(case.behaviours[0]).input_names
    dicts = [dict(zip(names, row, strict=True)) for row in x[:200].tolist()]
    rows = list(x[:200])
    return {
        "dict": lambda: [case.engine.infer(d, behaviour=b) for d in dicts for b in case.behaviours],
        "row": lambda: [case.engine.infer(r, behaviour=b) for r in rows for b in case.behaviours],
        **{f"{n // 1000}k": (lambda n=n: [case.engine.infer(x[:n], behaviour=b)
                                          for b in case.behaviours]) for n in SIZES}}


def theirs(case: Case, x: np.ndarray) -> dict[str, Callable[[], object]]:
    """Pyfuzzylite's calls: one sample by its variables' values, batches by input_values."""
    engine = case.theirs
    variables = engine.input_variables  # type: ignore[attr-defined]

    def one() -> None:
        for row in x[:200].tolist():
            for variable, value in zip(variables, row, strict=True):
                variable.value = value
            engine.process()  # type: ignore[attr-defined]

    def batch(n: int) -> None:
        engine.input_values = x[:n]  # type: ignore[attr-defined]
        engine.process()  # type: ignore[attr-defined]

    return {"dict": one, "row": one, **{f"{n // 1000}k": (lambda n=n: batch(n)) for n in SIZES}}


def measure(case: Case, repeats: int, clock: Callable[[], float]) -> dict[str, tuple[float, float]]:
    """Per call: seconds per sample (single) or rows per second (batches), ours and theirs."""
    x = inputs(case, max(SIZES))
    mine, yours = ours(case, x), theirs(case, x)
    out = {}
    for key in mine:
        single = key in ("dict", "row")
        reps = repeats if single else max(1, repeats // (2 if key == "10k" else 3))
        a = systems.median_time(mine[key], reps, clock)
        b = systems.median_time(yours[key], reps, clock)
        out[key] = (a / 200, b / 200) if single else (int(key[:-1]) * 1000 / a, int(key[:-1]) * 1000 / b)
    return out


def main(argv: list[str] | None = None) -> int:
    """Print one line per system and the medians of the ratios."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--only", default="", help="systems whose name contains this")
    parser.add_argument("--wall", action="store_true", help="wall time (default: CPU time)")
    parser.add_argument("--json", type=Path, help="also write the figures here (docs/performance/)")
    args = parser.parse_args(argv)
    clock = time.perf_counter if args.wall else time.process_time
    repeats = 3 if args.quick else 7
    print(f"{'system':48} {'dict us':>8} {'fl us':>7} {'x':>5} {'row us':>7} {'x':>5} "
          f"{'10k r/s':>9} {'fl r/s':>9} {'x':>5} {'100k r/s':>9} {'fl r/s':>9} {'x':>5}")
    ratios: dict[str, list[float]] = {"dict": [], "row": [], "10k": [], "100k": []}
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for case in cases():
            if args.only not in case.name:
                continue
            m = measure(case, repeats, clock)
            r = {k: (m[k][1] / m[k][0] if k in ("dict", "row") else m[k][0] / m[k][1]) for k in m}
            for k, v in r.items():
                ratios[k].append(v)
            rows.append({"system": case.name, **{k: {"ours": m[k][0], "pyfuzzylite": m[k][1]}
                                                 for k in m}})
            print(f"{case.name[:48]:48} {m['dict'][0] * 1e6:8.1f} {m['dict'][1] * 1e6:7.1f} "
                  f"{r['dict']:5.1f} {m['row'][0] * 1e6:7.1f} {r['row']:5.1f} "
                  f"{m['10k'][0]:9.0f} {m['10k'][1]:9.0f} {r['10k']:5.1f} "
                  f"{m['100k'][0]:9.0f} {m['100k'][1]:9.0f} {r['100k']:5.1f}", flush=True)
    for k, v in ratios.items():
        if v:
            print(f"{k:5}: median ratio {statistics.median(v):.1f}x, slowest {min(v):.2f}x "
                  f"over {len(v)} systems")
    if args.json:
        systems.write_json(args.json, {
            "command": "python benchmarks/bench_small_systems.py" + (" --quick" if args.quick else ""),
            "clock": "wall" if args.wall else "cpu",
            "units": {"dict": "seconds per call", "row": "seconds per call",
                      "10k": "rows per second", "100k": "rows per second"},
            "systems": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
