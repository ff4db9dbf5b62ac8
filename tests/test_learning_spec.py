"""The declared learning section: its schema, the frozen spec, and every diagnostic's message."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
import yaml

from fuzzyengine.config.resources import load_schema
from fuzzyengine.config.source import load_document
from fuzzyengine.errors import ConfigError
from fuzzyengine.learning.spec import build_learning, check_learning
from fuzzyengine.model.build import build_ruleset

ROOT = Path(__file__).resolve().parent.parent
CARTPOLE = ROOT / "rulesets" / "cartpole" / "cartpole.yaml"

POINT = """\
kind: ruleset
name: point
constants: {x_max: 1.0}
behaviours:
  steer:
    inputs:
      x:
        universe: [-1.0, 1.0]
        terms:
          neg:  {shape: triangle, params: [-2.0, -1.0, 0.0]}
          zero: {shape: triangle, params: [-1.0, 0.0, 1.0]}
          pos:  {shape: triangle, params: [0.0, 1.0, 2.0]}
    outputs:
      v:
        universe: [-1.0, 1.0]
        rule_sets: {shape: triangle, half_width: 0.2, initial_centre: 0.0}
        no_rule_fired: {action: error}
      w:
        universe: [0.0, 1.0]
        terms: {low: {shape: triangle, params: [0.0, 0.0, 1.0]}}
        no_rule_fired: {action: default, value: 0.0}
    rules:
      - "grid x then v is ?"
      - {text: "if x is zero then v is 0.0", tag: seed}
learning:
  behaviours:
    steer:
      actor: {mapping: centres, zero_weights: offset}
      critic: {prediction: bipolar_sigmoid, xi: 1.5}
      parameters: {alpha: 0.8, beta: 0.8, gamma: 0.95, rho: 0.85, lambda: 0.5}
      initial: {critic: {low: -0.01, high: 0.01}}
      td: {failure_prediction: zero, previous_prediction: as_predicted}
      zero_tolerance: 1.0e-9
      seeds: {seed: frozen}
      outputs:
        v:
          F: 0.9
          K: 0.1
          g: 0.0
          exploration: {noise: gaussian, sigma: 0.1}
          reinforcement: "-1 when abs(x) > x_max else 0"
      failures:
        fell: "abs(x) > x_max"
