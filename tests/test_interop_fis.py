"""MATLAB .fis import: parameter orders, rule codes, pyfuzzylite on the same engine, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from fuzzyengine.errors import ConfigError
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.interop import import_file, import_ruleset, import_text

FIXTURES = Path(__file__).parent / "fixtures" / "interop"
TIPPER = (FIXTURES / "tipper.fis").read_text(encoding="utf-8")

# tipper.fis in FLL, for pyfuzzylite (which has no FIS importer).
SAME_IN_FLL = """Engine: tipper
InputVariable: service
  range: 0 10
  term: poor Gaussian 0 1.5
  term: good Gaussian 5 1.5
  term: excellent Gaussian 10 1.5
InputVariable: food
  range: 0 10
  term: rancid Trapezoid 0 0 1 3
  term: delicious Bell 10 2 3
OutputVariable: tip
  range: 0 30
  aggregation: Maximum
  defuzzifier: Centroid
  default: nan
  term: cheap Triangle 0 5 10
  term: average Triangle 10 15 20
  term: generous Sigmoid 25 1
RuleBlock:
  conjunction: Minimum
  disjunction: Maximum
  implication: AlgebraicProduct
  activation: General
  rule: if service is poor or food is rancid then tip is cheap
  rule: if service is good then tip is average
  rule: if service is excellent or food is very delicious then tip is generous with 0.5
  rule: if service is not poor then tip is average
"""


def errors_of(text: str) -> list[str]:
    with pytest.raises(ConfigError) as caught:
        import_text(text, "fis", "t.fis")
    return [f"{d.location}: {d.code}: {d.message}" for d in caught.value.diagnostics]


def test_matlab_parameter_orders_and_rule_codes() -> None:
    behaviour = yaml.safe_load(import_file(FIXTURES / "tipper.fis"))["behaviours"]["tipper"]
    assert behaviour["inputs"]["service"]["terms"]["poor"] == {"shape": "gaussian",
                                                             "params": [0, 1.5]}
    assert behaviour["inputs"]["food"]["terms"]["delicious"] == {"shape": "bell",
                                                               "params": [10, 2, 3]}
    assert behaviour["outputs"]["tip"]["terms"]["generous"] == {"shape": "sigmoid",
                                                              "params": [25, 1]}
    assert behaviour["rules"].splitlines() == [
        "if service is poor or food is rancid then tip is cheap",
        "if service is good then tip is average",
        "if service is excellent or food is very delicious then tip is generous with 0.5",
        "if service is not poor then tip is average  # service is not poor"]


@pytest.mark.conformance
def test_runs_like_fuzzylite_on_the_same_engine() -> None:
    import fuzzylite as fl
    ours = compile_ruleset(import_ruleset(FIXTURES / "tipper.fis"))
    theirs = fl.FllImporter().from_string(SAME_IN_FLL)
    x = np.random.default_rng(3).random((500, 2)) * 10
    theirs.input_values = x
    theirs.process()
    np.testing.assert_allclose(ours.infer(x)[:, 0], theirs.output_values[:, 0], atol=1e-12)


def test_sugeno_ignores_agg_method_as_matlab_does() -> None:
    text = (TIPPER.replace("Type='mamdani'", "Type='sugeno'")
            .replace("DefuzzMethod='centroid'", "DefuzzMethod='wtaver'")
            .replace("'trimf',[0 5 10]", "'constant',[5]").replace("'trimf',[10 15 20]",
                                                                   "'linear',[1 0.5 2]")
            .replace("'sigmf',[1 25]", "'constant',[25]"))
    behaviour = yaml.safe_load(import_text(text, "fis", "t.fis"))["behaviours"]["tipper"]
    assert behaviour["operators"]["aggregation"] == "unbounded_sum"
    assert behaviour["outputs"]["tip"]["terms"]["average"] == {
        "shape": "linear", "coefficients": {"service": 1, "food": 0.5}, "constant": 2}


@pytest.mark.parametrize(("change", "expected"), [
    (("3 2.2, 3", "3 2.99, 3"), "t.fis:41:3: E081: fuzzylite hedge 'any' is not supported yet"),
    (("3 2.2, 3", "4 2, 3"), ("t.fis:41:1: E083: code 4 names no term of 'service' (1 to 3, "
                              "a hedge as .01, .05, .2, .3 or .4)")),
    (("2 0, 2 (1)", "2 0 1, 2 (1)"), ("t.fis:40:1: E080: expected 2 input and 1 output codes, "
                                      "then (weight) : 1 or 2")),
    (("Version=2.0", "Versio=2.0"), ("t.fis:5:1: E080: unknown key 'Versio' in [System]; "
                                     "expected one of Name, Type, Version, NumInputs, "
                                     "NumOutputs, NumRules, AndMethod, OrMethod, ImpMethod, "
                                     "AggMethod, DefuzzMethod")),
    (("[Rules]", "[Rulez]"), ("t.fis:38:2: E080: unknown section [Rulez]; expected [System], "
                              "[InputN], [OutputN] or [Rules]")),
    (("'gaussmf',[1.5 0]", "'function',[1 3]"), ("t.fis:19:5: E081: fuzzylite term 'Function' "
                                                 "is not supported yet")),
    (("'gaussmf',[1.5 0]", "'zmf',[3 1]"), ("t.fis:19:5: E082: z_shape needs start < end; "
                                            "found [3, 1]")),
    (("Range=[0 30]", "Range=[0 30"), ("t.fis:32:10: E080: expected '(', ',', ']' or a number, "
                                       "found end of line")),
])
def test_errors(change: tuple[str, str], expected: str) -> None:
    assert expected in errors_of(TIPPER.replace(*change, 1))


def test_two_part_shapes_take_matlabs_parameter_order() -> None:
    """gauss2mf [sig1 c1 sig2 c2], dsigmf/psigmf [a1 c1 a2 c2], smf/zmf/pimf as written."""
    text = (TIPPER.replace("'gaussmf',[1.5 0]", "'gauss2mf',[1.5 0 2 1]", 1)
            .replace("'gaussmf',[1.5 5]", "'dsigmf',[20 4 10 6]", 1)
            .replace("'gaussmf',[1.5 10]", "'psigmf',[20 4 -10 6]", 1)
            .replace("'trapmf',[0 0 1 3]", "'zmf',[1 3]", 1))
    terms = yaml.safe_load(import_text(text, "fis", "t.fis"))["behaviours"]["tipper"]["inputs"]
    assert terms["service"]["terms"] == {
        "poor": {"shape": "gaussian_product", "params": [0, 1.5, 1, 2]},
        "good": {"shape": "sigmoid_difference", "params": [4, 20, 10, 6]},
        "excellent": {"shape": "sigmoid_product", "params": [4, 20, -10, 6]}}
    assert terms["food"]["terms"]["rancid"] == {"shape": "z_shape", "params": [1, 3]}
