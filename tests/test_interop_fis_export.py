"""Export to MATLAB FIS: import → export → import keeps names, labels and numbers; what a
dialect would read otherwise is refused where the ruleset says it (E084); Octave's readfis and
evalfis(x, fis, 101) give fuzzyengine's numbers for the exported files (one Octave run)."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from octave_runs import TOOLKIT, evaluated_by_octave

from fuzzyengine.config.validation import load
from fuzzyengine.errors import ConfigError
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.interop import export_ruleset, import_ruleset, import_text
from fuzzyengine.model.declarations import Behaviour, Ruleset
from fuzzyengine.training.train import train
from fuzzyengine.training.worlds import load_training_world

ROOT = Path(__file__).parent.parent
EXAMPLES = ("cubic_approximator", "heart_disease_risk", "investment_portfolio",
            "linear_tip_calculator", "mamdani_tip_calculator", "sugeno_tip_calculator")
"""The toolkit's examples (two with codes .3: the power hedges ``^3`` and ``^(1/3)``)."""

NAMED = """[System]
Name='Tip-Calc'
Type='mamdani'
Version=2.0
NumInputs=3
NumOutputs=1
NumRules=4
AndMethod='prod'
OrMethod='probor'
ImpMethod='min'
AggMethod='sum'
DefuzzMethod='centroid'

[Input1]
Name='Food-Quality'
Range=[0 10]
NumMFs=3
MF1='About-Ten-Percent':'gaussmf',[1.5 0]
MF2='2nd':'gbellmf',[2 3 5]
MF3='if':'trapmf',[4 6 8 10]

[Input2]
Name='if'
Range=[-1 1]
NumMFs=2
MF1='a-b':'linzmf',[-0.5 0.5]
MF2='a_b':'linsmf',[-0.5 0.5]

[Input3]
Name='2nd'
Range=[0 1]
NumMFs=2
MF1='lo':'zmf',[0.2 0.8]
MF2='hi':'pimf',[0.1 0.4 0.6 0.9]

[Output1]
Name='Tip Percent'
Range=[0 30]
NumMFs=3
MF1='About-Ten-Percent':'trimf',[0 5 12]
MF2='average':'gauss2mf',[2 12 3 16]
MF3='generous':'dsigmf',[2 20 3 28]

[Rules]
1 1 0, 1 (1) : 2
2 -2 1, 2 (0.5) : 1
3 0 -2, 3 (1) : 1
-1 2 2, 2 (0.25) : 2
"""


def _rows(ruleset: Ruleset, behaviour: Behaviour, n: int, seed: int) -> np.ndarray:
    low, high = np.array([v.universe for v in behaviour.inputs]).T
    return low + np.random.default_rng(seed).random((n, len(low))) * (high - low)


def _infer(ruleset: Ruleset, rows: np.ndarray, behaviour: str | None = None) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # declared no-rule-fired warnings
        return compile_ruleset(ruleset).infer(rows, behaviour=behaviour)


def _reimported(tmp_path: Path, ruleset: Ruleset, dialect: str,
                behaviour: str | None = None) -> Ruleset:
    path = tmp_path / f"{ruleset.name}-{behaviour}.fis"
    path.write_text(export_ruleset(ruleset, "fis", behaviour, dialect=dialect), encoding="utf-8")
    return import_ruleset(path, dialect=dialect)


def _document(text: str, dialect: str) -> dict[str, object]:
    """The imported document without its first comment (which names the file)."""
    return yaml.safe_load(import_text(text, "fis", "x.fis", dialect=dialect))  # type: ignore[no-any-return]


def test_import_export_import_is_the_identity_on_names_labels_and_rules(tmp_path: Path) -> None:
    first = _document(NAMED, "matlab")
    ruleset = import_ruleset(_write(tmp_path, "named.fis", NAMED))
    exported = export_ruleset(ruleset, "fis")
    assert _document(exported, "matlab") == first
    # the names are written back as the file had them
    assert "Name='Food-Quality'" in exported and "MF3='if':'trapmf',[4 6 8 10]" in exported
    assert "Name='Tip Percent'" in exported and "MF1='a-b':'linzmf',[-0.5 0.5]" in exported
    behaviour = first["behaviours"]["Tip_Calc"]  # type: ignore[index]
    assert behaviour["inputs"]["Food_Quality"]["terms"]["_2nd"]["label"] == "2nd"
    assert behaviour["inputs"]["if_"]["terms"]["a_b_2"]["label"] == "a-b"


