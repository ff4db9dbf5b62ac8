"""IEC 61131-7 FCL import: standard points and singletons, fuzzylite's dialect, diagnostics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from fuzzyengine.errors import ConfigError
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.interop import import_file, import_ruleset, import_text

FIXTURES = Path(__file__).parent / "fixtures" / "interop"
TIPPER = (FIXTURES / "tipper.fcl").read_text(encoding="utf-8")

# fuzzylite's own FCL dialect: typed terms, lower-case rules without ';', ACCU in DEFUZZIFY.
DIALECT = """//Code written like fuzzylite's FCL export
FUNCTION_BLOCK dimmer

VAR_INPUT
  ambient: REAL;
END_VAR

VAR_OUTPUT
  power: REAL;
END_VAR

FUZZIFY ambient
  RANGE := (0.000 .. 1.000);
  TERM dark := Triangle 0.000 0.250 0.500;
  TERM bright := Gaussian 1.000 0.250 0.500;
END_FUZZIFY

DEFUZZIFY power
  RANGE := (0.000 .. 1.000);
  TERM low := Trapezoid 0.000 0.000 0.250 0.500;
  TERM high := Ramp 0.500 1.000;
  METHOD : COG;
  ACCU : ASUM;
  DEFAULT := nan;
END_DEFUZZIFY

RULEBLOCK
  ACT : PROD;
  RULE 1 : if ambient is dark then power is high
  RULE 2 : if ambient is bright then power is low
END_RULEBLOCK

END_FUNCTION_BLOCK
"""


def errors_of(text: str) -> list[str]:
    with pytest.raises(ConfigError) as caught:
        import_text(text, "fcl", "t.fcl")
    return [f"{d.location}: {d.code}: {d.message}" for d in caught.value.diagnostics]


def test_standard_points_singletons_and_comments() -> None:
    text = import_file(FIXTURES / "tipper.fcl")
    assert ("# Tipping in IEC 61131-7 style (points and singletons), written for fuzzyengine's "
            "interop tests.\n") in text
    assert "      food:  # quality of the food\n" in text
    behaviour = yaml.safe_load(text)["behaviours"]["No1"]
    assert behaviour["kind"] == "takagi_sugeno"
    assert behaviour["inputs"]["service"]["terms"] == {
        "poor": {"shape": "left_shoulder", "params": [0, 4]},
        "good": {"shape": "trapezoid", "params": [1, 4, 6, 9]},
        "excellent": {"shape": "right_shoulder", "params": [6, 9]}}
    assert behaviour["inputs"]["food"]["terms"]["rancid"] == {"shape": "left_shoulder",
                                                              "params": [1, 3]}
    assert behaviour["outputs"]["tip"]["terms"]["cheap"] == {"shape": "constant", "params": [5]}
    assert behaviour["operators"] == {"conjunction": "min", "disjunction": "max",
                                      "aggregation": "max"}
    assert behaviour["rules"].splitlines()[2] == ("if service is excellent and food is "
                                                  "delicious then tip is generous with 0.5")


def test_points_of_no_simple_shape_are_a_discrete_term() -> None:
    """IEC points that are not a triangle, trapezoid or shoulder keep every point."""
    text = (FIXTURES / "tipper.fcl").read_text(encoding="utf-8").replace(
        "TERM poor := (0, 1) (4, 0);", "TERM poor := (0, 1) (2, 0.5) (4, 0);")
    terms = yaml.safe_load(import_text(text, "fcl", "t.fcl"))["behaviours"]["No1"]["inputs"]
    assert terms["service"]["terms"]["poor"] == {"shape": "discrete",
                                                 "params": [0, 1, 2, 0.5, 4, 0]}


def test_singleton_tipper_by_hand() -> None:
    engine = compile_ruleset(import_ruleset(FIXTURES / "tipper.fcl"))
    got = engine.infer(np.array([[2.0, 8.0], [8.0, 9.0], [5.0, 5.0]]))[:, 0]
    # (2, 8): poor 0.5 -> cheap, good 1/3 -> average: (0.5 * 5 + 5) / (0.5 + 1/3) = 9.
    # (8, 9): good 1/3 -> average, min(excellent 2/3, delicious 1) * 0.5 = 1/3 -> generous.
    # (5, 5): only good, at 1.
    np.testing.assert_allclose(got, [9.0, 20.0, 15.0])


def test_fuzzylite_dialect_and_resolution_option() -> None:
    behaviour = yaml.safe_load(import_text(DIALECT, "fcl", "d.fcl", resolution=200))["behaviours"]
    dimmer = behaviour["dimmer"]
    assert dimmer["kind"] == "mamdani"
    assert dimmer["inputs"]["ambient"]["terms"]["bright"] == {"shape": "gaussian",
                                                             "params": [1, 0.25], "height": 0.5}
    assert dimmer["outputs"]["power"]["defuzzifier"] == {"method": "centroid_midpoint",
                                                         "resolution": 200}
    assert dimmer["operators"] == {"implication": "product", "aggregation": "probabilistic_sum"}


@pytest.mark.conformance
def test_fuzzylite_dialect_runs_like_fuzzylite(tmp_path: Path) -> None:
    """The FCL engine gives what pyfuzzylite gives for the same engine written in FLL."""
    import fuzzylite as fl
    path = tmp_path / "d.fcl"
    path.write_text(DIALECT, encoding="utf-8")
    ours = compile_ruleset(import_ruleset(path))
    theirs = fl.FllImporter().from_string(SAME_IN_FLL)
    x = np.linspace(0, 1, 101)[:, None]
    theirs.input_values = x
    theirs.process()
    np.testing.assert_allclose(ours.infer(x)[:, 0], theirs.output_values[:, 0], atol=1e-12)


SAME_IN_FLL = """Engine: dimmer
InputVariable: ambient
  range: 0 1
  term: dark Triangle 0.000 0.250 0.500
  term: bright Gaussian 1.000 0.250 0.500
