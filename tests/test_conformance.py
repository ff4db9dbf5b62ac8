"""Conformance with fuzzylite: the 61 engines shipped with pyfuzzylite 8.0.6 and their datasets.

Each ``fuzzylite/examples/**/X.fll`` of the installed wheel (GPL-3.0: read in place, never
copied) is imported with *our* importer and every row of ``X.fld`` evaluated with *our*
engine, batched; outputs must match within 1e-6, and nan only nan.  Engines needing a feature
we lack are skipped with the feature named; the first version's subset must pass.  Each
passing engine is exported back to FLL: re-imported it is the same model, and pyfuzzylite
running the export reproduces the dataset.  A JSON report of the counts is written to
pytest's temporary folder.

Run as a script on any folder of ``.fll``/``.fcl``/``.fis`` files with their ``.fld``
datasets, e.g. fuzzylite C++'s examples, which need the C++ firing threshold (an FCL or FIS
file takes its integral resolution from the ``.fll`` beside it, as neither can record it)::

    python tests/test_conformance.py DIR --threshold 1e-6 [--json REPORT]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import sys
import warnings
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.errors import ConfigError
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.interop import export_ruleset, import_ruleset

pytestmark = pytest.mark.conformance  # skipped without pyfuzzylite (conftest.py)

TOLERANCE = 1e-6
SUBSET = (
    "mamdani/simple_dimmer", "mamdani/obstacle_avoidance", "mamdani/octave/mamdani_tip_calculator",
    "terms/triangle", "terms/trapezoid", "terms/gaussian", "terms/bell", "terms/sigmoid",
    "terms/ramp", "terms/rectangle", "mamdani/matlab/mam21", "mamdani/matlab/mam22",
    "mamdani/matlab/shower", "mamdani/matlab/tank", "mamdani/matlab/tank2",
    "mamdani/matlab/tipper", "mamdani/matlab/tipper1",
    "takagi_sugeno/simple_dimmer", "takagi_sugeno/obstacle_avoidance",
    "takagi_sugeno/octave/cubic_approximator", "takagi_sugeno/octave/heart_disease_risk",
    "takagi_sugeno/octave/linear_tip_calculator", "terms/constant", "terms/linear",
    "takagi_sugeno/matlab/fpeaks", "takagi_sugeno/matlab/invkine1",
    "takagi_sugeno/matlab/invkine2", "takagi_sugeno/matlab/membrn1",
    "takagi_sugeno/matlab/membrn2", "takagi_sugeno/matlab/slbb", "takagi_sugeno/matlab/slcp",
    "takagi_sugeno/matlab/slcp1", "takagi_sugeno/matlab/sugeno1",
    "takagi_sugeno/matlab/tanksg", "takagi_sugeno/matlab/tippersg")
"""The first version's feature subset: 17 Mamdani and 18 Takagi-Sugeno engines."""

BLOCKED: dict[str, str] = {}
"""Subset engines waiting for an engine feature (reported to the lead), with what they need."""

STALE = {"terms/discrete": "pyfuzzylite 8.0.6 itself reproduces only 351 of its 1,024 rows "
                            "(the dataset predates its Discrete)"}
"""Engines whose datasets pyfuzzylite does not reproduce: compared with its own outputs."""

SKIPPED = {
    "mamdani/laundry": "chained engines",
    "mamdani/simple_dimmer_chained": "chained engines",
    "mamdani/simple_dimmer_inverse": "chained engines", "terms/function": "Function",
    "takagi_sugeno/approximation": "lock-previous; Function; hedge 'any'",
    "takagi_sugeno/matlab/juggler": "term names repeated"}
"""The engines skipped today, each with (some of) the features it needs, '; '-separated."""
PASSING, PASSING_ROWS = 55, 54_602
"""How many engines and rows pass today: all but :data:`SKIPPED`."""

QUIRKS = {"takagi_sugeno/matlab/juggler": "term names repeated in one variable (fuzzylite "
                                          "takes the last) and an output range 0 0"}
"""Engines fuzzylite accepts although their files are inconsistent; we refuse them."""


@dataclass(frozen=True)
class Result:
    """How one engine did: ``status`` pass, fail or skip; ``rows`` checked, ``passed`` rows."""

    engine: str
    status: str
    rows: int = 0
    passed: int = 0
    worst: float = 0.0
    reason: str = ""


