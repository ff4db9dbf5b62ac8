"""Export to FLL/FCL: pyfuzzylite runs the export with our outputs; round trips; refusals."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path
from typing import TypeVar

import numpy as np
import pytest

from fuzzyengine.config.validation import load
from fuzzyengine.errors import ConfigError
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.interop import export_ruleset, import_ruleset
from fuzzyengine.model.declarations import Ruleset, Variable

try:
    import fuzzylite as fl
except ModuleNotFoundError:  # the tests here are skipped then (conftest.py)
    fl = None
V = TypeVar("V", bound=Variable)

ROOT = Path(__file__).parent.parent
FIXTURES = Path(__file__).parent / "fixtures" / "interop"

# Two inputs covered everywhere (so every rule base below is valid) and two outputs.
SMALL = """kind: ruleset
name: small
behaviours:
  b:
    inputs:
      x:
        universe: [0, 1]
        terms:
          lo: {shape: left_shoulder, params: [0.3, 0.7]}
          hi: {shape: right_shoulder, params: [0.3, 0.7]}
      y:
        universe: [-1, 1]
        terms:
          neg: {shape: ramp, params: [0.5, -0.5]}
          pos: {shape: ramp, params: [-0.5, 0.5]}
    outputs:
      u:
        universe: [0, 1]
        OUTPUT_U
        no_rule_fired: {action: default, value: 0}
      w:
        universe: [-1, 1]
        OUTPUT_W
        no_rule_fired: {action: default, value: 0}
    operators: OPERATORS
    rules: |
RULES
"""
NAMED = ("terms: {small: {shape: triangle, params: [0, 0.25, 0.5]}, "
         "big: {shape: gaussian, params: [0.75, 0.1]}}\n        "
         "defuzzifier: {method: centroid_midpoint, resolution: 300}")
NAMED_W = NAMED.replace("0, 0.25, 0.5", "-1, -0.5, 0").replace("0.75, 0.1", "0.5, 0.2")


def small(tmp_path: Path, rules: str, operators: str = "{}", u: str = NAMED,
          w: str = NAMED_W) -> Ruleset:
    """The SMALL ruleset with these rules, operators and outputs, loaded as users load."""
    text = (SMALL.replace("OPERATORS", operators).replace("OUTPUT_U", u).replace("OUTPUT_W", w)
            .replace("RULES", "\n".join(f"      {line}" for line in rules.strip().split("\n"))))
    path = tmp_path / "small.yaml"
    path.write_text(text, encoding="utf-8")
    return load(path)


def our_outputs(ruleset: Ruleset, x: np.ndarray) -> tuple[np.ndarray, list[str]]:
    engine = compile_ruleset(ruleset)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # declared no-rule-fired warnings
        got = [engine.infer(x, behaviour=b.name) for b in ruleset.behaviours]
    return np.column_stack(got), [o.name for b in ruleset.behaviours for o in b.outputs]


def fuzzylite_outputs(fll: str, x: np.ndarray, names: list[str]) -> np.ndarray:
    """Pyfuzzylite's outputs (N, len(names)) for the FLL text ``fll`` at inputs ``x``."""
    engine = fl.FllImporter().from_string(fll)
    engine.input_values = x
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its 0/0 where nothing fires
        engine.process()
    values = {o.name: np.atleast_1d(o.value) for o in engine.output_variables}
    return np.column_stack([values[name] for name in names])


def assert_fuzzylite_agrees(ruleset: Ruleset, behaviour: str | None = None, n: int = 1000) -> str:
    """Export to FLL; pyfuzzylite's outputs equal ours within 1e-9 at ``n`` seeded random
    inputs in the universes (nan only equals nan).  Returns the FLL."""
    fll = export_ruleset(ruleset, "fll", behaviour)
    if behaviour is not None:
        ruleset = dataclasses.replace(ruleset, behaviours=(ruleset.behaviour(behaviour),))
    inputs = ruleset.behaviours[0].inputs
    low, high = np.array([v.universe for v in inputs]).T
    x = low + np.random.default_rng(7).random((n, len(inputs))) * (high - low)
    ours, names = our_outputs(ruleset, x)
    np.testing.assert_allclose(fuzzylite_outputs(fll, x, names), ours, rtol=0, atol=1e-9)
    return fll


