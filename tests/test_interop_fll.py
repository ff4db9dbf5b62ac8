"""FuzzyLite Language import: the YAML written, the model it builds, outputs, and diagnostics."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from fuzzyengine.dsl.statements import Atom, Or
from fuzzyengine.errors import ConfigError
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.interop import export_ruleset, import_file, import_ruleset, import_text

FIXTURES = Path(__file__).parent / "fixtures" / "interop"

# A minimal engine around one rule, to try one feature at a time.
ENGINE = """Engine: e
InputVariable: x
  range: 0 1
  term: a Triangle 0 0.5 1
OutputVariable: y
  range: 0 1
  aggregation: Maximum
  defuzzifier: Centroid
  term: b Triangle 0 0.5 1
RuleBlock:
  implication: Minimum
  rule: RULE
"""


def errors_of(text: str) -> list[str]:
    """Every diagnostic of importing ``text`` (as e.fll), rendered on one line."""
    with pytest.raises(ConfigError) as caught:
        import_text(text, "fll", "e.fll")
    return [f"{d.location}: {d.code}: {d.message}" for d in caught.value.diagnostics]


def with_rule(rule: str) -> str:
    return ENGINE.replace("RULE", rule)


def test_yaml_keeps_names_comments_and_descriptions() -> None:
    text = import_file(FIXTURES / "tipper.fll")
    assert text.startswith("# Imported from tipper.fll (FuzzyLite Language) by fuzzyengine.\n"
                           "# A small tipping engine, written for fuzzyengine's interop tests.\n")
    assert "          delicious: {shape: ramp, params: [7, 9]}  # full from 9 on\n" in text
    assert "      # the classic three rules, with hedges and a weight\n" in text
    data = yaml.safe_load(text)
    behaviour = data["behaviours"]["tipping"]
    assert data["description"] == "tip from service and food"
    assert behaviour["inputs"]["service"]["description"] == "quality of the service, 0 to 10"
    tip = behaviour["outputs"]["tip"]
    assert tip["defuzzifier"] == {"method": "centroid_midpoint", "resolution": 200}
    assert math.isnan(tip["no_rule_fired"]["value"]) and tip["no_rule_fired"]["action"] == "default"
    assert tip["terms"]["average"] == {"shape": "triangle", "params": [10, 15, 20], "height": 0.8}
    assert behaviour["operators"] == {"conjunction": "min", "disjunction": "max",
                                      "implication": "product", "aggregation": "max"}
    assert behaviour["out_of_range"] == {"action": "evaluate"}


def test_model_has_the_rules_hedges_and_weights() -> None:
    ruleset = import_ruleset(FIXTURES / "tipper.fll")
    (behaviour,) = ruleset.behaviours
    third = behaviour.rules[2]
    assert third.weight == 0.5
    assert third.premise == Or((Atom("service", "excellent"), Atom("food", "delicious", ("very",))))
    assert behaviour.output("tip").defuzzifier.resolution == 200  # type: ignore[union-attr]


def test_takagi_sugeno_outputs_by_hand() -> None:
    """Linear 0.5 0.25 0.2 = 0.5 ambient + 0.25 motion + 0.2, weighted by the rules' degrees."""
    ruleset = import_ruleset(FIXTURES / "dimmer.fll")
    high = ruleset.behaviours[0].output("power").term("high")  # type: ignore[union-attr]
    assert high.coefficients == (("ambient", 0.5), ("motion", 0.25)) and high.params == (0.2,)
    engine = compile_ruleset(ruleset)
    got = engine.infer(np.array([[0.25, 0.25], [0.375, 0.5], [0.0, 0.0]]))
    # (0.25, 0.25): only rule 1, at 1 * 0.5: high = 0.125 + 0.0625 + 0.2.
    # (0.375, 0.5): rule 1 at 0.5 * 1 (high = 0.5125), rule 2 at 0.5 (low = 0.25).
    # (0, 0): nothing fires, default 0.5.
    np.testing.assert_allclose(got[:, 0], [0.3875, (0.5 * 0.5125 + 0.5 * 0.25) / 1.0, 0.5])


def test_threshold_option_and_default_resolution() -> None:
    text = import_text(with_rule("if x is a then y is b"), "fll", "e.fll",
                       activation_threshold=1e-6)
    behaviour = yaml.safe_load(text)["behaviours"]["e"]
    assert behaviour["operators"]["activation_threshold"] == 1e-6
    assert "activation_threshold: 1.0e-06" in text  # YAML 1.1 needs the dot to read a float
    assert behaviour["outputs"]["y"]["defuzzifier"] == {"method": "centroid_midpoint",
                                                         "resolution": 1000}