def check_engine(path: Path, name: str, threshold: float = 0.0, resolution: int = 1000,
                 known: str = "", recompute: bool = False) -> Result:
    """Import ``path`` (.fll or .fcl), run every row of its ``.fld``, compare the outputs.

    ``known``: why the engine may be refused although it uses no unsupported feature.
    ``recompute``: compare with pyfuzzylite's outputs on the dataset's inputs (:data:`STALE`).
    """
    try:
        ruleset = import_ruleset(path, activation_threshold=threshold, resolution=resolution,
                                 dialect="fuzzylite")  # a .fis is compared with fuzzylite
    except ConfigError as err:
        unsupported = all(d.code == "E081" for d in err.diagnostics)
        messages = dict.fromkeys(d.message for d in err.diagnostics)
        return Result(name, "skip" if unsupported or known else "fail",
                      reason=known or "; ".join(messages))
    columns, data = read_dataset(path.with_suffix(".fld"))
    engine = compile_ruleset(ruleset)
    inputs = [v.name for v in ruleset.behaviours[0].inputs]
    got = np.full((len(data), len(columns)), np.nan)
    got[:, :len(inputs)] = data[:, :len(inputs)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # nan outputs where no rule fires are expected here
        for behaviour in ruleset.behaviours:
            outputs = engine.infer(data[:, [columns.index(n) for n in inputs]],
                                   behaviour=behaviour.name)
            for j, output in enumerate(behaviour.outputs):
                got[:, columns.index(output.name)] = outputs[:, j]
    same, worst = compare(got, pyfuzzylite_rows(path, columns, data) if recompute else data)
    passed = int(same.all(axis=1).sum())
    return Result(name, "pass" if passed == len(data) else "fail", len(data), passed, worst)


def pyfuzzylite_rows(path: Path, columns: list[str], data: np.ndarray) -> np.ndarray:
    """The dataset's rows with the outputs pyfuzzylite computes for their inputs, running the
    FLL engine at ``path``."""
    import fuzzylite as fl

    engine = fl.FllImporter().from_string(path.read_text(encoding="utf-8"))
    count = len(engine.input_variables)
    engine.input_values = data[:, :count]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        engine.process()
    outputs = {v.name: np.atleast_1d(v.value) for v in engine.output_variables}
    return np.column_stack([data[:, :count], *(outputs[n] for n in columns[count:])])


def read_dataset(path: Path) -> tuple[list[str], np.ndarray]:
    """A .fld file: its column names and its rows (nan, inf and -inf allowed)."""
    header, *rows = path.read_text(encoding="utf-8").split("\n")
    return header.split(), np.array([[float(v) for v in row.split()] for row in rows
                                     if row.strip()])


def compare(got: np.ndarray, expected: np.ndarray) -> tuple[np.ndarray, float]:
    """Which values agree within the tolerance (nan only with nan, an infinity only with
    itself), and the worst gap."""
    with np.errstate(invalid="ignore"):
        same = (np.isnan(got) & np.isnan(expected)) | (got == expected) | \
            (np.abs(got - expected) <= TOLERANCE)
    gap = np.where(same, 0.0, np.nan_to_num(np.abs(got - expected), nan=np.inf))
    return same, float(gap.max(initial=0.0))


def _examples() -> Path | None:
    try:
        return Path(str(resources.files("fuzzylite") / "examples"))
    except ModuleNotFoundError:
        return None


EXAMPLES = _examples()
ENGINES = sorted(p.relative_to(EXAMPLES).with_suffix("").as_posix()
                 for p in EXAMPLES.rglob("*.fll")) if EXAMPLES else []


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Result]:
    """Every engine's result, computed once; the counts go to ``conformance.json``."""
    assert EXAMPLES is not None
    found = {name: check_engine(EXAMPLES / f"{name}.fll", name, known=QUIRKS.get(name, ""),
                                recompute=name in STALE) for name in ENGINES}
    report = tmp_path_factory.mktemp("conformance") / "conformance.json"
    report.write_text(json.dumps(summary(found.values()), indent=2), encoding="utf-8")
    print(f"\nconformance: {summary(found.values())['totals']} (report: {report})")
    return found


def summary(found: Iterable[Result]) -> dict[str, object]:
    """Counts of engines and rows by status, and every engine's result."""
    listed = list(found)
    passing = [r for r in listed if r.status == "pass"]
    totals = {"engines": len(listed), "passed": len(passing),
              "skipped": sum(r.status == "skip" for r in listed),
              "failed": sum(r.status == "fail" for r in listed),
              "rows": sum(r.rows for r in listed), "rows_passed": sum(r.passed for r in listed)}
    return {"totals": totals, "engines": [asdict(r) for r in listed]}