def errors_of(ruleset: Ruleset, fmt: str = "fll", behaviour: str | None = None) -> list[str]:
    with pytest.raises(ConfigError) as caught:
        export_ruleset(ruleset, fmt, behaviour)
    return [f"{Path(d.location.file).name}:{d.location.line}:{d.location.column}: {d.code}: "
            f"{d.message}" for d in caught.value.diagnostics]


@pytest.mark.conformance
@pytest.mark.parametrize("name", ["tipper.fll", "dimmer.fll", "tipper.fcl"])
def test_fuzzylite_runs_the_export_of_imported_engines(name: str) -> None:
    assert_fuzzylite_agrees(import_ruleset(FIXTURES / name))


@pytest.mark.conformance
def test_points_centroid_becomes_a_widened_midpoint_centroid(tmp_path: Path) -> None:
    """Centroid on 51 points over [0, 1] = fuzzylite's Centroid 51 over [-0.01, 1.01]."""
    ruleset = small(tmp_path, "if x is lo then u is small, w is small\nif x is hi then u is big, "
                    "w is big", u=NAMED.replace("centroid_midpoint, resolution: 300",
                                                "centroid, points: 51"))
    fll = assert_fuzzylite_agrees(ruleset)
    assert "  range: -0.01 1.01\n" in fll and "  defuzzifier: Centroid 51\n" in fll
    assert "  term: lo Ramp 0.7 0.3\n  term: hi Ramp 0.3 0.7\n" in fll  # the shoulders
    assert "  default: 0\n" in fll and "  lock-range: true\n" in fll  # out_of_range: clamp


@pytest.mark.conformance
def test_fuzzylite_runs_the_example_tipper() -> None:
    assert_fuzzylite_agrees(load(ROOT / "rulesets" / "examples" / "tipper.yaml"))


@pytest.mark.conformance
@pytest.mark.parametrize("behaviour", ["avoidance", "goal_seeking"])
def test_fuzzylite_runs_the_learned_navigator(behaviour: str) -> None:
    ruleset = load(ROOT / "rulesets" / "navigator" / "ruleset.yaml")
    fll = assert_fuzzylite_agrees(ruleset, behaviour, n=300)
    assert "  term: at_0_2 Triangle 0.15000000000000002 0.2 0.25\n" in fll


@pytest.mark.conformance
def test_per_rule_centres_become_terms(tmp_path: Path) -> None:
    """One term per distinct centre; under a weighted method with max aggregation one per
    rule, else fuzzylite 8 would merge two rules' weights at the same centre."""
    u = ("rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.5}\n        "
         "defuzzifier: {method: centroid, points: 51}")
    w = ("rule_sets: {shape: gaussian, half_width: 0.2, initial_centre: 0}\n        "
         "defuzzifier: {method: weighted_average}")
    ruleset = small(tmp_path, "grid x, y then u is ?, w is ?\n"
                    "if x is lo and y is neg then u is 0.25, w is 0.4\n"
                    "if x is lo and y is pos then u is 0.25, w is 0.4", u=u, w=w)
    fll = assert_fuzzylite_agrees(ruleset)
    terms = [line.split()[1] for line in fll.splitlines() if line.startswith("  term: at_")]
    assert terms == ["at_0_25", "at_0_5", "at_0_4_r1", "at_0_4_r2", "at_0_r3", "at_0_r4"]


@pytest.mark.conformance
def test_not_of_a_conjunction_by_de_morgan(tmp_path: Path) -> None:
    ruleset = small(tmp_path, "if not (x is lo and y is neg) then u is big\n"
                    "if x is lo and y is neg then u is small\n"
                    "if x is hi or y is pos then w is big\nif x is lo then w is small")
    fll = assert_fuzzylite_agrees(ruleset)
    assert "  rule: if x is not lo or y is not neg then u is big\n" in fll


def test_not_of_a_conjunction_needs_dual_norms(tmp_path: Path) -> None:
    ruleset = small(tmp_path, "if not (x is lo and y is neg) then u is big\n"
                    "if x is lo and y is neg then u is small\n"
                    "if x is lo then w is small\nif x is hi then w is big",
                    operators="{conjunction: product}")
    assert errors_of(ruleset) == [
        ("small.yaml:29:10: E084: cannot export: fuzzylite has no 'not (...)' of a compound "
         "premise; it can be rewritten only when the conjunction and disjunction are De Morgan "
         "duals (min/max, product/probabilistic_sum...)")]


