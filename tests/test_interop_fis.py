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


def errors_of(text: str, dialect: str = "fuzzylite") -> list[str]:
    with pytest.raises(ConfigError) as caught:
        import_text(text, "fis", "t.fis", dialect=dialect)
    return [f"{d.location}: {d.code}: {d.message}" for d in caught.value.diagnostics]


def test_matlab_parameter_orders_and_rule_codes() -> None:
    behaviour = yaml.safe_load(import_file(FIXTURES / "tipper.fis", dialect="fuzzylite")
                               )["behaviours"]["tipper"]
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
    ours = compile_ruleset(import_ruleset(FIXTURES / "tipper.fis", dialect="fuzzylite"))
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
    behaviour = yaml.safe_load(import_text(text.replace("3 2.2", "3 2"), "fis", "t.fis")
                               )["behaviours"]["tipper"]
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
    terms = yaml.safe_load(import_text(text, "fis", "t.fis", dialect="fuzzylite")
                           )["behaviours"]["tipper"]["inputs"]
    assert terms["service"]["terms"] == {
        "poor": {"shape": "gaussian_product", "params": [0, 1.5, 1, 2]},
        "good": {"shape": "sigmoid_difference", "params": [4, 20, 10, 6]},
        "excellent": {"shape": "sigmoid_product", "params": [4, 20, -10, 6]}}
    assert terms["food"]["terms"]["rancid"] == {"shape": "z_shape", "params": [1, 3]}


NAMED = (TIPPER.replace("3 2.2", "3 2").replace("Name='tipper'", "Name='Tip-Calc'")
         .replace("Name='service'", "Name='Service Quality'").replace("Name='food'", "Name='if'")
         .replace("'poor'", "'a-b'").replace("'good'", "'a_b'").replace("'excellent'", "'2nd'"))


def test_any_matlab_name_imports_as_an_identifier_keeping_its_label() -> None:
    document = yaml.safe_load(import_text(NAMED, "fis", "t.fis"))
    assert document["name"] == "Tip-Calc"
    behaviour = document["behaviours"]["Tip_Calc"]
    service = behaviour["inputs"]["Service_Quality"]
    assert service["label"] == "Service Quality"
    assert behaviour["inputs"]["if_"]["label"] == "if"  # a keyword gets a '_' after it
    # 'a_b' is kept, so 'a-b' (mapped to a_b too) becomes a_b_2; a digit first gets a '_'
    assert {name: term.get("label") for name, term in service["terms"].items()} == {
        "a_b_2": "a-b", "a_b": None, "_2nd": "2nd"}
    assert behaviour["rules"].splitlines()[0] == \
        "if Service_Quality is a_b_2 or if_ is rancid then tip is cheap"


def test_matlab_dialect_is_evalfis_defaults() -> None:
    """101 points ends included; the range's midpoint (0 + 30) / 2 when no rule fires."""
    tip = yaml.safe_load(import_text(NAMED, "fis", "t.fis"))["behaviours"]["Tip_Calc"][
        "outputs"]["tip"]
    assert tip["defuzzifier"] == {"method": "centroid", "points": 101}
    assert tip["no_rule_fired"] == {"action": "default", "value": 15.0}
    octave = yaml.safe_load(import_text(NAMED, "fis", "t.fis", dialect="octave"))
    assert octave["behaviours"]["Tip_Calc"]["outputs"]["tip"]["defuzzifier"] == {
        "method": "centroid_trapezoidal", "points": 101}