@pytest.mark.parametrize("name", ENGINES)
def test_engine(name: str, results: dict[str, Result]) -> None:
    result = results[name]
    if result.status == "skip":
        assert name not in SUBSET or name in BLOCKED, f"subset engine skipped: {result.reason}"
        pytest.skip(BLOCKED.get(name, result.reason))
    assert result.status == "pass", (f"{result.rows - result.passed} of {result.rows} rows "
                                     f"differ (worst by {result.worst:.3g}) {result.reason}")


@pytest.mark.parametrize("name", ENGINES)
def test_export_round_trip_and_fuzzylite_runs_it(name: str, results: dict[str, Result],
                                                 tmp_path: Path) -> None:
    """Import -> export -> import gives the same model, and pyfuzzylite, loading our export,
    reproduces the dataset."""
    if results[name].status != "pass":
        pytest.skip("its import does not pass")
    assert EXAMPLES is not None
    first = import_ruleset(EXAMPLES / f"{name}.fll")
    fll = export_ruleset(first, "fll")
    again = tmp_path / "again.fll"
    again.write_text(fll, encoding="utf-8")
    assert dataclasses.replace(import_ruleset(again), path="") == dataclasses.replace(first,
                                                                                      path="")
    columns, data = read_dataset(EXAMPLES / f"{name}.fld")
    expected = pyfuzzylite_rows(EXAMPLES / f"{name}.fll", columns, data) if name in STALE else data
    same, worst = compare(pyfuzzylite_rows(again, columns, data), expected)
    assert same.all(), f"{(~same.all(axis=1)).sum()} rows differ, worst by {worst:.3g}"


@pytest.mark.parametrize("name", sorted(STALE))
def test_stale_datasets_are_stale(name: str) -> None:
    """Pyfuzzylite itself does not reproduce these datasets, so they are checked against its
    outputs instead (:data:`STALE`)."""
    assert EXAMPLES is not None
    columns, data = read_dataset(EXAMPLES / f"{name}.fld")
    same, _ = compare(pyfuzzylite_rows(EXAMPLES / f"{name}.fll", columns, data), data)
    assert not same.all()


def test_the_corpus_is_the_one_we_expect(results: dict[str, Result]) -> None:
    """61 engines, the whole subset among them; 55 pass, and the others are skipped for the
    features :data:`SKIPPED` names."""
    assert len(ENGINES) == 61 and set(SUBSET) <= set(ENGINES)
    passing = [r for r in results.values() if r.status == "pass"]
    assert len(passing) == PASSING, sorted(r.engine for r in passing)
    assert sum(r.rows for r in passing) == PASSING_ROWS
    skipped = {r.engine: r.reason for r in results.values() if r.status == "skip"}
    assert set(skipped) == set(SKIPPED)
    assert all(feature.lower() in skipped[name].lower()
               for name, features in SKIPPED.items() for feature in features.split("; "))


def main(argv: list[str] | None = None) -> int:
    """Check every .fll/.fcl/.fis under a folder against its .fld; one line per engine."""
    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("folder", type=Path)
    parser.add_argument("--threshold", type=float, default=0.0,
                        help="activation threshold (fuzzylite C++: 1e-6)")
    parser.add_argument("--json", type=Path, help="also write the report here")
    args = parser.parse_args(argv)
    found = []
    files = [p for suffix in ("fll", "fcl", "fis") for p in args.folder.rglob(f"*.{suffix}")]
    for path in sorted(files):
        if path.with_suffix(".fld").is_file():
            name = path.relative_to(args.folder).as_posix()
            found.append(check_engine(path, name, args.threshold, _resolution(path)))
            result = found[-1]
            print(f"{result.status:4}  {name}: {result.passed}/{result.rows} rows"
                  + (f" (worst {result.worst:.3g})" if result.status == "fail" else "")
                  + (f"  {result.reason}" if result.reason else ""))
    report = summary(found)
    print(report["totals"])
    if args.json:
        args.json.write_text(json.dumps(report, indent=2), encoding="utf-8")
    return 0 if all(r.status != "fail" for r in found) else 1


def _resolution(path: Path) -> int:
    """An FCL or FIS engine's integral resolution, from the FLL beside it (1000 if none)."""
    fll = path.with_suffix(".fll")
    if path.suffix == ".fll" or not fll.is_file():
        return 1000
    found = re.search(r"defuzzifier:\s*\w+\s+(\d+)", fll.read_text(encoding="utf-8"))
    return int(found.group(1)) if found else 1000


if __name__ == "__main__":
    sys.exit(main())
