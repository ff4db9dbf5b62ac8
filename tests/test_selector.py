"""The behaviour selector: declared sections checked with located errors, the navigator's
selector (eqs. 27-29) on hand-made situations, its Gamma recursion, the paper's constants'
failure, and a second (priority, three-behaviour) selector declared without code."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine import validate
from fuzzyengine.config.source import load_document
from fuzzyengine.config.validation import load
from fuzzyengine.control.selector import Selector
from fuzzyengine.control.selector_spec import build_selector

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator" / "selector.yaml"
PAPER = ROOT / "rulesets" / "navigator" / "selector_paper.yaml"
PRIORITY = ROOT / "rulesets" / "examples" / "priority_selector.yaml"
ANGLES = np.radians((np.arange(1, 19) - 9.5) * 11.25)   # the paper robot's sensor directions
AVOID, CRUISE = (0.1, 0.8), (0.3, 0.0)   # hand-made actions: slow down and turn; go on


def selector(path: Path) -> Selector:
    return Selector(build_selector(load_document(path), load(path)))


def robot_inputs(readings: np.ndarray, psi: float = 0.0, z: float = 5.0) -> dict[str, np.ndarray]:
    """One paper robot's inputs (what fuzzyengine.runs.episodes.world_inputs gives)."""
    return {"readings": readings[None], "sensor_angles": ANGLES[None], "psi": np.array([psi]),
            "z": np.array([z]), "time_step": np.array([0.25]), "robot_radius": np.array([0.2]),
            "max_range": np.array([1.6])}


def wall_ahead(distance: float) -> np.ndarray:
    """Readings of a wall across the four front sensors (8-11) at ``distance``."""
    readings = np.full(18, 1.6)
    readings[7:11] = distance
    return readings


def fixed(avoidance: tuple[float, float], goal_seeking: tuple[float, float]):
    actions = {"avoidance": np.array([avoidance]), "goal_seeking": np.array([goal_seeking])}
    return lambda name, rows: actions[name]


def state(gamma: float, speed: float = 0.3, **memory: float) -> dict[str, np.ndarray]:
    """The navigator selector's state: Gamma, the last speed, and the blocked-way memory (by
    default: not avoiding, no latch)."""
    values = {"Gamma": gamma, "last_v": speed, "was_avoiding": 0.0, "latch": 0.0}
    return {name: np.array([value]) for name, value in {**values, **memory}.items()}


def side_seen() -> np.ndarray:
    """Open space but for an obstacle 1.5 m from sensor 1 (95.6 degrees to the right): in
    range, so the navigator may avoid, and behind the robot's motion, so E_rep is still 0."""
    readings = np.full(18, 1.6)
    readings[0] = 1.5
    return readings


def goal_line_blocked(distance: float = 1.2) -> np.ndarray:
    """Open space but for an obstacle ``distance`` ahead of the two middle sensors (9, 10, at
    -+5.6 degrees): across the straight line to a goal ahead (psi = 0)."""
    readings = np.full(18, 1.6)
    readings[8:10] = distance
    return readings


def write(tmp_path: Path, selector_text: str, extra: str = "") -> Path:
    """A ruleset with two tiny behaviours a and b (outputs v, dtheta) and the given selector."""
    behaviour = """
    inputs: {d3: {universe: [0, 2], terms: {near: {shape: left_shoulder, params: [0.5, 1]},
                                            far: {shape: right_shoulder, params: [0.5, 1]}}}}
    outputs:
      v: {universe: [0, 0.4], rule_sets: {shape: triangle, half_width: 0.05, initial_centre: 0.2},
          no_rule_fired: {action: error}}
      dtheta: {universe: [-1, 1], rule_sets: {shape: triangle, half_width: 0.1,
               initial_centre: 0}, no_rule_fired: {action: error}}
    rules: "if d3 is near then v is 0.1, dtheta is 0.5  if d3 is far then v is 0.3, dtheta is 0"
"""
    path = tmp_path / "ruleset.yaml"
    path.write_text("kind: ruleset\nname: t\nconstants: {k: 2.0}\nbehaviours:\n  a:" + behaviour
                    + "  b:" + behaviour + extra + "selector:\n" + selector_text, encoding="utf-8")
    return path


def problems(path: Path) -> list[str]:
    return [f"{d.location.line}:{d.location.column} {d.code} {d.message}"
            for d in validate(path)]


# --- the declared selectors load ----------------------------------------------------------