@pytest.mark.parametrize(("dialect", "change", "expected"), [
    ("matlab", ("'gaussmf',[1.5 0]", "'mymf',[1 3]"), "t.fis:19:12: E081: custom membership "
     "function 'mymf' (a function of that name on the matlab path) is not supported"),
    ("matlab", ("'gaussmf',[1.5 0]", "'rampmf',[1 3]"), "t.fis:19:12: E081: 'rampmf' is not a "
     "matlab membership function: import with dialect octave or fuzzylite"),
    ("matlab", ("AndMethod='min'", "AndMethod='einstein_product'"), "t.fis:9:11: E081: "
     "AndMethod 'einstein_product' is not a matlab method"),
    ("matlab", ("OrMethod='max'", "OrMethod='my_or'"), "t.fis:10:10: E081: custom OrMethod "
     "'my_or' (a function of that name on the matlab path) is not supported"),
    ("matlab", ("2 0, 2 (1)", "2.2 0, 2 (1)"), "t.fis:40:1: E081: code 2.2: MATLAB's codes are "
     "whole numbers (a fraction is a hedge)"),
    ("matlab", ("DefuzzMethod='centroid'", "DefuzzMethod='som'"), "t.fis:13:14: E081: MATLAB's "
     "som (the smallest magnitude among the maxima) is not supported yet"),
    ("matlab", ("2 0, 2 (1)", "2 0, -2 (1)"), "t.fis:40:6: E081: code -2: a negated output"),
    ("octave", ("2 0, 2 (1)", "2 0, 2.2 (1)"), "t.fis:40:6: E081: code 2.2: an Octave hedge of "
     "a Mamdani output set (its membership to the power 2) is not supported yet"),
    ("octave", ("DefuzzMethod='centroid'", "DefuzzMethod='bisector'"), "t.fis:13:14: E081: "
     "the toolkit's bisector (defuzz.m returns a sample's index"),
    ("octave", ("AggMethod='max'", "AggMethod='drastic_sum'"), "t.fis:12:11: E081: the "
     "toolkit's drastic_sum of more than two degrees"),
    ("octave", ("AggMethod='max'", "AggMethod='probor'"), "t.fis:12:11: E081: AggMethod "
     "'probor' is not a octave method"),
])
def test_what_a_dialect_lacks_is_refused_where_written(dialect: str, change: tuple[str, str],
                                                       expected: str) -> None:
    text = TIPPER.replace("3 2.2", "3 2").replace(*change)
    assert any(expected in error for error in errors_of(text, dialect)), errors_of(text, dialect)


def test_octave_hedge_codes_are_powers() -> None:
    """.05, .2, .4 are x^0.5, x^2, x^4 in a premise (get_mf_index_and_hedge.m, evalmf)."""
    text = TIPPER.replace("3 2.2", "3.05 2.4").replace("2 0, 2", "-2.2 0, 2")
    rules = yaml.safe_load(import_text(text, "fis", "t.fis", dialect="octave"))[
        "behaviours"]["tipper"]["rules"].splitlines()
    assert rules[1] == "if service is not very good then tip is average"
    assert rules[2] == ("if service is somewhat excellent or food is very very delicious then "
                        "tip is generous with 0.5")


def test_octave_codes_of_other_powers_are_power_hedges() -> None:
    """.3, .15, .07 are x^3, x^1.5, x^0.7 in a premise; in a Sugeno conclusion the degree to
    1/h (eval_rules_sugeno.m): .3 is ^(1/3), .05 (h = 0.5) very."""
    text = (TIPPER.replace("Type='mamdani'", "Type='sugeno'")
            .replace("DefuzzMethod='centroid'", "DefuzzMethod='wtaver'")
            .replace("'trimf',[0 5 10]", "'constant',[5]").replace("'trimf',[10 15 20]",
                                                                   "'constant',[15]")
            .replace("'sigmf',[1 25]", "'constant',[25]")
            .replace("1 1, 1 (1)", "1.3 1.15, 1.3 (1)").replace("2 0, 2 (1)", "-2.07 0, 2.05 (1)"))
    rules = yaml.safe_load(import_text(text, "fis", "t.fis", dialect="octave"))[
        "behaviours"]["tipper"]["rules"].splitlines()
    assert rules[:2] == ["if service is ^3 poor or food is ^1.5 rancid then tip is "
                         "^0.3333333333333333 cheap",
                         "if service is not ^0.7 good then tip is very average"]


def test_the_import_command_offers_every_dialect_the_reader_has() -> None:
    """The parser lists the dialects itself (importing the reader would load lark at start-up):
    the two lists must stay the same."""
    import argparse

    from fuzzyengine.cli import build_parser
    from fuzzyengine.interop.fis import DIALECTS

    commands = next(a for a in build_parser()._actions
                    if isinstance(a, argparse._SubParsersAction))
    dialect = next(a for a in commands.choices["import"]._actions if a.dest == "dialect")
    assert tuple(dialect.choices or ()) == tuple(DIALECTS) and dialect.default == "matlab"