def test_threshold_activation_is_our_threshold() -> None:
    text = with_rule("if x is a then y is b").replace("  implication:",
                                                      "  activation: Threshold >= 0.25\n"
                                                      "  implication:")
    operators = yaml.safe_load(import_text(text, "fll", "e.fll"))["behaviours"]["e"]["operators"]
    assert operators["activation_threshold"] == 0.25


def test_consequent_hedges_cascade_as_in_fuzzylite() -> None:
    """Fuzzylite hedges the degree in place, so later conclusions see the hedged degree."""
    text = with_rule("if x is a then y is very b and z is b and w is somewhat b")
    for name in ("z", "w"):
        text = text.replace("RuleBlock:", f"OutputVariable: {name}\n  range: 0 1\n"
                            "  aggregation: Maximum\n  defuzzifier: Centroid\n"
                            "  term: b Triangle 0 0.5 1\nRuleBlock:")
    rules = yaml.safe_load(import_text(text, "fll", "e.fll"))["behaviours"]["e"]["rules"]
    assert rules == "if x is a then y is very b, z is very b, w is somewhat very b\n"


def test_discrete_points_forming_shapes_are_imported() -> None:
    text = ENGINE.replace("term: b Triangle 0 0.5 1",
                          "term: b Discrete 0 0 0.2 0 0.5 1 1 0\n"
                          "  term: c Discrete 0 1 0.5 1 1 0 0.5\n"
                          "  term: d Discrete 0 0 0.5 0.6 1 0.6").replace("RULE",
                                                                           "if x is a then y is b")
    behaviour = yaml.safe_load(import_text(text, "fll", "e.fll"))["behaviours"]["e"]
    terms = behaviour["outputs"]["y"]["terms"]
    assert terms == {"b": {"shape": "triangle", "params": [0.2, 0.5, 1]},
                     "c": {"shape": "left_shoulder", "params": [0.5, 1], "height": 0.5},
                     "d": {"shape": "right_shoulder", "params": [0, 0.5], "height": 0.6}}


def test_two_rule_blocks_are_two_behaviours() -> None:
    text = ENGINE.replace("RuleBlock:", "OutputVariable: z\n  range: 0 1\n"
                          "  defuzzifier: WeightedAverage\n  term: k Constant 0.5\nRuleBlock: m")
    text = (text.replace("RULE", "if x is a then y is b")
            + "RuleBlock: ts\n  rule: if x is a then z is k\n")
    behaviours = yaml.safe_load(import_text(text, "fll", "e.fll"))["behaviours"]
    assert {name: (b["kind"], list(b["outputs"])) for name, b in behaviours.items()} == {
        "m": ("mamdani", ["y"]), "ts": ("takagi_sugeno", ["z"])}


def test_rectangle_ends_are_sorted_and_lock_range_clamps() -> None:
    text = (ENGINE.replace("term: b Triangle 0 0.5 1", "term: b Rectangle 0.8 0.2")
            .replace("  range: 0 1\n  term: a", "  range: 0 1\n  lock-range: true\n  term: a")
            .replace("  aggregation:", "  lock-range: true\n  default: 7\n  aggregation:")
            .replace("RULE", "if x is a then y is b"))
    behaviour = yaml.safe_load(import_text(text, "fll", "e.fll"))["behaviours"]["e"]
    assert behaviour["outputs"]["y"]["terms"]["b"] == {"shape": "rectangle", "params": [0.2, 0.8]}
    assert behaviour["out_of_range"] == {"action": "clamp"}
    assert behaviour["outputs"]["y"]["no_rule_fired"]["value"] == 1  # default 7 clamped


@pytest.mark.parametrize(("text", "expected"), [
    ("Engine: e\nInputVariable x\n", "e.fll:2:15: E080: expected ':', found 'x'"),
    ("Engine: e\nInputVariable: x\n  rnage: 0 1\n",
     ("e.fll:3:3: E080: 'rnage' is not a key of InputVariable; expected one of description, "
      "enabled, range, lock-range, term")),
    ("Engine: e\nInputVariable: x\n  range: 1 0\n",
     "e.fll:3:10: E082: a range must be finite with low < high; found 1 0"),
    ("Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5 one\n",
     "e.fll:4:26: E082: term parameter 'one' is not a number"),
    ("Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Triangle 0 1 0.5\n",
     "e.fll:4:9: E082: triangle needs a <= b <= c; found [0, 1, 0.5]"),
    ("Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Function x*x\n",
     "e.fll:4:9: E081: fuzzylite term 'Function' is not supported yet"),
    ("Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Cosine 0.5 -0.2\n",
     "e.fll:4:9: E082: cosine needs width > 0; found width = -0.2"),
    ("Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5 1 2\n",
     "e.fll:4:9: E081: term heights outside (0, 1] are not supported; found 2"),
    ("Engine: e\nInputVariable: x\n  range: 0 1\n  term: if Triangle 0 0.5 1\n",
     ("e.fll:4:9: E082: 'if' cannot be a term name: names are letters, digits and '_' and not "
      "a rule keyword (if, then, and, or, not, is, with, grid, in, very, somewhat, extremely, seldom)")),
])
def test_file_errors(text: str, expected: str) -> None:
    assert expected in errors_of(text)