"""


def diagnostics(tmp_path: Path, text: str) -> list[str]:
    """Every learning diagnostic of ``text``, rendered without its file name."""
    path = tmp_path / "r.yaml"
    path.write_text(text)
    document = load_document(path)
    ruleset, problems = build_ruleset(document)
    assert not problems
    return [d.render().split("\n")[0].replace(f"{path}:", "") for d in
            check_learning(document, ruleset)]


def test_schema_accepts_both_rulesets_learning() -> None:
    validator = jsonschema.Draft202012Validator(load_schema("learning"))
    assert not list(validator.iter_errors(load_document(CARTPOLE).data["learning"]))
    assert not list(validator.iter_errors(yaml.safe_load(POINT)["learning"]))


def test_schema_refuses_an_undeclared_choice() -> None:
    data = yaml.safe_load(POINT)["learning"]
    del data["behaviours"]["steer"]["td"]["failure_prediction"]
    errors = list(jsonschema.Draft202012Validator(load_schema("learning")).iter_errors(data))
    assert [e.message for e in errors] == ["'failure_prediction' is a required property"]


def test_the_cartpole_spec() -> None:
    document = load_document(CARTPOLE)
    spec = build_learning(document, build_ruleset(document)[0])
    (balance,) = spec.behaviours
    assert (balance.mapping, balance.prediction) == ("threshold", "linear")
    assert (balance.alpha, balance.beta, balance.gamma, balance.rho, balance.lam) == (
        1000.0, 0.5, 0.95, 0.9, 0.8)
    (force,) = balance.actions
    assert (force.output, force.F, force.g, force.sigma) == ("force", 10.0, 0.0, 0.01)
    assert balance.failures == ()  # the world's failure ends the trials
    assert force.reinforcement.names == {"theta", "x", "theta_limit", "x_limit"}
    assert dict(spec.constants)["x_limit"] == 2.4


def test_a_clean_section_has_no_diagnostics(tmp_path: Path) -> None:
    assert diagnostics(tmp_path, POINT) == []


@pytest.mark.parametrize(("change", "expected"), [
    (("    steer:\n      actor", "    stear:\n      actor"),
     "27:5: error[E501]: no behaviour 'stear' in the ruleset; did you mean 'steer'?"),
    (("        v:\n          F", "        speed:\n          F"),
     "36:9: error[E502]: no output 'speed' in behaviour 'steer'; its outputs are v, w"),
    (("        v:\n          F", "        w:\n          F"),
     ("36:9: error[E503]: output 'w' of behaviour 'steer' is learned, so it needs 'rule_sets' "
     "(per-rule output sets whose centres learning moves)")),
    (("          K: 0.1\n", ""),
     "36:9: error[E504]: 'v' needs 'K' (eq. 26's K_m) for the 'centres' mapping"),
    (("x_max else 0", "x_mx else 0"),
     "41:44: error[E485]: unknown name 'x_mx'; did you mean 'x_max'?"),
    (('"-1 when abs(x) > x_max else 0"', '"abs(x) > x_max"'),
     ("41:26: error[E507]: 'abs(x) > x_max' must be a number (a reinforcement signal); it is a "
     "condition")),
    (('fell: "abs(x) > x_max"', 'fell: "abs(x) - x_max"'),
     "43:15: error[E507]: 'abs(x) - x_max' must be a condition (a failure); it is a number"),
    (("seeds: {seed: frozen}", "seeds: {expert: frozen}"),
     ("24:17: error[E506]: this rule fixes the learned output 'v' at 0.0 but its tag 'seed' is "
     "not one of learning.behaviours.steer.seeds; write 'v is ?' or declare the tag frozen or "
     "initial")),
    (("initial: {critic: {low: -0.01, high: 0.01}}", "initial: {critic: {low: 0.1, high: 0.0}}"),
     "31:25: error[E508]: the critic's initial range must have low <= high; found [0.1, 0.0]"),
    (("F: 0.9", "F: 1.5"),
     ("36:9: warning[W501]: the 'centres' mapping reaches [-1.36364, 1.36364], outside the "
     "universe [-1, 1] of 'v'")),
])
def test_diagnostics(tmp_path: Path, change: tuple[str, str], expected: str) -> None:
    assert change[0] in POINT
    found = diagnostics(tmp_path, POINT.replace(*change))
    assert expected in found, found


def test_unused_seed_tag_and_term_consequent(tmp_path: Path) -> None:
    text = POINT.replace("seeds: {seed: frozen}", "seeds: {seed: frozen, expert: initial}")
    text = text.replace('"if x is zero then v is 0.0"', '"if x is zero then v is 0.0, w is low"')
    assert diagnostics(tmp_path, text) == [
        "34:29: warning[W502]: no rule of behaviour 'steer' is tagged 'expert'"]
    text = POINT.replace('- "grid x then v is ?"', '- "grid x then v is ?, w is low"')
    text = text.replace("        v:\n          F", "        w:\n          F")
    found = diagnostics(tmp_path, text)
    assert [d.split(": ")[0] for d in found].count("23:10") == 1
    assert ("23:10: error[E505]: this rule sets the learned output 'w' to the term 'low'; "
            "learned outputs take per-rule sets: write a centre or '?'") in found


def test_threshold_mapping_takes_no_k_and_no_seeds(tmp_path: Path) -> None:
    text = POINT.replace("actor: {mapping: centres, zero_weights: offset}",
                         "actor: {mapping: threshold}")
    assert diagnostics(tmp_path, text) == [
        ("34:7: error[E509]: expert seeds give rules centres, which only the 'centres' mapping "
        "uses; the 'threshold' mapping has none"),
        ("38:11: error[E504]: 'K' is eq. 26's constant, which the 'threshold' mapping does not "
        "use; remove it"),
        ("36:9: warning[W501]: the 'threshold' mapping reaches [-0.9, 0.9], outside the universe "
        "[-1, 1] of 'v'")][:2]


def test_build_learning_raises_with_every_error(tmp_path: Path) -> None:
    path = tmp_path / "r.yaml"
    path.write_text(POINT.replace("x_max else 0", "x_mx else 0").replace("          K: 0.1\n", ""))
    document = load_document(path)
    with pytest.raises(ConfigError) as caught:
        build_learning(document, build_ruleset(document)[0])
    assert sorted(d.code for d in caught.value.errors) == ["E485", "E504"]


def test_schema_is_valid_json_schema() -> None:
    schema = json.loads((ROOT / "schemas" / "learning.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