def test_round_trip_gives_the_same_numbers(tmp_path: Path) -> None:
    ruleset = import_ruleset(_write(tmp_path, "named.fis", NAMED))
    again = _reimported(tmp_path, ruleset, "matlab")
    rows = _rows(ruleset, ruleset.behaviours[0], 200, 1)
    np.testing.assert_allclose(_infer(again, rows), _infer(ruleset, rows), rtol=0, atol=1e-12)
    tipper = load(ROOT / "rulesets/examples/tipper.yaml")
    rows = _rows(tipper, tipper.behaviours[0], 200, 2)
    np.testing.assert_allclose(_infer(_reimported(tmp_path, tipper, "matlab"), rows),
                               _infer(tipper, rows), rtol=0, atol=1e-12)


@pytest.mark.skipif(TOOLKIT is None, reason="needs the fuzzy-logic-toolkit's example files")
@pytest.mark.parametrize("name", EXAMPLES)
def test_toolkit_examples_round_trip_in_the_octave_dialect(name: str) -> None:
    assert TOOLKIT is not None
    text = (TOOLKIT / f"{name}.fis").read_text(encoding="utf-8")
    ruleset = import_ruleset(TOOLKIT / f"{name}.fis", dialect="octave")
    first, again = (_document(text, "octave"),
                    _document(export_ruleset(ruleset, "fis", dialect="octave"), "octave"))
    for document in (first, again):  # a Sugeno aggregation that merges nothing is the sum
        for behaviour in document["behaviours"].values():  # type: ignore[attr-defined]
            if behaviour["kind"] == "takagi_sugeno":
                assert behaviour["operators"].pop("aggregation") in ("max", "unbounded_sum")
    assert again == first


def _write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


SMALL = """kind: ruleset
name: small
behaviours:
  b:
    inputs:
      x:
        universe: [0, 1]
        terms:
          lo: {shape: left_shoulder, params: [0.3, 0.7]}
          hi: {shape: triangle, params: [0.3, 0.7, 1]}
      y:
        universe: [-1, 1]
        terms:
          neg: {shape: gaussian, params: [-1, 0.5]}
          pos: {shape: gaussian, params: [1, 0.5]}
    outputs:
      u:
        universe: [0, 1]
        terms:
          small: {shape: triangle, params: [0, 0.25, 0.5]}
          big: {shape: triangle, params: [0.5, 0.75, 1]}
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: default, value: 0.5}
    operators: {conjunction: min, disjunction: max, implication: min, aggregation: max}
    rules: |
      if x is lo and y is neg then u is small
      if x is hi or y is pos then u is big
"""
SUGENO = (SMALL.replace("small: {shape: triangle, params: [0, 0.25, 0.5]}",
                        "small: {shape: constant, params: [0.2]}")
          .replace("big: {shape: triangle, params: [0.5, 0.75, 1]}",
                   "big: {shape: constant, params: [0.8]}")
          .replace("{method: centroid, points: 101}", "{method: weighted_average}")
          .replace("    inputs:", "    kind: takagi_sugeno\n    inputs:", 1))


