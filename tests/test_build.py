"""The model builder: defaults, grid expansion and seed merging, includes, locations, names."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.config.schema import check_schema
from fuzzyengine.config.source import load_document, parse_yaml
from fuzzyengine.dsl.statements import And, Atom, Consequent, Rule
from fuzzyengine.errors import Diagnostic, Location
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.model.build import build_ruleset
from fuzzyengine.model.declarations import (
    Behaviour,
    Defuzzifier,
    NoFirePolicy,
    Operators,
    RangePolicy,
    Ruleset,
    RuleSetShape,
)

VALID = Path(__file__).resolve().parent / "fixtures" / "valid"

HEAD = """\
kind: ruleset
name: t
behaviours:
  b:
"""
VARIABLES = """\
    inputs:
      x:
        universe: [0, 1]
        terms:
          lo: {shape: left_shoulder, params: [0.2, 0.8]}
          hi: {shape: right_shoulder, params: [0.2, 0.8]}
      z:
        universe: [0, 1]
        terms:
          lo: {shape: left_shoulder, params: [0.2, 0.8]}
          hi: {shape: right_shoulder, params: [0.2, 0.8]}
    outputs:
      v:
        universe: [0, 1]
        rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.5}
        no_rule_fired: {action: error}
      w:
        universe: [0, 1]
        terms: {small: {shape: triangle, params: [0, 0, 1]}}
        no_rule_fired: {action: default, value: 0.5}
"""


def build_text(rules: str, extra: str = "") -> tuple[Ruleset, list[Diagnostic]]:
    """Build a one-behaviour ruleset (x, z -> v, w) with ``rules`` after a clean schema pass."""
    document = parse_yaml(HEAD + extra + VARIABLES + rules, "t.yaml")
    assert check_schema(document, "ruleset") == []
    return build_ruleset(document)


def behaviour_of(rules: str, extra: str = "") -> Behaviour:
    ruleset, diagnostics = build_text(rules, extra)
    assert diagnostics == []
    return ruleset.behaviours[0]


def test_documented_defaults_are_applied() -> None:
    behaviour = behaviour_of('    rules: "if x is lo then w is small"\n')
    assert behaviour.kind == "mamdani"
    assert behaviour.operators == Operators("min", "max", "min", "max", 0.0)
    assert behaviour.out_of_range == RangePolicy("clamp", warn=False)
    w = behaviour.output("w")
    assert w is not None and w.defuzzifier == Defuzzifier("centroid", points=101)
    assert w.defuzzifier.loc == Location("t.yaml", 21, 7)  # a default sits at its output
    assert w.no_rule_fired == NoFirePolicy("default", 0.5, warn=False)
    v = behaviour.output("v")
    assert v is not None and v.rule_sets == RuleSetShape("triangle", 0.1, 0.5)


def test_takagi_sugeno_outputs_default_to_a_weighted_average() -> None:
    document = parse_yaml(HEAD + """\
    kind: takagi_sugeno
    inputs:
      x: {universe: [0, 1], terms: {lo: {shape: gaussian, params: [0, 1]}}}
    outputs:
      y:
        universe: [0, 10]
        terms: {k: {shape: linear, coefficients: {x: 2.5}, constant: 1}}
        no_rule_fired: {action: error}
    rules: "if x is lo then y is k"
""", "ts.yaml")
    ruleset, diagnostics = build_ruleset(document)
    assert diagnostics == []
    (output,) = ruleset.behaviours[0].outputs
    assert output.defuzzifier == Defuzzifier("weighted_average")
    assert output.terms[0].params == (1.0,) and output.terms[0].coefficients == (("x", 2.5),)


def test_grid_expands_first_axis_slowest_with_its_weight_and_the_grid_tag() -> None:
    behaviour = behaviour_of('    rules: "grid x, z in [hi] then v is ?, w is small with 0.5"\n')
    premises = [rule.premise for rule in behaviour.rules]
    assert premises == [And((Atom("x", "lo"), Atom("z", "hi"))),
                        And((Atom("x", "hi"), Atom("z", "hi")))]
    assert {(rule.tag, rule.weight) for rule in behaviour.rules} == {("grid", 0.5)}
    assert behaviour.rules[0].consequents == (Consequent("v", learned=True),
                                              Consequent("w", term="small"))


def test_a_rule_naming_one_cell_replaces_that_cells_consequents_for_its_outputs() -> None:
    behaviour = behaviour_of("""\
    rules:
      - {text: "if z is hi and x is lo then v is 0.25 with 0.8", tag: seed}
      - grid x, z then v is ?, w is small
      - if x is hi and z is hi then w is small, v is 0.75
      - if x is hi and z is hi then v is 0.5
      - if x is very lo and z is lo then v is 0.1