def test_the_navigator_selector_is_declared_not_coded() -> None:
    spec = build_selector(load_document(NAVIGATOR), load(NAVIGATOR))
    assert spec.name == "navigator"
    assert spec.candidates == (("c_a", "avoidance"), ("c_g", "goal_seeking"))
    assert spec.behaviours == ("avoidance", "goal_seeking")
    assert spec.actions == ("v", "dtheta")
    assert [s.name for s in spec.state] == ["Gamma", "last_v", "was_avoiding", "latch"]
    assert [s.initial for s in spec.state] == [0.5, 0.0, 0.0, 0.0]
    assert spec.potential is not None
    assert {n for n, _ in spec.potential.variables} <= {n for n, _ in spec.potential.prediction}
    assert [r.behaviour for r in spec.choose] == ["avoidance", "goal_seeking"]
    assert str(spec.choose[0].when) == "avoid > 0" and spec.choose[1].when is None


def test_the_paper_variant_keeps_table_one_constants() -> None:
    constants = dict(load(PAPER).constants)
    assert (constants["a_max"], constants["K_r"], constants["chi"]) == (0.01, 0.0003, 0.0003)
    assert constants["time_unit"] == 1.0
    assert dict(load(NAVIGATOR).constants)["time_unit"] == 0.25


# --- hand-made situations (declared constants) --------------------------------------------

def test_open_space_facing_the_goal_gives_goal_seeking_with_hand_computed_changes() -> None:
    choice = selector(NAVIGATOR).step(robot_inputs(np.full(18, 1.6)), state(0.5),
                                      fixed(AVOID, CRUISE))
    assert choice.chosen.tolist() == [1]                       # goal seeking
    a, u = 0.01, 0.25                                          # m/u^2, s per time unit

    def e_att(speed: float, psi: float, z: float) -> float:    # eq. 28, speed in m/u
        toward = speed * math.cos(psi)
        return (math.sqrt(2 * toward**2 + 4 * a * z) - toward) / a

    now = e_att(0.3 * u, 0.0, 5.0)
    assert choice.record["potential.E_att"][0] == pytest.approx(now)
    assert choice.record["potential.E_rep"][0] == 0.0            # nothing in range
    cruise = e_att(0.3 * u, 0.0, 5.0 - 0.3 * 0.25)             # straight on: z shrinks by v dt
    goal_after_turn = (5 * math.sin(-0.8), 5 * math.cos(-0.8) - 0.1 * 0.25)   # turn, then move
    turned = e_att(0.1 * u, math.atan2(*goal_after_turn), math.hypot(*goal_after_turn))
    assert choice.record["c_g"][0] == pytest.approx(cruise - now)
    assert choice.record["c_a"][0] == pytest.approx(turned - now)
    pi = 0.5 * math.exp(0.5 * (turned - now)) - 0.5 * math.exp(0.5 * (cruise - now))
    assert choice.record["Pi"][0] == pytest.approx(pi) and pi > 0      # eq. 29
    assert choice.state["Gamma"][0] == pytest.approx(min(1 / (1 + math.exp(-3.0 * pi)), 0.9))
    assert choice.state["last_v"][0] == 0.3
    assert choice.actions.tolist() == [list(CRUISE)]


@pytest.mark.parametrize(("distance", "chosen"), [(0.3, 0), (0.5, 0), (0.7, 0), (1.0, 1),
                                                  (1.6, 1)])
def test_a_wall_dead_ahead_switches_to_avoidance_within_about_four_radii(distance: float,
                                                                          chosen: int) -> None:
    choice = selector(NAVIGATOR).step(robot_inputs(wall_ahead(distance)), state(0.5),
                                      fixed(AVOID, CRUISE))
    assert choice.chosen.tolist() == [chosen]
    if chosen == 0:   # the repulsive change outweighs the attractive cost of avoiding
        assert choice.record["c_g.E_rep"][0] > 0 > choice.record["c_a.E_rep"][0]
        assert choice.record["c_a"][0] < choice.record["c_g"][0]


def test_the_repulsive_potential_uses_forward_sensors_in_range_only() -> None:
    behind_the_sides = np.full(18, 1.6)
    behind_the_sides[[0, 17]] = 0.3            # sensors 1 and 18 point 95.6 degrees aside
    choice = selector(NAVIGATOR).step(robot_inputs(behind_the_sides), state(0.5),
                                      fixed(CRUISE, CRUISE))
    assert choice.record["potential.E_rep"][0] == 0.0    # cos(phi) < 0: moving away from them