@pytest.mark.parametrize(("text", "change", "dialect", "where", "message"), [
    (SMALL, ("then u is small", "then u is very small"), "matlab", "u is very small",
     "the hedges 'very': MATLAB's codes have no hedges"),
    (SMALL, ("x is lo and", "x is very lo and"), "matlab", "x is very lo",
     "MATLAB's codes have no hedges (export with dialect octave)"),
    (SMALL, ("x is lo and", "x is extremely lo and"), "octave", "x is extremely lo",
     "very or somewhat, repeated"),
    (SMALL, ("x is lo and", "x is very very very very lo and"), "octave", "x is very very",
     "the power 16"),
    (SMALL, ("x is lo and", "x is ^3 very lo and"), "octave", "x is ^3 very lo",
     "very or somewhat, repeated, or one ^h"),
    (SMALL, ("x is lo and", "x is ^0.25 lo and"), "octave", "x is ^0.25 lo", "the power 0.25"),
    (SMALL, ("then u is small", "then u is very small"), "octave", "u is very small",
     "Octave hedges a Mamdani output set"),
    (SMALL, ("conjunction: min", "conjunction: einstein_product"), "matlab", "{conjunction",
     "AndMethod einstein_product: matlab has no such method"),
    (SMALL, ("conjunction: min", "conjunction: drastic_product"), "octave", "{conjunction",
     "AndMethod drastic_product: the toolkit's drastic_product of more than two degrees"),
    (SMALL, ("disjunction: max", "disjunction: nilpotent_maximum"), "octave", "{conjunction",
     "OrMethod nilpotent_maximum"),
    (SMALL, ("{shape: gaussian, params: [-1, 0.5]}", "{shape: cosine, params: [-1, 0.5]}"),
     "matlab", "neg:", "a cosine term: no FIS membership function"),
    (SMALL, ("[-1, 0.5]}", "[-1, 0.5], height: 0.5}"), "matlab", "neg:",
     "a term of height 0.5"),
    (SMALL, ("{method: centroid, points: 101}", "{method: centroid_midpoint, resolution: 101}"),
     "matlab", "{method", "centroid_midpoint is not a matlab DefuzzMethod"),
    (SMALL, ("{method: centroid, points: 101}", "{method: centroid_trapezoidal, points: 101}"),
     "matlab", "{method", "export with dialect octave"),
    (SMALL, ("{method: centroid, points: 101}", "{method: centroid, points: 51}"), "matlab",
     "{method", "centroid on 51 points"),
    (SMALL, ("{method: centroid, points: 101}", "{method: bisector, points: 101}"), "octave",
     "{method", "bisector is not a octave DefuzzMethod"),
    (SMALL, ("{method: centroid, points: 101}", "{method: centroid, points: 101}"), "octave",
     "{method", "centroid is not a octave DefuzzMethod; export with dialect matlab"),
    (SMALL, ("aggregation: max}", "aggregation: max, activation_threshold: 0.1}"), "matlab",
     "{conjunction", "an activation threshold"),
    (SMALL, ("if x is lo and y is neg", "if x is lo and (y is neg or x is hi)"), "matlab",
     "y is neg or", "a nested premise"),
    (SMALL, ("if x is lo and y is neg", "if x is lo and x is hi"), "matlab", "x is hi then",
     "'x' twice in one premise"),
    (SMALL, ("      x:\n", "      x:\n        label: 'x axis'\n"), "octave", "x:",
     "the name 'x axis' holds ' '"),
    (SMALL, ("      x:\n", "      x:\n        label: 'a#b'\n"), "matlab", "x:",
     "the name 'a#b' holds '#'"),
    (SMALL, ("    rules:", "    out_of_range: {action: evaluate}\n    rules:"), "octave", "x:",
     "a ramp or shoulder of 'x' with out_of_range evaluate"),
    (SMALL, ("[0.3, 0.7, 1]", "[0.3, 1, 1]"), "octave", "x:",
     "the trimf 'hi' [0.3 1 1]: Octave's readfis refuses it"),
    (SUGENO, ("then u is big", "then u is small"), "matlab", "u is small",
     "'u is small' concluded by two rules under aggregation max: MATLAB adds every Sugeno rule"),
    (SUGENO.replace("[0.8]", "[0.2]"), ("u is big\n", "u is big\n      if y is neg then u is small\n"),
     "octave", "u:", "two MFs of 'u' at 0.2"),
])
def test_what_the_dialect_reads_otherwise_is_refused_where_written(
        tmp_path: Path, text: str, change: tuple[str, str], dialect: str, where: str,
        message: str) -> None:
    changed = text.replace(*change, 1)
    if dialect == "octave" and "method" not in change[0]:  # Octave's centroid, to reach the rest
        changed = changed.replace("method: centroid,", "method: centroid_trapezoidal,")
    ruleset = load(_write(tmp_path, "r.yaml", changed))
    with pytest.raises(ConfigError) as caught:
        export_ruleset(ruleset, "fis", dialect=dialect)
    found = caught.value.diagnostics[0]
    assert found.code == "E084" and message in found.message, found.message
    line = changed.splitlines()[found.location.line - 1]
    assert line[found.location.column - 1:].startswith(where), (line, found.location)