""")
    cells = [(rule.premise, rule.consequents, rule.tag, rule.weight) for rule in behaviour.rules]
    learned, small = Consequent("v", learned=True), Consequent("w", term="small")
    assert cells[:4] == [
        (And((Atom("x", "lo"), Atom("z", "lo"))), (learned, small), "grid", 1.0),
        (And((Atom("x", "lo"), Atom("z", "hi"))), (Consequent("v", centre=0.25), small), "seed",
         0.8),
        (And((Atom("x", "hi"), Atom("z", "lo"))), (learned, small), "grid", 1.0),
        (And((Atom("x", "hi"), Atom("z", "hi"))), (Consequent("v", centre=0.75), small), "", 1.0),
    ]
    assert behaviour.rules[1].loc == Location("t.yaml", 26, 17)  # where the seed was written
    # A second rule for a merged cell stays (the semantic pass calls it a contradiction), and
    # a hedged atom never names a cell.
    assert [rule.premise for rule in behaviour.rules[4:]] == [
        And((Atom("x", "hi"), Atom("z", "hi"))),
        And((Atom("x", "lo", ("very",)), Atom("z", "lo")))]


def test_seeds_from_a_rules_file_override_grid_cells_and_disabled_items_are_skipped() -> None:
    ruleset, diagnostics = build_ruleset(load_document(VALID / "navigator_grid.yaml"))
    assert diagnostics == []
    avoid = ruleset.behaviour("avoid")
    assert avoid is not None and len(avoid.rules) == 3 * 3 * 2
    seeded = [rule for rule in avoid.rules if rule.tag == "seed"]
    assert [rule.consequents for rule in seeded] == [
        (Consequent("v", centre=0.05), Consequent("dtheta", centre=0.8)),
        (Consequent("v", centre=0.9), Consequent("dtheta", learned=True))]
    assert avoid.rules[0] is seeded[0] and avoid.rules[-1] is seeded[1]
    rules_file = str(VALID / "rules" / "seeds.rules")
    assert [rule.loc for rule in seeded] == [Location(rules_file, 3, 1),
                                            Location(rules_file, 4, 1)]
    assert all(rule.consequents[0].centre != 0.5 for rule in avoid.rules)  # the disabled item
    assert ruleset.constants == (("R", 0.2), ("speed_max", 1.5))


def test_a_behaviour_is_swapped_by_yaml_alone_and_included_files_keep_their_places() -> None:
    ruleset, diagnostics = build_ruleset(load_document(VALID / "swapped.yaml"))
    assert diagnostics == []
    assert ruleset.name == "swapped"
    steer, keep = ruleset.behaviours
    assert [(r.premise, r.consequents) for r in steer.rules] == [
        (Atom("x", "lo"), (Consequent("y", term="big"),)),
        (Atom("x", "hi"), (Consequent("y", term="small"),))]
    assert steer.description == "steers the other way"
    assert steer.rules[0].loc == Location(str(VALID / "swapped.yaml"), 9, 7)
    base = str(VALID / "parts" / "base.yaml")
    assert steer.inputs[0].loc == Location(base, 7, 7)
    assert steer.inputs[0].terms[1].loc == Location(base, 11, 11)
    (kept,) = keep.rules  # its DSL file is relative to the included base.yaml
    assert kept.tag == "kept" and kept.loc == Location(str(VALID / "parts" / "keep.rules"), 1, 1)


def test_nodes_carry_their_yaml_and_dsl_locations() -> None:
    behaviour = behaviour_of("    rules: |\n      if x is lo\n        then w is small\n")
    assert behaviour.loc == Location("t.yaml", 4, 3)
    x = behaviour.inputs[0]
    assert (x.loc, x.terms[1].loc) == (Location("t.yaml", 6, 7), Location("t.yaml", 10, 11))
    (rule,) = behaviour.rules
    assert rule.loc == Location("t.yaml", 26, 7)
    assert rule.premise.loc == Location("t.yaml", 26, 10)
    assert rule.consequents[0].loc == Location("t.yaml", 27, 14)


def test_a_folded_block_keeps_its_lines_so_comments_end_where_they_are_written() -> None:
    behaviour = behaviour_of("    rules: >\n      if x is lo then w is small  # first\n"
                             "      if x is hi then w is small\n")
    assert [rule.loc.line for rule in behaviour.rules] == [26, 27]


def test_every_name_problem_is_collected_and_bad_rules_are_left_out() -> None:
    ruleset, diagnostics = build_text("""\
    rules: |
      if x is lo then w is small
      if y is lo then w is smal
      if x is low then v is small, x is lo
      if v is lo then w is small, w is small