def test_the_denominator_floor_keeps_the_potential_finite_and_positive_at_contact() -> None:
    choice = selector(NAVIGATOR).step(robot_inputs(wall_ahead(0.01)), state(0.5),
                                      fixed(AVOID, CRUISE))
    e_rep = choice.record["potential.E_rep"][0]
    # each front sensor at its floor: K_r a_max v cos(phi) / D_min, v = 0.3 m/s = 0.075 m/u
    floor = sum(20.0 * 0.01 * 0.075 * math.cos(phi) / 0.0005 for phi in ANGLES[7:11])
    assert e_rep == pytest.approx(floor)
    assert choice.chosen.tolist() == [0]


def test_many_robots_in_one_step_equal_one_at_a_time() -> None:
    chooser = selector(NAVIGATOR)
    readings = np.stack([wall_ahead(d) for d in (0.3, 0.6, 1.2, 1.6)])
    many = robot_inputs(readings[0])
    many = {k: np.repeat(v, 4, axis=0) for k, v in many.items()}
    many["readings"] = readings
    actions = {"avoidance": np.tile(AVOID, (4, 1)), "goal_seeking": np.tile(CRUISE, (4, 1))}
    batch = chooser.step(many, {k: np.repeat(v, 4) for k, v in state(0.5).items()},
                         lambda name, rows: actions[name])
    for i, row in enumerate(readings):
        one = chooser.step(robot_inputs(row), state(0.5), fixed(AVOID, CRUISE))
        assert batch.chosen[i] == one.chosen[0]
        assert batch.state["Gamma"][i] == pytest.approx(one.state["Gamma"][0])


# --- the Gamma recursion (eq. 29) ---------------------------------------------------------

def _run(chooser: Selector, gamma: float, steps: int) -> tuple[list[float], list[int]]:
    gammas, chosen = [], []
    current = state(gamma)
    for _ in range(steps):
        choice = chooser.step(robot_inputs(side_seen()), current, fixed(CRUISE, CRUISE))
        current = choice.state
        gammas.append(float(current["Gamma"][0]))
        chosen.append(int(choice.chosen[0]))
    return gammas, chosen


def test_gamma_is_bistable_so_the_choice_is_sticky() -> None:
    # Equal actions give equal changes c, so Pi = (2 Gamma - 1) f(c) and the choice is
    # Gamma's memory alone; chi f(c) > 2 gives two stable fixed points (hand iteration below).
    chooser = selector(NAVIGATOR)
    c = float(chooser.step(robot_inputs(side_seen()), state(0.5),
                           fixed(CRUISE, CRUISE)).record["c_g"][0])
    f = math.exp(0.5 * c)
    assert 3.0 * f > 2
    high, low = 0.8, 0.2
    for _ in range(200):
        high = 1 / (1 + math.exp(-3.0 * (2 * high - 1) * f))
        low = 1 / (1 + math.exp(-3.0 * (2 * low - 1) * f))
    gammas, chosen = _run(chooser, 0.55, 40)
    assert chosen == [1] * 40 and gammas[-1] == pytest.approx(high) and high > 0.8
    gammas, chosen = _run(chooser, 0.45, 40)
    assert chosen == [0] * 40 and gammas[-1] == pytest.approx(low) and low < 0.2


def test_a_latched_behaviour_still_gives_way_to_a_much_better_one() -> None:
    chooser = selector(NAVIGATOR)
    gammas, _ = _run(chooser, 0.45, 40)         # latched on avoidance, Gamma ~ 0.13
    # the way to the goal is free (the obstacle is aside): the blocked-way memory lets go
    free = robot_inputs(side_seen())
    current = state(gammas[-1], was_avoiding=1.0, latch=40.0)
    choices = []
    for _ in range(3):                          # avoidance would now slow down and turn away
        choice = chooser.step(free, current, fixed(AVOID, CRUISE))
        choices.append(int(choice.chosen[0]))
        current = choice.state
    assert choices[-1] == 1


def test_gamma_is_kept_off_zero_so_the_latch_can_end() -> None:
    chooser, current, gammas = selector(NAVIGATOR), state(0.5), []
    for _ in range(20):      # a wall ahead: eq. 29 alone drives Gamma to ~1e-300 in ten steps
        choice = chooser.step(robot_inputs(wall_ahead(0.3)), current, fixed(AVOID, CRUISE))
        assert choice.chosen.tolist() == [0]
        current = choice.state
        gammas.append(float(current["Gamma"][0]))
    assert min(gammas) == pytest.approx(0.1) and gammas[-1] == pytest.approx(0.1)  # Gamma_min