@pytest.mark.conformance
def test_consequent_hedges_are_regrouped_for_the_cascade(tmp_path: Path) -> None:
    """Fuzzylite applies a conclusion's hedges to the ones after it: a rule whose hedges do
    not chain is split, one that chains is written with the differences."""
    ruleset = small(tmp_path, "if x is lo then u is very small, w is small\n"
                    "if x is hi then u is big, w is somewhat big")
    fll = assert_fuzzylite_agrees(ruleset)
    rules = [line for line in fll.splitlines() if line.startswith("  rule:")]
    assert rules == ["  rule: if x is lo then u is very small",
                     "  rule: if x is lo then w is small",
                     "  rule: if x is hi then u is big and w is somewhat big"]


def test_refusals_name_the_feature_and_place(tmp_path: Path) -> None:
    exact = small(tmp_path, "if x is lo then u is small, w is small\nif x is hi then u is big, "
                  "w is big", u=NAMED.replace("centroid_midpoint, resolution: 300",
                                              "centroid_exact").replace("gaussian", "ramp"))
    assert errors_of(exact) == [("small.yaml:20:22: E084: cannot export: centroid_exact has no "
                                 "fuzzylite equivalent; use centroid_midpoint with a resolution")]
    navigator = load(ROOT / "rulesets" / "navigator" / "ruleset.yaml")
    assert errors_of(navigator)[0].endswith(
        "E084: cannot export: behaviours 'avoidance' and 'goal_seeking' do not share the same "
        "inputs (and range policy) with distinct outputs, so they cannot be one engine; export "
        "one with --behaviour NAME (behaviour=NAME in Python)")


@pytest.mark.parametrize("fmt", ["fll", "fcl"])
def test_power_hedges_are_refused_where_written(fmt: str, tmp_path: Path) -> None:
    """Fuzzylite has no power hedge, in a premise or a conclusion."""
    ruleset = small(tmp_path, "if x is ^3 lo then u is small, w is small\nif x is hi then u is "
                    "big, w is ^0.5 big")
    assert errors_of(ruleset, fmt) == [("small.yaml:29:10: E084: cannot export: the power hedge "
                                        "'^3': fuzzylite has no power hedge")]
    ruleset = small(tmp_path, "if x is lo then u is small, w is small\nif x is hi then u is "
                    "big, w is ^0.5 big")
    assert errors_of(ruleset, fmt) == [("small.yaml:30:33: E084: cannot export: the power hedge "
                                        "'^0.5': fuzzylite has no power hedge")]


def test_names_fuzzylite_reads_as_functions_are_refused(tmp_path: Path) -> None:
    ruleset = small(tmp_path, "if x is lo then u is max, w is small\nif x is hi then u is big, "
                    "w is big", u=NAMED.replace("big:", "max: {shape: gaussian, params: [0, "
                                                "0.1]}, big:"))
    assert errors_of(ruleset) == [("small.yaml:29:23: E084: cannot export: 'max' cannot be a name "
                                   "in fuzzylite: its rule parser reads it as a keyword, hedge or "
                                   "function")]


@pytest.mark.parametrize(("name", "fmt"), [("tipper.fll", "fll"), ("dimmer.fll", "fll"),
                                           ("tipper.fcl", "fcl"), ("tipper.fll", "fcl")])
def test_round_trip_gives_the_same_model(name: str, fmt: str, tmp_path: Path) -> None:
    """Import -> export -> import: equal models.  FLL -> FCL is lossy by design: FCL carries
    no descriptions and no resolution (given back as the import option)."""
    first = import_ruleset(FIXTURES / name)
    again = tmp_path / f"again.{fmt}"
    again.write_text(export_ruleset(first, fmt), encoding="utf-8")
    second = import_ruleset(again, resolution=200 if name == "tipper.fll" else 1000)
    if fmt == "fcl" and name.endswith(".fll"):
        first = _without_descriptions(first)
    assert dataclasses.replace(second, path="") == dataclasses.replace(first, path="")


def _without_descriptions(ruleset: Ruleset) -> Ruleset:
    """``ruleset`` as FCL carries it: no descriptions."""
    def plain(variables: tuple[V, ...]) -> tuple[V, ...]:
        return tuple(dataclasses.replace(v, description="") for v in variables)
    behaviours = tuple(dataclasses.replace(b, description="", inputs=plain(b.inputs),
                                           outputs=plain(b.outputs)) for b in ruleset.behaviours)
    return dataclasses.replace(ruleset, behaviours=behaviours, description="")