""")
    assert [(d.code, d.location.line) for d in diagnostics] == [
        ("E201", 27), ("E202", 27), ("E202", 28), ("E210", 28), ("E204", 28), ("E203", 29),
        ("E212", 29)]
    assert diagnostics[0].message == "unknown input 'y' in behaviour 'b'; its inputs are x, z"
    assert diagnostics[1].message == "output 'w' has no term 'smal'; did you mean 'small'?"
    assert diagnostics[2].message == "input 'x' has no term 'low'; did you mean 'lo'?"
    assert [rule.loc.line for rule in ruleset.behaviours[0].rules] == [26]


@pytest.mark.parametrize(("rules", "message"), [
    ('"if x is lo then w is ?"', ("'w is ?' needs per-rule output sets, but output 'w' has no "
                                  "'rule_sets'; use one of its terms (small) or declare "
                                  "'rule_sets'")),
    ('"grid x, z, x then v is ?"', "grid lists 'x' twice"),
    ('"grid x in [lo, lo] then v is ?"', "grid axis 'x' lists 'lo' twice"),
])
def test_consequent_and_grid_mistakes_are_named(rules: str, message: str) -> None:
    _, diagnostics = build_text(f"    rules: {rules}\n")
    assert [d.message for d in diagnostics] == [message]


def test_coefficients_must_name_inputs_and_constants_must_be_finite() -> None:
    document = parse_yaml(HEAD.replace("behaviours:", "constants: {k: .nan}\nbehaviours:") + """\
    kind: takagi_sugeno
    inputs:
      speed: {universe: [0, 1], terms: {lo: {shape: gaussian, params: [0, 1]}}}
    outputs:
      y:
        universe: [0, 10]
        terms: {k: {shape: linear, coefficients: {sped: 2.5}, constant: 1}}
        no_rule_fired: {action: error}
    rules: "if speed is lo then y is k"
""", "c.yaml")
    _, diagnostics = build_ruleset(document)
    assert [d.render() for d in diagnostics] == [
        "c.yaml:3:13: error[E308]: constant 'k' must be a finite number; found nan",
        ("c.yaml:12:51: error[E206]: coefficient 'sped' of term 'k' names no input of behaviour "
         "'b'; did you mean 'speed'?")]


def test_rules_are_frozen_model_nodes() -> None:
    (rule,) = behaviour_of('    rules: "if x is lo then w is small"\n').rules
    assert isinstance(rule, Rule)
    with pytest.raises(AttributeError):
        rule.weight = 0.5  # type: ignore[misc]


TERMLESS = """\
kind: ruleset
name: t
behaviours:
  b:
    kind: takagi_sugeno
    inputs:
      x:
        universe: [0, 1]
        terms: {lo: {shape: triangle, params: [0, 0, 1]}, hi: {shape: triangle, params: [0, 1, 1]}}
      g:
        universe: [-1, 1]
        terms: {}
    outputs:
      y:
        universe: [-10, 10]
        terms:
          a: {shape: linear, coefficients: {x: 1, g: 2}, constant: 0}
          b: {shape: constant, params: [3]}
        no_rule_fired: {action: default, value: 0}
    rules: |
"""


def test_an_input_without_terms_is_read_by_linear_terms_only() -> None:
    """``terms: {}`` passes the schema and builds; linear terms read it; inference uses it
    (at x = 0.25, g = 0.5: lo 0.75 with a = 0.25 + 1, hi 0.25 with b = 3 -> 1.6875)."""
    document = parse_yaml(TERMLESS + "      if x is lo then y is a\n      if x is hi then y is b\n",
                          "t.yaml")
    assert check_schema(document, "ruleset") == []
    ruleset, diagnostics = build_ruleset(document)
    assert diagnostics == [] and ruleset.behaviours[0].inputs[1].terms == ()
    engine = compile_ruleset(ruleset)
    assert engine.infer({"x": 0.25, "g": 0.5}) == {"y": pytest.approx(1.6875, abs=1e-12)}
    batch = engine.infer(np.array([[0.25, 0.5], [1.0, -1.0]]))
    np.testing.assert_allclose(batch[:, 0], [1.6875, 3.0], atol=1e-12)


def test_rules_cannot_name_an_input_without_terms() -> None:
    document = parse_yaml(TERMLESS + "      if g is big then y is a\n      grid g then y is b\n",
                          "t.yaml")
    _, diagnostics = build_ruleset(document)
    assert [(d.code, d.location.line) for d in diagnostics] == [("E202", 21), ("E202", 22)]
    assert all("input 'g' of behaviour 'b' has no terms" in d.message for d in diagnostics)