def test_nothing_in_range_means_goal_seeking_whatever_eq_29_says() -> None:
    chooser = selector(NAVIGATOR)
    choice = chooser.step(robot_inputs(np.full(18, 1.6)), state(0.1), fixed(CRUISE, CRUISE))
    assert choice.record["Pi"][0] < 0 and choice.chosen.tolist() == [1]
    assert choice.state["was_avoiding"][0] == 0


def _held(readings: np.ndarray, psi: float = 0.0, z: float = 5.0, latch: float = 10) -> int:
    """The choice (equal actions, Gamma at its upper floor, so eq. 29 alone picks goal
    seeking) after avoidance was chosen for ``latch`` steps."""
    choice = selector(NAVIGATOR).step(robot_inputs(readings, psi=psi, z=z),
                                      state(0.9, was_avoiding=1.0, latch=latch),
                                      fixed(CRUISE, CRUISE))
    assert choice.record["Pi"][0] > 0
    return int(choice.chosen[0])


def test_the_memory_holds_avoidance_while_the_way_to_the_goal_is_blocked() -> None:
    assert _held(goal_line_blocked()) == 0             # an obstacle on the line to the goal
    assert _held(goal_line_blocked(), psi=0.25) == 0   # 0.2 m from the line: within 2R
    assert _held(goal_line_blocked(), psi=0.6) == 1    # 0.67 m from it: the way is free
    assert _held(side_seen()) == 1                     # the obstacle aside: free
    assert _held(side_seen(), psi=2.0) == 0            # goal behind, outside the sensors' fan
    assert _held(goal_line_blocked(), z=1.3) == 1      # the obstacle is beyond the goal
    assert _held(goal_line_blocked(), latch=119) == 0
    assert _held(goal_line_blocked(), latch=120) == 1  # max_latch steps in a row: let go


def test_an_obstacle_beyond_the_goal_is_not_avoided() -> None:
    chooser = selector(NAVIGATOR)
    # a wall 0.3 m ahead (0.5 m from the centre), the goal 0.4 m ahead: between them
    choice = chooser.step(robot_inputs(wall_ahead(0.3), z=0.4), state(0.5), fixed(AVOID, CRUISE))
    assert choice.record["potential.E_rep"][0] == 0.0 and choice.record["near"][0] == 0
    assert choice.chosen.tolist() == [1]
    again = chooser.step(robot_inputs(wall_ahead(0.3), z=3.0), state(0.5), fixed(AVOID, CRUISE))
    assert again.chosen.tolist() == [0]                # the same wall before the goal


def test_the_papers_constants_make_obstacles_irrelevant_and_gamma_memoryless() -> None:
    chooser = selector(PAPER)
    for distance in (0.3, 0.5, 1.0):
        choice = chooser.step(robot_inputs(wall_ahead(distance)), state(0.5),
                              fixed(AVOID, CRUISE))
        assert choice.chosen.tolist() == [1]             # drives on into the wall
        assert abs(choice.record["c_a.E_rep"][0]) < 3e-3  # repulsion: ~1e-4 .. 2e-3
        assert abs(choice.record["c_a.E_att"][0]) > 5     # attraction: several units
    gammas, _ = _run(chooser, 0.8, 3)
    assert all(abs(g - 0.5) < 3e-4 for g in gammas)        # chi = 0.0003: no memory


# --- located errors ---------------------------------------------------------------------

SELECTOR_OK = """\
  name: pick
  inputs: {d3: scalar, readings: vector}
  choose:
    - {behaviour: a, when: "d3 < 0.5"}
    - {behaviour: b}
"""


def test_a_small_valid_selector_has_no_problems(tmp_path: Path) -> None:
    assert problems(write(tmp_path, SELECTOR_OK)) == []