def test_fcl_writes_iec_points_and_singletons() -> None:
    fcl = export_ruleset(import_ruleset(FIXTURES / "tipper.fcl"), "fcl")
    assert "  TERM good := (1, 0) (4, 1) (6, 1) (9, 0);\n" in fcl
    assert "  TERM poor := (0, 1) (4, 0);\n" in fcl
    assert "  TERM cheap := 5;\n  TERM average := 15;\n" in fcl
    assert "  METHOD : COGS;\n  ACCU : MAX;\n  DEFAULT := 0;\n" in fcl
    assert "  RULE 3 : if service is excellent and food is delicious then tip is generous " \
           "with 0.5;\n" in fcl
    typed = export_ruleset(import_ruleset(FIXTURES / "tipper.fll"), "fcl")
    assert "  TERM poor := Gaussian 0 1.5;\n" in typed
    assert "  TERM average := (10, 0) (15, 0.8) (20, 0);\n" in typed
    assert ("  METHOD : COG;\n  // at resolution 200 (midpoint rule); FCL cannot record it\n"
            in typed)


CURVES_FLL = """Engine: curves
InputVariable: x
  range: 0 1
  lock-range: false
  term: s SShape 0.1 0.6
  term: z ZShape 0.4 0.9
  term: hump PiShape 0.1 0.3 0.5 0.8
  term: spike Spike 0.5 0.4 0.8
  term: wave Cosine 0.5 0.6
  term: cave Concave 0.6 0.2
  term: ellipse SemiEllipse 0.9 0.1
  term: arc Arc 0.2 0.7
  term: dif SigmoidDifference 0.3 20 10 0.7
  term: prod SigmoidProduct 0.3 20 -10 0.7
  term: twin GaussianProduct 0.4 0.1 0.6 0.2
  term: step Binary 0.5 inf
  term: back Binary 0.5 -inf
  term: dots Discrete 0 0 0.2 1 0.5 0.4 1 0.1 0.9
OutputVariable: y
  range: 0 1
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 200
  default: nan
  term: lo ZShape 0.2 0.6
  term: mid PiShape 0.2 0.4 0.6 0.8
  term: hi Arc 0.4 1
RuleBlock:
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if x is s or x is step then y is hi
  rule: if x is z and x is back then y is lo
  rule: if x is hump or x is spike or x is wave then y is mid
  rule: if x is cave or x is ellipse or x is arc then y is lo
  rule: if x is dif and x is prod or x is twin then y is hi
  rule: if x is dots then y is mid
"""
"""Every curve fuzzylite has and the first version had not (SemiEllipse written backwards:
fuzzylite takes it between the smaller and the larger end), and a Discrete of height 0.9."""


@pytest.mark.conformance
@pytest.mark.parametrize("fmt", ["fll", "fcl"])
def test_the_curves_round_trip_and_pyfuzzylite_agrees(fmt: str, tmp_path: Path) -> None:
    """FLL -> ours -> FLL/FCL -> ours: the same model; and pyfuzzylite on the FLL gives our
    outputs (every curve's formula and parameter order, in and out)."""
    source = tmp_path / "curves.fll"
    source.write_text(CURVES_FLL, encoding="utf-8")
    first = import_ruleset(source)
    shapes = [t.shape for t in first.behaviours[0].inputs[0].terms]
    assert shapes[:9] == ["s_shape", "z_shape", "pi_shape", "spike", "cosine", "concave",
                          "semi_ellipse", "arc", "sigmoid_difference"]
    assert first.behaviours[0].inputs[0].terms[6].params == (0.1, 0.9)
    dots = first.behaviours[0].inputs[0].terms[-1]
    assert (dots.shape, dots.params, dots.height) == ("discrete", (0, 0, 0.2, 1, 0.5, 0.4, 1, 0.1),
                                                      0.9)
    again = tmp_path / f"again.{fmt}"
    again.write_text(export_ruleset(first, fmt), encoding="utf-8")
    second = import_ruleset(again, resolution=200)
    assert dataclasses.replace(second, path="") == dataclasses.replace(first, path="")
    x = np.linspace(0.0, 1.0, 301)
    engine = fl.FllImporter().from_string(CURVES_FLL)
    engine.input_values = x[:, None]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        engine.process()
        ours = compile_ruleset(first).infer(x[:, None])[:, 0]
    np.testing.assert_allclose(ours, engine.output_variables[0].value, rtol=0, atol=1e-9)
