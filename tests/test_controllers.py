"""Controllers made from a ruleset by name: fuzzy behaviours, expression behaviours (the force
field, checked by hand), selectors; the controllers section's located errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine import InputError, validate
from fuzzyengine.compiler.behaviour import compile_behaviour
from fuzzyengine.config.validation import load
from fuzzyengine.control.controllers import (
    BehaviourController,
    ExpressionController,
    SelectorController,
    load_controller,
)
from fuzzyengine.inference.evaluation import evaluate

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator" / "selector.yaml"
PRIORITY = ROOT / "rulesets" / "examples" / "priority_selector.yaml"
ANGLES = np.radians((np.arange(1, 19) - 9.5) * 11.25)
K_ATT, K_REP, TOP = 0.75, 0.003, 0.35   # rulesets/navigator/force_field.yaml, the paper robot


def field_inputs(readings: np.ndarray, psi: np.ndarray) -> dict[str, np.ndarray]:
    count = len(psi)
    return {"readings": readings, "sensor_angles": np.broadcast_to(ANGLES, (count, 18)),
            "psi": psi, "max_range": np.full(count, 1.6), "top_speed": np.full(count, TOP)}


def test_controllers_are_chosen_by_name() -> None:
    assert isinstance(load_controller(NAVIGATOR), SelectorController)        # the default
    assert isinstance(load_controller(NAVIGATOR, "navigator"), SelectorController)
    assert isinstance(load_controller(NAVIGATOR, "force_field"), ExpressionController)
    avoidance = load_controller(NAVIGATOR, "avoidance")
    assert isinstance(avoidance, BehaviourController)
    assert avoidance.inputs == tuple((f"d{i}", False) for i in range(1, 6))
    with pytest.raises(InputError, match=r"ruleset 'navigator' has no controller 'force-field'; "
                       r"it has navigator \(selector\), avoidance \(behaviour\), goal_seeking "
                       r"\(behaviour\), force_field \(expression\)"):
        load_controller(NAVIGATOR, "force-field")


def test_a_ruleset_with_several_behaviours_and_no_selector_needs_a_name() -> None:
    with pytest.raises(InputError, match="several controllers and no selector; name one"):
        load_controller(ROOT / "rulesets" / "navigator" / "force_field.yaml")


def test_the_force_field_in_free_space_turns_to_the_goal_at_top_speed() -> None:
    field = load_controller(NAVIGATOR, "force_field")
    psi = np.array([0.0, 0.3, -1.0, 2.5])
    actions = field.act(field_inputs(np.full((4, 18), 1.6), psi), {}).actions
    # nothing in range: the resultant is the attraction k_att (cos psi, sin psi)
    assert actions[:, 0] == pytest.approx(np.clip(K_ATT * np.cos(psi), 0, TOP))
    assert actions[:, 1] == pytest.approx(psi)


def test_the_force_field_pushes_away_from_each_reading_by_its_inverse_square() -> None:
    field = load_controller(NAVIGATOR, "force_field")
    readings = np.full((1, 18), 1.6)
    readings[0, 9] = 0.5                       # sensor 10, 5.625 degrees to the left
    readings[0, 2] = 0.4                       # sensor 3, 73.125 degrees to the right
    decision = field.act(field_inputs(readings, np.array([0.2])), {})
    push = {9: K_REP / 0.5**2, 2: K_REP / 0.4**2}           # k_rep / delta_j^2
    fx = K_ATT * math.cos(0.2) - sum(p * math.cos(ANGLES[j]) for j, p in push.items())
    fy = K_ATT * math.sin(0.2) - sum(p * math.sin(ANGLES[j]) for j, p in push.items())
    assert decision.actions[0] == pytest.approx([min(fx, TOP), math.atan2(fy, fx)])
    assert decision.active.tolist() == [0] and field.behaviours == ("force_field",)


def test_where_the_forces_cancel_the_force_field_stops() -> None:
    field = load_controller(NAVIGATOR, "force_field")
    readings = np.full((1, 18), 1.6)
    readings[0, 8] = readings[0, 9] = math.sqrt(K_REP * 2 * math.cos(ANGLES[9]) / K_ATT)
    decision = field.act(field_inputs(readings, np.array([0.0])), {})
    assert decision.actions[0, 0] == pytest.approx(0.0, abs=1e-12)   # Fig. 17 (D): stopped


def test_one_robot_takes_the_fast_path_and_agrees_with_the_batch() -> None:
    ruleset = load(NAVIGATOR)
    controller = BehaviourController(compile_behaviour(ruleset.behaviour("avoidance")))
    rng = np.random.default_rng(3)
    suits = {f"d{i}": rng.uniform(0.2, 1.8, 6) for i in range(1, 6)}
    batch = controller.actions(suits, None)
    assert batch == pytest.approx(evaluate(controller.tables,
                                           np.column_stack(list(suits.values()))).outputs)
    for row in range(6):
        one = controller.actions(suits, np.array([row]))
        assert one == pytest.approx(batch[row:row + 1])


def test_a_selector_asks_its_members_and_reorders_their_columns(tmp_path: Path) -> None:
    text = PRIORITY.read_text(encoding="utf-8").replace(
        '      v: "0"\n      dtheta: "1.2 when d4 + d5 >= d1 + d2 else -1.2"',
        '      dtheta: "1.2 when d4 + d5 >= d1 + d2 else -1.2"\n      v: "0"')
    path = tmp_path / "priority.yaml"
    path.write_text(text, encoding="utf-8")
    controller = load_controller(path)
    assert controller.members["escape"].outputs == ("dtheta", "v")
    suits = {"d1": np.array([1.0, 1.5]), "d2": np.array([1.0, 1.5]), "d3": np.array([0.3, 1.5]),
             "d4": np.array([1.5, 1.5]), "d5": np.array([1.5, 1.5]),
             "psi": np.array([0.0, 0.0])}
    decision = controller.act(suits, controller.start(2))
    assert controller.outputs == ("dtheta", "v")                  # as its first behaviour's
    assert [controller.behaviours[i] for i in decision.active] == ["escape", "seek"]
    assert decision.actions[0].tolist() == [1.2, 0.0]           # turn on the spot
    assert decision.actions[1] == pytest.approx([0.0, 0.3])     # seek (v, dtheta) reordered


def test_missing_inputs_are_an_input_error_not_a_traceback() -> None:
    field = load_controller(NAVIGATOR, "force_field")
    with pytest.raises(InputError, match="controller 'force_field' needs the inputs max_range"):
        field.act({"readings": np.ones((1, 18)), "sensor_angles": ANGLES[None],
                   "psi": np.zeros(1), "top_speed": np.ones(1)}, {})


BASE = """\
kind: ruleset
name: t
constants: {k: 1.0}
behaviours:
  go:
    inputs: {d3: {universe: [0, 2], terms: {all: {shape: rectangle, params: [0, 2]}}}}
    outputs:
      v: {universe: [0, 1], terms: {one: {shape: triangle, params: [0, 0.5, 1]}},
          no_rule_fired: {action: error}}
    rules: "if d3 is all then v is one"