def test_a_fis_file_holds_one_behaviour() -> None:
    ruleset = load(ROOT / "rulesets/examples/priority_selector.yaml")
    with pytest.raises(ConfigError) as caught:
        export_ruleset(ruleset, "fis")
    assert "export one with --behaviour NAME" in caught.value.diagnostics[0].message
    assert "[Rules]" in export_ruleset(ruleset, "fis", "seek")


# --- against Octave ----------------------------------------------------------------------



def _trapezoidal(ruleset: Ruleset) -> Ruleset:
    """``ruleset`` with Octave's centroid (its ``centroid``s become ``centroid_trapezoidal``)."""
    def output(o: object) -> object:
        d = o.defuzzifier  # type: ignore[attr-defined]
        method = "centroid_trapezoidal" if d.method == "centroid" else d.method
        return dataclasses.replace(o, defuzzifier=dataclasses.replace(d, method=method))  # type: ignore[call-overload]
    return dataclasses.replace(ruleset, behaviours=tuple(
        dataclasses.replace(b, outputs=tuple(map(output, b.outputs)))  # type: ignore[arg-type]
        for b in ruleset.behaviours))


def _learned_cartpole(folder: Path) -> Ruleset:
    """The cart-pole trained for a few short trials: 162 learned per-rule centres."""
    world = load_training_world(ROOT / "worlds/cartpole.yaml")
    train(ROOT / "rulesets/cartpole/cartpole.yaml", folder, 3,
          world=dataclasses.replace(world, max_steps=200, stop_at_max_steps=False), trials=5)
    return load(folder / "learned.yaml")


@pytest.fixture(scope="module", name="octave")
def octave_fixture(tmp_path_factory: pytest.TempPathFactory
                   ) -> tuple[Path, dict[str, tuple[Ruleset, str | None]]]:
    """A folder of NAME.fis (exported for Octave), NAME.in.csv and Octave's NAME.out.csv, and
    the ruleset (and behaviour) each was exported from."""
    if TOOLKIT is None:
        pytest.skip("needs octave's fuzzy-logic-toolkit (apt install octave-fuzzy-logic-toolkit)")
    folder = tmp_path_factory.mktemp("octave-export")
    priority = _trapezoidal(load(ROOT / "rulesets/examples/priority_selector.yaml"))
    exports: dict[str, tuple[Ruleset, str | None]] = {
        "tipper": (_trapezoidal(load(ROOT / "rulesets/examples/tipper.yaml")), None),
        "avoid": (priority, "avoid"), "seek": (priority, "seek"),
        "cartpole": (_learned_cartpole(folder / "cartpole"), None),
        **{name: (import_ruleset(TOOLKIT / f"{name}.fis", dialect="octave"), None)
           for name in EXAMPLES}}
    texts = {name: export_ruleset(ruleset, "fis", behaviour, dialect="octave")
             for name, (ruleset, behaviour) in exports.items()}
    evaluated_by_octave(folder, texts, np.random.default_rng(18))
    return folder, exports


@pytest.mark.octave
@pytest.mark.parametrize("name", ("tipper", "avoid", "seek", "cartpole", *EXAMPLES))
def test_octave_evaluates_the_export_as_fuzzyengine(
        octave: tuple[Path, dict[str, tuple[Ruleset, str | None]]], name: str) -> None:
    folder, exports = octave
    ruleset, behaviour = exports[name]
    rows = np.loadtxt(folder / f"{name}.in.csv", delimiter=",", ndmin=2)
    theirs = np.loadtxt(folder / f"{name}.out.csv", delimiter=",", ndmin=2)
    np.testing.assert_allclose(_infer(ruleset, rows, behaviour), theirs, rtol=0, atol=1e-6,
                               err_msg=name)