@pytest.mark.parametrize(("rule", "expected"), [
    ("if x is any then y is b", "e.fll:12:17: E081: fuzzylite hedge 'any' is not supported yet"),
    ("if x is aa then y is b", "e.fll:12:12: E083: 'x' has no term 'aa'; did you mean 'a'?"),
    ("if x is a then y b", "e.fll:12:26: E401: expected 'is' after 'y', found 'b'"),
    ("if x is a and x is a then y is b",
     "e.fll:12:9: E082: the rule uses 'and' but the rule block's conjunction is none"),
    ("if y is b then y is b", ("e.fll:12:12: E081: rules that read the output variable 'y' "
     "(chained engines) are not supported yet")),
    ("if x is a then x is a", ("e.fll:12:24: E083: unknown output variable 'x'; outputs (an "
     "input cannot be concluded) are y")),
    ("if x is a then y is 0.5", "e.fll:12:24: E082: a consequent must name a term of 'y'"),
])
def test_rule_errors_are_placed_in_the_file(rule: str, expected: str) -> None:
    assert errors_of(with_rule(rule)) == [expected]


def test_rule_error_context_is_the_file_line() -> None:
    with pytest.raises(ConfigError) as caught:
        import_text(with_rule("if x is a then y b"), "fll", "e.fll")
    assert caught.value.diagnostics[0].render().endswith(
        "\n      rule: if x is a then y b\n                             ^")


@pytest.mark.parametrize(("change", "expected"), [
    (("Centroid", "Centroid 0"), ("e.fll:8:16: E082: Centroid takes one resolution, a positive "
                                  "integer; found '0'")),
    (("Centroid", "WeightedAverage Tsukamoto"),
     ("e.fll:9:9: E081: a 'Triangle' output term under a weighted defuzzifier (Tsukamoto, "
      "which needs monotonic terms, or the term's membership of the degree) is not supported "
      "yet")),
    (("Centroid", "WeightedSum"), ("e.fll:8:16: E081: WeightedSum of monotonic terms "
                                   "(Tsukamoto) is not supported yet; WeightedAverage is")),
    (("Centroid", "Entropy"), ("e.fll:8:16: E082: unknown defuzzifier 'Entropy'; expected one of "
                               "Centroid, Bisector, MeanOfMaximum, SmallestOfMaximum, "
                               "LargestOfMaximum, WeightedAverage, WeightedSum")),
    (("  aggregation: Maximum\n", "  aggregation: Maximum\n  lock-previous: true\n"),
     ("e.fll:8:18: E081: 'lock-previous: true' (an output keeping its last value) is not "
      "supported yet")),
    (("  implication: Minimum\n", ""),
      "e.fll:10:1: E082: a Mamdani rule block needs an implication; found none"),
    (("RuleBlock:", ("RuleBlock: e\n  implication: Minimum\n  rule: if x is a then y is b\n"
                     "RuleBlock: e")), "e.fll:13:12: E083: 'e' is declared twice as a rule block"),
    (("  implication: Minimum", "  activation: Highest 2\n  implication: Minimum"),
      "e.fll:11:15: E081: fuzzylite activation 'Highest 2' is not supported yet"),
    (("aggregation: Maximum", "aggregation: MaximumSum"),
     ("e.fll:7:16: E082: the aggregation must be one of Maximum, AlgebraicSum, BoundedSum, "
      "DrasticSum, EinsteinSum, HamacherSum, NilpotentMaximum, NormalizedSum, UnboundedSum; "
      "found 'MaximumSum'")),
])
def test_unsupported_features_are_named(change: tuple[str, str], expected: str) -> None:
    assert expected in errors_of(with_rule("if x is a then y is b").replace(*change))


def test_every_problem_is_reported_at_once() -> None:
    text = with_rule("if x is aa then y is bb").replace("range: 0 1", "range: 0 one", 1)
    assert [e.split(": ")[0] for e in errors_of(text)] == ["e.fll:3:10", "e.fll:12:12",
                                                           "e.fll:12:25"]


def test_format_comes_from_the_suffix(tmp_path: Path) -> None:
    path = tmp_path / "engine.txt"
    path.write_text(with_rule("if x is a then y is b"), encoding="utf-8")
    with pytest.raises(ConfigError, match=r"engine\.txt:1:1: error\[E080\]: cannot tell the "
                                          r"format of 'engine\.txt': expected a file ending in "
                                          r"\.fll, \.fcl, \.fis"):
        import_file(path)
    with pytest.raises(ConfigError, match=r"unknown format 'xml'; expected one of fll, fcl, fis"):
        import_text("", "xml", "e.xml")


