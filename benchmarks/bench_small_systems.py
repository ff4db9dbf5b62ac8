"""Small systems through the public API, beside pyfuzzylite: every shipped ruleset and corpus engine.

Run in a virtualenv with pyfuzzylite 8 (it pins numpy < 2), e.g. ``python
benchmarks/bench_small_systems.py`` (``--quick`` for fewer repeats, ``--only tipper`` to
filter, ``--wall`` for wall time instead of CPU time).  Not part of the test suite.

Systems: each behaviour of every ruleset under ``rulesets/`` that loads (pyfuzzylite runs its
FLL export; a behaviour exported as an earlier one, but for its names, is skipped) and every engine of
pyfuzzylite's own examples (read in place from the installed wheel, never copied) that our
importer takes (pyfuzzylite runs the file).  Per system, what a
user calls: ``Engine.infer`` on a ``{name: float}`` dict, on one row (I,), and on batches of
10,000 and 100,000 rows (N, I), by the default numpy backend and, where numba is installed, the
numba one (the same numbers); pyfuzzylite sets each input variable's value and calls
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


def ours(case: Case, x: np.ndarray, backend: str = "numpy") -> dict[str, Callable[[], object]]:
    """Our four calls on ``x`` (the single ones on its first rows, one call per row)."""
    engine = Engine(case.engine.tables, backend=backend)
    names = engine.behaviour(case.behaviours[0]).input_names
    dicts = [dict(zip(names, row, strict=True)) for row in x[:200].tolist()]
    rows = list(x[:200])
    return {
        "dict": lambda: [engine.infer(d, behaviour=b) for d in dicts for b in case.behaviours],
        "row": lambda: [engine.infer(r, behaviour=b) for r in rows for b in case.behaviours],
        **{f"{n // 1000}k": (lambda n=n: [engine.infer(x[:n], behaviour=b)
                                          for b in case.behaviours]) for n in SIZES}}


def numba_installed() -> bool:
    """Whether the numba backend can run here (its column is left out otherwise)."""
    try:
        Engine({}, backend="numba")
    except ImportError:
        return False
    return True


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


def measure(case: Case, repeats: int, clock: Callable[[], float], with_numba: bool
            ) -> dict[str, dict[str, float]]:
    """Per call: seconds per sample (single) or rows per second (batches), for ours (numpy),
    numba (if asked) and pyfuzzylite, timed one after the other in each repeat's turn."""
    x = inputs(case, max(SIZES))
    calls = {"ours": ours(case, x), "pyfuzzylite": theirs(case, x)}
    if with_numba:
        calls["numba"] = ours(case, x, "numba")
        for call in calls["numba"].values():  # compiled (or read from numba's cache) first
            call()
    out = {}
    for key in calls["ours"]:
        single = key in ("dict", "row")
        reps = repeats if single else max(1, repeats // (2 if key == "10k" else 3))
        seconds = {who: systems.median_time(c[key], reps, clock) for who, c in calls.items()}
        out[key] = {who: t / 200 if single else int(key[:-1]) * 1000 / t
                    for who, t in seconds.items()}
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
    with_numba = numba_installed()
    engines = ("ours", "numba") if with_numba else ("ours",)
    print("ratios: pyfuzzylite's cost over ours (numpy backend" +
          (", then numba's)" if with_numba else ")"))
    print(f"{'system':48} {'dict us':>8} {'fl us':>9} " + " ".join(
        f"{k + ' ' + e[:2]:>9}" for k in ("dict", "row", "10k", "100k") for e in engines))
    ratios: dict[tuple[str, str], list[float]] = {}
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for case in cases():
            if args.only not in case.name:
                continue
            m = measure(case, repeats, clock, with_numba)
            line = []
            for k, entry in m.items():
                for e in engines:
                    r = (entry["pyfuzzylite"] / entry[e] if k in ("dict", "row")
                         else entry[e] / entry["pyfuzzylite"])
                    ratios.setdefault((k, e), []).append(r)
                    line.append(f"{r:9.1f}")
            rows.append({"system": case.name, **m})
            print(f"{case.name[:48]:48} {m['dict']['ours'] * 1e6:8.1f} "
                  f"{m['dict']['pyfuzzylite'] * 1e6:9.1f} " + " ".join(line), flush=True)
    for (k, e), v in ratios.items():
        print(f"{k:5} {e:5}: median ratio {statistics.median(v):.1f}x, slowest {min(v):.2f}x "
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