@pytest.mark.parametrize(("old", "new", "expected"), [
    ("{behaviour: a, when", "{behaviour: avoid, when",
     ("27:19 E701 no behaviour or controller 'avoid' in the ruleset; its behaviours and "
     "controllers are a, b")),
    ("{behaviour: b}", "{behaviour: b, when: \"d3 > 1\"}",
     "28:7 E705 the last choice rule must have no 'when' (it is chosen where no other holds)"),
    ("when: \"d3 < 0.5\"", "when: \"d3 + 1\"",
     "27:28 E703 'd3 + 1' must be a condition (a test such as 'x < 1'); it is a number"),
    ("when: \"d3 < 0.5\"", "when: \"readings < 0.5\"",
     ("27:28 E704 'readings < 0.5' must give one value per robot, but it reads the vector(s) "
     "readings without reducing them (sum, min_over, max_over, count, any, all)")),
    ("when: \"d3 < 0.5\"", "when: \"d4 < 0.5\"",
     "27:29 E485 unknown name 'd4'; the known names are d3, k, readings"),
    ("when: \"d3 < 0.5\"", "when: \"prev(d3) < 0.5\"",
     ("27:28 E710 'prev(d3) < 0.5' uses prev(), which selectors and controllers do not keep; "
     "declare a selector state variable instead")),
    ("name: pick", "name: a",
     ("24:9 E702 the selector's name 'a' is already the name of a behaviour or controller; "
     "controllers are chosen by name, so give it another")),
    ("inputs: {d3: scalar,", "inputs: {k: scalar, d3: scalar,",
     "25:12 E709 'k' is already a ruleset constant; give it another name"),
])
def test_selector_problems_are_located_and_worded(tmp_path: Path, old: str, new: str,
                                                   expected: str) -> None:
    assert old in SELECTOR_OK
    assert problems(write(tmp_path, SELECTOR_OK.replace(old, new))) == [expected]


POTENTIAL = """\
  name: pick
  inputs: {d3: scalar}
  candidates: {c_a: a, c_b: b}
  potential:
    variables: {gap: d3, speed: d3 * 0}
    prediction: {gap: d3 - v, speed: v}
    value: k / gap + speed
  state:
    G: {initial: 0.5, update: "G + c_a"}
  terms: {P: c_a - c_b}
  choose:
    - {behaviour: a, when: "P < 0"}
    - {behaviour: b}
"""


def test_a_potential_selector_is_checked_scope_by_scope(tmp_path: Path) -> None:
    assert problems(write(tmp_path, POTENTIAL)) == []
    missing = POTENTIAL.replace("prediction: {gap: d3 - v, speed: v}", "prediction: {gap: d3}")
    assert problems(write(tmp_path, missing)) == [
        ("29:5 E707 potential variable 'speed' has no prediction: declare how it changes over "
        "one step under a candidate action")]
    no_potential = POTENTIAL.replace("  potential:\n    variables: {gap: d3, speed: d3 * 0}\n"
                                     "    prediction: {gap: d3 - v, speed: v}\n"
                                     "    value: k / gap + speed\n", "")
    assert problems(write(tmp_path, no_potential)) == [
        ("26:3 E708 candidates are compared by the change of a potential, but no 'potential' is "
        "declared")]
    # the potential sees only its variables; the state update may read the chosen action
    leaky = POTENTIAL.replace("value: k / gap + speed", "value: k / gap + d3")
    assert problems(write(tmp_path, leaky)) == [
        "30:22 E485 unknown name 'd3'; the known names are gap, k, speed"]
    shadow = POTENTIAL.replace("terms: {P: c_a - c_b}", "terms: {G: c_a - c_b}").replace(
        "P < 0", "G < 0")
    assert problems(write(tmp_path, shadow)) == [
        "33:11 E709 'G' is already a state variable; give it another name"]


def test_behaviours_of_a_selector_must_give_the_same_actions(tmp_path: Path) -> None:
    extra = "controllers:\n  spin:\n    kind: expression\n    inputs: {}\n    outputs: {v: '0'}\n"
    text = SELECTOR_OK.replace("{behaviour: b}", "{behaviour: spin}")
    assert problems(write(tmp_path, text, extra)) == [
        ("33:19 E706 behaviour 'spin' gives v, but 'a' gives v, dtheta: a selector's behaviours "
        "must give the same actions")]


# --- a second selector, declared without code -----------------------------------------------

def test_a_priority_selector_over_three_behaviours_runs_only_the_chosen_one() -> None:
    chooser = selector(PRIORITY)
    assert chooser.behaviours == ("escape", "avoid", "seek")
    asked: list[str] = []

    def act(name: str, rows: np.ndarray | None) -> np.ndarray:
        asked.append(name)
        return np.array([[0.0, 0.0]])

    for (d2, d3, d4), expected in [((1.5, 0.3, 1.5), "escape"), ((0.5, 1.5, 1.5), "avoid"),
                                   ((1.5, 1.5, 1.5), "seek")]:
        asked.clear()
        inputs = {"d2": np.array([d2]), "d3": np.array([d3]), "d4": np.array([d4])}
        choice = chooser.step(inputs, chooser.start(1), act)
        assert chooser.behaviours[choice.chosen[0]] == expected
        assert asked == [expected]       # no candidates: only the chosen behaviour infers