controllers:
  spin:
    kind: expression
    inputs: {readings: vector, psi: scalar}
    terms: {push: k / readings}
    outputs: {v: sum(push), dtheta: psi}
"""


def _problems(tmp_path: Path, text: str) -> list[str]:
    path = tmp_path / "t.yaml"
    path.write_text(text, encoding="utf-8")
    return [f"{d.location.line}:{d.location.column} {d.code} {d.message}" for d in validate(path)]


@pytest.mark.parametrize(("old", "new", "expected"), [
    ("outputs: {v: sum(push)", "outputs: {v: push",
     "16:18 E704 'push' must give one value per robot, but it reads the vector(s) push without "
     "reducing them (sum, min_over, max_over, count, any, all)"),
    ("dtheta: psi}", "dtheta: psi < 1}",
     "16:37 E703 'psi < 1' must be a number; it is a condition"),
    ("terms: {push: k / readings}", "terms: {push: k / reading}",
     "15:23 E485 unknown name 'reading'; did you mean 'readings'?"),
    ("  spin:\n", "  go:\n",
     "12:3 E702 controller 'go' has the name of a behaviour; controllers and behaviours are "
     "chosen by name, so rename one"),
    ("terms: {push: k / readings}", "terms: {push: k / readings, psi: push}",
     "15:33 E709 'psi' is already an input of controller 'spin'; give it another name"),
    ("kind: expression", "kind: fuzzy",
     "13:11 E012 'controllers.spin.kind' must be 'expression'; found string 'fuzzy'"),
])
def test_controller_problems_are_located_and_worded(tmp_path: Path, old: str, new: str,
                                                     expected: str) -> None:
    assert _problems(tmp_path, BASE) == []
    assert old in BASE
    assert _problems(tmp_path, BASE.replace(old, new)) == [expected]


def _navigator_copy(tmp_path: Path, swap: str) -> Path:
    """The shipped rulesets and worlds copied, with a file in the navigator's folder that
    includes its selector under ``swap`` (a selector section)."""
    import shutil

    for folder in ("rulesets", "worlds"):
        shutil.copytree(ROOT / folder, tmp_path / folder)
    path = tmp_path / "rulesets" / "navigator" / "swapped.yaml"
    path.write_text("kind: ruleset\nname: swapped\ninclude: [selector.yaml]\n" + swap,
                    encoding="utf-8")
    return path


def test_replacing_a_candidate_alone_swaps_the_behaviour_its_choice_rule_chooses(
        tmp_path: Path) -> None:
    """The shipped selector's choice rules name the candidates c_a and c_g, so an including
    file that replaces c_g alone (the tutorial's one edit) makes the rule choosing c_g choose
    the new behaviour: no W710, and the selector runs that behaviour."""
    from fuzzyengine.config.source import load_document
    from fuzzyengine.control.selector_spec import build_selector

    path = _navigator_copy(tmp_path, "selector:\n  candidates: {c_g: force_field}\n")
    assert validate(path) == []
    spec = build_selector(load_document(path), load(path))
    assert [rule.behaviour for rule in spec.choose] == ["avoidance", "force_field"]
    shipped = build_selector(load_document(NAVIGATOR), load(NAVIGATOR))
    assert [rule.behaviour for rule in shipped.choose] == ["avoidance", "goal_seeking"]


def test_a_choice_rule_names_a_behaviour_or_a_candidate_that_exists(tmp_path: Path) -> None:
    unknown = _navigator_copy(tmp_path / "a", "selector:\n  choose:\n"
                              "    - {candidate: c_x, when: \"avoid > 0\"}\n"
                              "    - {candidate: c_g}\n")
    [problem] = [d for d in validate(unknown) if d.severity == "error"]
    assert (problem.code, problem.location.line) == ("E711", 6)
    assert "no candidate 'c_x' in the selector; did you mean" in problem.message
    neither = _navigator_copy(tmp_path / "b", "selector:\n  choose:\n    - {when: \"avoid > 0\"}\n"
                              "    - {candidate: c_g}\n")
    [problem] = [d for d in validate(neither) if d.severity == "error"]
    assert "a 'behaviour' or a 'candidate', one of them" in problem.message
    both = _navigator_copy(tmp_path / "c", "selector:\n  choose:\n"
                           "    - {candidate: c_g, behaviour: avoidance}\n")
    assert [d.code for d in validate(both) if d.severity == "error"]