TSUKAMOTO = """Engine: t
InputVariable: x
  range: 0 1
  term: lo Ramp 1 0
  term: hi Ramp 0 1
OutputVariable: y
  range: 0 1
  aggregation: none
  defuzzifier: WeightedAverage Tsukamoto
  default: nan
  term: a Ramp 0 1
  term: b SShape 0.2 0.9
RuleBlock:
  conjunction: none
  implication: none
  activation: General
  rule: if x is lo then y is a
  rule: if x is hi then y is b
"""


def test_weighted_monotonic_terms_are_tsukamoto(tmp_path: Path) -> None:
    """WeightedAverage over membership terms: a mamdani behaviour with the tsukamoto method
    (terms kept, their degrees summed as pyfuzzylite does with aggregation none); it exports
    back to FLL, not to FCL."""
    behaviour = yaml.safe_load(import_text(TSUKAMOTO, "fll", "t.fll"))["behaviours"]["t"]
    assert behaviour["kind"] == "mamdani"
    assert behaviour["outputs"]["y"]["defuzzifier"] == {"method": "tsukamoto"}
    assert behaviour["outputs"]["y"]["terms"]["b"] == {"shape": "s_shape", "params": [0.2, 0.9]}
    assert behaviour["operators"]["aggregation"] == "unbounded_sum"
    assert "implication" not in behaviour["operators"]
    path = tmp_path / "t.fll"
    path.write_text(TSUKAMOTO, encoding="utf-8")
    ruleset = import_ruleset(path)
    assert "  defuzzifier: WeightedAverage Tsukamoto\n" in export_ruleset(ruleset, "fll")
    with pytest.raises(ConfigError, match="FCL has no Tsukamoto defuzzifier"):
        export_ruleset(ruleset, "fcl")


@pytest.mark.conformance
def test_seldom_imports_runs_like_fuzzylite_and_exports(tmp_path: Path) -> None:
    """Fuzzylite's Seldom is our ``seldom``: the same degrees, written back as it was read."""
    import fuzzylite
    text = with_rule("if x is seldom a then y is seldom b").replace(
        "  implication: Minimum\n", "  implication: Minimum\n  activation: General\n")
    path = tmp_path / "e.fll"
    path.write_text(text, encoding="utf-8")
    ruleset = import_ruleset(path)
    assert "  rule: if x is seldom a then y is seldom b\n" in export_ruleset(ruleset, "fll")
    engine = fuzzylite.FllImporter().from_string(text)
    inputs = np.array([0.05, 0.2, 0.3, 0.45, 0.6, 0.9])
    engine.input_variable("x").value = inputs
    engine.process()
    theirs = np.asarray(engine.output_variable("y").value, dtype=float)
    ours = compile_ruleset(ruleset).infer(inputs[:, None])[:, 0]
    np.testing.assert_allclose(ours, theirs, atol=1e-12)


@pytest.mark.parametrize("fmt", ["fll", "fis"])
def test_a_comment_holding_a_line_separator_is_imported_as_a_comment(fmt: str) -> None:
    """U+2028 ends a line for YAML, not for FLL or FIS: an FLL comment holding one became a
    `constants:` key of the imported ruleset."""
    forged = "note\u2028constants: {evil: 1}"
    text = {"fll": f"Engine: e\n# {forged}\nInputVariable: x\n  range: 0 1 # {forged}\n"
                   "  term: low Triangle 0 0 1\nOutputVariable: y\n  range: 0 1\n"
                   "  aggregation: Maximum\n  defuzzifier: Centroid 100\n  default: 0\n"
                   "  term: low Triangle 0 0 1\nRuleBlock: r\n  implication: Minimum\n"
                   f"  # {forged}\n  rule: if x is low then y is low # {forged}\n",
            "fis": "[System]\nName='e'\nImpMethod='min'\nAggMethod='max'\n"
                   f"DefuzzMethod='centroid'\n% {forged}\n[Input1]\nName='x'\nRange=[0 1]\n"
                   "NumMFs=1\nMF1='low':'trimf',[0 0 1]\n[Output1]\nName='y'\nRange=[0 1]\n"
                   "NumMFs=1\nMF1='low':'trimf',[0 0 1]\n[Rules]\n1, 1 (1) : 1\n"}[fmt]
    written = import_text(text, fmt, f"e.{fmt}")
    assert "constants" not in yaml.safe_load(written)
    assert written.count("note\\u2028constants: {evil: 1}") == text.count(forged)