OutputVariable: power
  range: 0 1
  aggregation: AlgebraicSum
  defuzzifier: Centroid
  default: nan
  term: low Trapezoid 0.000 0.000 0.250 0.500
  term: high Ramp 0.500 1.000
RuleBlock:
  implication: AlgebraicProduct
  activation: General
  rule: if ambient is dark then power is high
  rule: if ambient is bright then power is low
"""


@pytest.mark.parametrize(("change", "expected"), [
    (("END_FUZZIFY\n\nFUZZIFY food", "\nFUZZIFY food"),
      "t.fcl:20:1: E080: END_FUZZIFY expected before FUZZIFY"),
    (("    METHOD : COGS;", "    METHOD : COGS;\n    RULE 9 : IF a IS b THEN c IS d;"),
      "t.fcl:33:5: E080: 'RULE' cannot appear inside DEFUZZIFY; it belongs in RULEBLOCK"),
    (("RANGE := (0 .. 10);", "RANGE := (0 .. );"), ("t.fcl:15:20: E080: expected a number, "
                                                    "found ')'")),
    (("END_RULEBLOCK", ""), "t.fcl:45:1: E080: END_RULEBLOCK expected before END_FUNCTION_BLOCK"),
    (("FUZZIFY food", "FUZZIFY foods"), ("t.fcl:21:9: E083: FUZZIFY 'foods': no such VAR_INPUT "
                                         "declared")),
    (("TERM poor := (0, 1) (4, 0);", "TERM poor := (0, 1) (4, 0.5) (2, 0);"),
     "t.fcl:16:10: E082: discrete needs x1 < x2 < ...; found x = 0, 4, 2"),
    (("DEFAULT := 0;", "DEFAULT := NC;"), ("t.fcl:33:16: E081: 'lock-previous: true' (an output "
                                           "keeping its last value) is not supported yet")),
    (("IS poor OR", "IS poor XOR"), ("t.fcl:40:33: E401: expected 'then' after the premise, "
                                     "found 'XOR'")),
])
def test_errors(change: tuple[str, str], expected: str) -> None:
    assert expected in errors_of(TIPPER.replace(*change, 1))


def test_unclosed_block_at_end_of_file() -> None:
    text = TIPPER.replace("END_RULEBLOCK", "").replace("END_FUNCTION_BLOCK", "")
    assert errors_of(text) == [("t.fcl:46:1: E080: END_RULEBLOCK expected before the end of the "
                                "file (RULEBLOCK is still open)")]
