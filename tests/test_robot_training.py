"""Training the navigator's behaviours in robot worlds: the protocols, and that learning happens.

The protocol tests drive :class:`~fuzzyengine.training.robot_plant.RobotPlant` by hand in the empty
10 m x 10 m arena (R = 0.2 m, dt = 0.25 s: v = 0.2 m/s moves 0.05 m per step); the learning
tests train the shipped navigator (rulesets/navigator) on short runs with fixed seeds.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.config.source import load_document
from fuzzyengine.config.validation import load, validate
from fuzzyengine.errors import ConfigError
from fuzzyengine.learning.loop import prepare, run
from fuzzyengine.learning.session import Context, Session, assign_rows
from fuzzyengine.training.protocol import (
    BehaviourTraining,
    Confined,
    Continuing,
    Curve,
    Episodic,
    Looping,
    Trapped,
    build_training,
)
from fuzzyengine.training.robot_plant import RobotPlant, robot_world
from fuzzyengine.training.train import curve_rows, train
from fuzzyengine.world import load_world
from fuzzyengine.world.geometry import obstacle_clearances

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator"
ARENA = load_world(ROOT / "worlds" / "robots" / "paper_robot.yaml")
CONTINUING = Continuing(steps=1000, first_start=None, steps_back=2, reverse_heading=True,
                        clearance=0.3, trapped=Trapped(confined=Confined(steps=20, radius=0.4)))


def drive(plant: RobotPlant, state: dict, v: float, dtheta: float, steps: int) -> dict:
    """``state`` after ``steps`` steps of the same action."""
    for _ in range(steps):
        state = plant.step(state, {"v": np.array([v]), "dtheta": np.array([dtheta])})
    return state


def rngs(seed: int = 7) -> list[np.random.Generator]:
    return [np.random.default_rng(seed)]


def pose(state: dict) -> tuple[float, float, float]:
    return state["sim.x"][0], state["sim.y"][0], state["sim.theta"][0]


def test_a_failed_trial_restarts_from_the_pose_of_t_minus_2_reversed() -> None:
    plant = RobotPlant((ARENA,), CONTINUING)
    state = drive(plant, plant.placed([(5.0, 5.0, 0.0)]), 0.2, 0.0, 3)   # x: 5.05, 5.10, 5.15
    assert pose(state) == pytest.approx((5.15, 5.0, 0.0))
    restarted = plant.reset(state, np.array([True]), rngs())
    assert pose(restarted) == pytest.approx((5.05, 5.0, math.pi))   # two steps back, reversed
    assert restarted["history_count"][0] == 1 and not restarted["collided"][0]
    assert restarted["obs.d3"][0] == pytest.approx(0.2 + 1.6)       # nothing ahead: R + max


def test_a_young_trial_restarts_from_its_first_pose_and_a_stillborn_one_anew() -> None:
    plant = RobotPlant((ARENA,), CONTINUING)
    one = drive(plant, plant.placed([(5.0, 5.0, 0.5)]), 0.2, 0.0, 1)
    assert pose(plant.reset(one, np.array([True]), rngs())) == pytest.approx(
        (5.0, 5.0, 0.5 - math.pi))
    fresh = plant.placed([(5.0, 5.0, 0.5)])     # failed in its first state: a new random start
    x, y, _ = pose(plant.reset(fresh, np.array([True]), rngs()))
    assert (x, y) != pytest.approx((5.0, 5.0))
    assert min(x, y, 10 - x, 10 - y) >= 0.2 + 0.3                  # rim clear by 0.3 m


def test_a_trapped_robot_ends_its_trial_and_gets_a_new_start() -> None:
    plant = RobotPlant((ARENA,), CONTINUING)
    circling = drive(plant, plant.placed([(5.0, 5.0, 0.0)]), 0.1, 1.0, 19)   # a 2.5 cm circle
    assert plant.ends(circling).tolist() == [0]                     # 19 < window
    circling = drive(plant, circling, 0.1, 1.0, 1)
    assert plant.ends(circling).tolist() == [1] and plant.endings == ("trapped",)
    moved = plant.reset(circling, np.array([True]), rngs())
    assert np.hypot(moved["sim.x"][0] - 5.0, moved["sim.y"][0] - 5.0) > 0.4
    assert moved["confined.count"][0] == 0 and plant.ends(moved).tolist() == [0]
    straight = drive(plant, plant.placed([(2.0, 5.0, 0.0)]), 0.2, 0.0, 40)   # 2 m: not trapped
    assert plant.ends(straight).tolist() == [0]


def test_a_robot_lapping_a_small_circuit_is_trapped_too() -> None:
    looping = Trapped(looping=Looping(steps=200, cells=12, cell_size=0.5))
    plant = RobotPlant((ARENA,), replace(CONTINUING, trapped=looping))
    state, cells = plant.placed([(5.0, 5.0, 0.0)]), []
    for step in range(450):                                         # laps of 0.5 m radius
        state = drive(plant, state, 0.2, 0.1, 1)
        cells.append((int(state["sim.x"][0] // 0.5), int(state["sim.y"][0] // 0.5)))
        assert state["looping.distinct"][0] == len(set(cells[-200:]))   # counted incrementally
        assert plant.ends(state).tolist() == [int(step >= 199)], step
    assert plant.reset(state, np.array([True]), rngs())["looping.distinct"][0] == 0
    wide = drive(plant, plant.placed([(1.0, 5.0, 0.0)]), 0.2, 0.005, 200)   # 10 m of road
    assert plant.ends(wide).tolist() == [0]


def test_the_trapped_window_spans_failure_restarts() -> None:
    plant = RobotPlant((ARENA,), CONTINUING)
    state = drive(plant, plant.placed([(5.0, 5.0, 0.0)]), 0.1, 1.0, 12)
    state = plant.reset(state, np.array([True]), rngs())            # a failure: t - 2 reversed
    assert state["confined.count"][0] == 12
    assert plant.ends(drive(plant, state, 0.1, 1.0, 8)).tolist() == [1]


def test_collisions_fail_or_only_stop_the_robot_as_declared() -> None:
    into_wall = [(9.5, 5.0, 0.0)]                                   # rim 0.3 m from the wall
    for collisions, fails in (("fail", True), ("stop", False)):
        plant = RobotPlant((ARENA,), replace(CONTINUING, collisions=collisions))
        state = drive(plant, plant.placed(into_wall), 0.35, 0.0, 5)
        assert state["sim.x"][0] == pytest.approx(9.8)              # stopped at the contact
        assert plant.failed(state).tolist() == [fails] and state["contacts"][0] >= 1


def test_episodic_trials_follow_the_declared_schedule() -> None:
    world = load_world(ROOT / "worlds" / "paper_goal_seeking.yaml")
    episodic = Episodic(goal="G", starts=("s1", "s2"), trials_per_start=2, order="by_start",
                        max_steps=100)
    assert [episodic.start_of(k) for k in range(5)] == ["s1", "s1", "s2", "s2", "s2"]
    rotating = replace(episodic, order="rotating")
    assert [rotating.start_of(k) for k in range(4)] == ["s1", "s2", "s1", "s2"]
    plant = RobotPlant((world,), episodic)
    state = plant.start(1, rngs())
    s1, s2 = world.start("s1"), world.start("s2")
    assert pose(state) == pytest.approx((s1.x, s1.y, s1.heading))
    for expected in (s1, s2, s2):
        state = plant.reset(drive(plant, state, 0.2, 0.0, 3), np.array([True]), rngs())
        assert pose(state) == pytest.approx((expected.x, expected.y, expected.heading))
    at_goal = plant.placed([(7.2, 0.95, 0.0)])                      # 0.15 m from G (tol. 0.2)
    assert plant.ends(at_goal).tolist() == [1] and plant.endings == ("goal",)


def test_odometry_counts_distance_and_cells_per_window() -> None:
    plant = RobotPlant((ARENA,), CONTINUING, Curve(windows=(10,), cell_size=0.5))
    state = drive(plant, plant.placed([(5.1, 5.1, 0.0)]), 0.2, 0.0, 25)   # x 5.15 .. 6.35
    assert state["travel.10"][0, :3] == pytest.approx([0.5, 0.5, 0.25])
    # cells of 0.5 m: x 5.15..5.60 | 5.65..6.10 | 6.15..6.35, each window counting its own
    assert state["cells.10"][0, :3].tolist() == [2, 2, 1]
    assert plant.free_cells() == 400                                # the empty arena: all fit


def test_an_agent_moves_to_another_world_every_new_world_steps() -> None:
    training_world = load_world(ROOT / "worlds" / "paper_training.yaml")
    protocol = replace(CONTINUING, new_world=5)
    plant = RobotPlant((ARENA, training_world), protocol)
    assert plant.endings == ("trapped", "new_world")
    generators = rngs()
    state = plant.start(1, generators)
    first = int(state["sim.world"][0])
    state = drive(plant, state, 0.0, 0.0, 4)
    assert plant.ends(state).tolist() == [0]
    state = drive(plant, state, 0.0, 0.0, 1)                      # the fifth step in this world
    assert plant.ends(state).tolist() == [2]                      # endings[1]: new_world
    state = plant.reset(state, np.array([True]), generators)
    assert state["sim.world"].tolist() == [1 - first]             # the other of the two
    assert state["world_steps"].tolist() == [0]
    moved_to = plant.worlds[1 - first]
    clearance = obstacle_clearances(moved_to, np.array([pose(state)[:2]])).min()
    assert clearance >= ARENA.robot.radius + protocol.clearance   # a new start there


def test_grown_plant_arrays_merge_back() -> None:
    narrow, wide = np.ones((3, 2)), np.full((1, 4), 2.0)
    merged = assign_rows(narrow, np.array([1]), wide)
    assert merged.tolist() == [[1, 1, 0, 0], [2, 2, 2, 2], [1, 1, 0, 0]]


def test_a_protocol_names_only_starts_and_goals_its_world_has() -> None:
    document = load_document(NAVIGATOR / "ruleset.yaml")
    training = build_training(document, load(NAVIGATOR / "ruleset.yaml"))[1]
    wrong = replace(training, protocol=replace(training.protocol, goal="H", starts=("s1", "s9")))
    where = ("training", "behaviours", "goal_seeking", "protocol")
    with pytest.raises(ConfigError) as caught:
        robot_world(wrong, document)
    messages = [d.message for d in caught.value.diagnostics]
    assert any("starts at 's9', which world 'paper_goal_seeking' does not declare" in m
               for m in messages)
    assert any("heads for goal 'H'" in m and "its goals are G" in m for m in messages)
    assert [d.location.line for d in caught.value.diagnostics] == [
        document.locate((*where, "starts", 1)).line, document.locate((*where, "goal")).line]


def _training(name: str, ruleset: Path = NAVIGATOR / "ruleset.yaml") -> BehaviourTraining:
    document = load_document(ruleset)
    return next(t for t in build_training(document, load(ruleset)) if t.behaviour == name)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_avoidance_learns_failures_fall_from_the_first_to_the_last_window(
        tmp_path: Path, seed: int) -> None:
    result = train(NAVIGATOR / "ruleset.yaml", tmp_path, seed, behaviour="avoidance",
                            steps=3000)
    failures = [row["failures"] for row in curve_rows(result.trained[0], 1000)]
    assert len(failures) == 3 and failures[-1] < failures[0], failures


def test_without_learning_the_robot_keeps_failing(tmp_path: Path) -> None:
    result = train(NAVIGATOR / "ablation_no_learning.yaml", tmp_path, 0,
                            behaviour="avoidance", steps=2000)
    failures = [row["failures"] for row in curve_rows(result.trained[0], 1000)]
    assert min(failures) > 10, failures                              # > 10 per 1,000 steps
    assert not result.trained[0].session.learner.actor.any()        # alpha = 0: omega stays 0


def _avoidance_context(ruleset: Path) -> Context:
    """The avoidance behaviour of ``ruleset`` prepared to train, seed 0 (loaded once: the
    loading costs more than the 600 steps each use of it runs)."""
    document = load_document(ruleset)
    return prepare(ruleset, robot_world(_training("avoidance", ruleset), document), 0,
                   "avoidance")


def _steering_weights(context: Context, tolerance: float | None
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Actor weights (v, dtheta) after 600 avoidance steps of fresh agent 0; ``tolerance``
    replaces the zero tolerance (None: as declared)."""
    if tolerance is not None:
        context = replace(context, learning=replace(context.learning, zero_tolerance=tolerance))
    session = Session.start(context, [0])
    run(context, session, 2**62, steps=600)
    actions = context.learning.action_names
    actor = session.learner.actor[0]
    return actor[actions.index("v")], actor[actions.index("dtheta")]


def test_without_exploration_steering_never_learns() -> None:
    """g_2 = 0 and no noise: dtheta = 0, so its eligibility is 0 and omega_2 stays exactly 0,
    while speed (v > 0) learns.  Without the zero tolerance, the ~1e-18 centroids of symmetric
    sets alone would make omega_2 non-zero: the guard is what keeps it exact."""
    context = _avoidance_context(NAVIGATOR / "ablation_no_exploration.yaml")
    speed, steering = _steering_weights(context, None)
    assert speed.any() and not steering.any()
    _, leaked = _steering_weights(context, 0.0)      # round-off grows into real weights
    assert np.abs(leaked).max() > 1e-3


def test_agents_batched_over_generated_worlds_equal_their_runs_one_by_one() -> None:
    """The shipped avoidance training (the paper's world and a generated family), each agent
    moving to another world every 150 steps: two agents stepped together learn what each
    learns alone (their worlds and starts are drawn from their own generators)."""
    ruleset = NAVIGATOR / "navigator.yaml"
    declared = _training("avoidance", ruleset)
    assert isinstance(declared.world, tuple) and len(declared.world) == 2
    # train --world replaces the list by one world, where there is nowhere to move to
    one = declared.with_overrides(world=ROOT / "worlds" / "paper_training.yaml")
    assert one.protocol.new_world is None and one.protocol.endings == ("trapped",)
    training = replace(declared, protocol=replace(declared.protocol, new_world=150))
    context = prepare(ruleset, robot_world(training, load_document(ruleset)), 3, "avoidance")
    assert len(context.world.plant.worlds) == 21                 # 1 + 5 kinds x 4 worlds
    together = Session.start(context, [0, 1])
    records = run(context, together, 2**62, steps=600)
    for row, agent in enumerate([0, 1]):
        alone = Session.start(context, [agent])
        own = run(context, alone, 2**62, steps=600)
        assert [(r.trial, r.steps, r.cause) for r in own] == [
            (r.trial, r.steps, r.cause) for r in records if r.agent == agent]
        np.testing.assert_array_equal(alone.learner.actor[0], together.learner.actor[row])
        # 600 steps at 150 per world: three moves (a failure on a 150th step would hide one)
        assert [r.cause for r in own].count("new_world") >= 2
    worlds = together.plant["sim.world"].tolist()
    assert all(0 <= w < 21 for w in worlds)


def test_goal_seeking_steps_fall_over_trials_from_one_start() -> None:
    training = _training("goal_seeking")
    one_start = replace(training, protocol=replace(training.protocol, starts=("s1",),
                                                   trials_per_start=3))
    ruleset = NAVIGATOR / "ruleset.yaml"
    context = prepare(ruleset, robot_world(one_start, load_document(ruleset)), 0,
                      "goal_seeking")
    records = run(context, Session.start(context, [0]), 3)
    assert [r.cause for r in records] == ["goal"] * 3
    assert records[-1].steps < records[0].steps, [r.steps for r in records]


def test_only_learning_behaviours_can_be_trained(tmp_path: Path) -> None:
    text = (NAVIGATOR / "goal_seeking.yaml").read_text().replace("kind: ruleset", f"""\
kind: ruleset
training:
  behaviours:
    goal_seeking:
      world: {ROOT / "worlds" / "paper_goal_seeking.yaml"}
      protocol: {{kind: episodic, collisions: stop, goal: G, starts: [s1], trials_per_start: 1,
                 order: by_start, max_steps: 10}}
    goal_seking:
      world: x.yaml
      protocol: {{kind: episodic, collisions: stop, goal: G, starts: [s1], trials_per_start: 1,
                 order: by_start, max_steps: 10}}""")
    ruleset = tmp_path / "goal.yaml"
    ruleset.write_text(text)
    document = load_document(ruleset)
    with pytest.raises(ConfigError) as caught:
        build_training(document, load(ruleset))
    assert [(d.code, d.message) for d in caught.value.diagnostics] == [
        ("E520", "behaviour 'goal_seeking' does not learn (it is not in learning.behaviours): "
                 "only learning behaviours can be trained; there are no learning behaviours"),
        ("E520", "no behaviour 'goal_seking' in the ruleset: only learning behaviours can be "
                 "trained; there are no learning behaviours")]


LIST = "[../../worlds/paper_training.yaml, ../../worlds/families/avoidance_training.yaml]"


def _navigator_training(tmp_path: Path, avoidance: str) -> tuple[Path, int]:
    """The shipped navigator with its avoidance training replaced by the YAML ``avoidance``
    (in a copy of rulesets/ and worlds/, so that its relative paths hold), and the number of
    the line marked ``# <-`` in it."""
    for folder in ("rulesets", "worlds"):
        shutil.copytree(ROOT / folder, tmp_path / folder)
    ruleset = tmp_path / "rulesets" / "navigator" / "navigator.yaml"
    text = ruleset.read_text()
    ruleset.write_text(text[:text.index("\ntraining:\n")]
                       + f"\ntraining:\n  behaviours:\n    avoidance:\n      {avoidance}\n")
    marked = next(n for n, row in enumerate(ruleset.read_text().splitlines(), 1)
                  if row.endswith("# <-"))
    return ruleset, marked


@pytest.mark.parametrize(("avoidance", "expected"), [
    (f"world: {LIST}  # <-\n      protocol:\n        steps: 100",
     "over a list of worlds the protocol says when an agent moves to another: add "
     "'new_world: {steps: N}' to it"),
    ("world: ../../worlds/paper_training.yaml\n      protocol:\n"
     "        new_world: {steps: 100}  # <-",
     "'new_world' moves agents between the worlds of a list, but 'world' is one file"),
    (f"world: {LIST}\n      protocol:\n        new_world: {{steps: 100}}\n"
     "        first_start: {start: s1}  # <-",
     "over a list of worlds the first start is 'random' (a start pose's name belongs to "
     "one world)"),
])
def test_a_list_of_training_worlds_is_checked_where_it_is_written(
        tmp_path: Path, avoidance: str, expected: str) -> None:
    """E523 at the line marked ``# <-``."""
    ruleset, marked = _navigator_training(tmp_path, avoidance)
    with pytest.raises(ConfigError) as caught:
        build_training(load_document(ruleset), load(ruleset))
    [problem] = caught.value.diagnostics
    assert (problem.code, problem.message, problem.location.line) == ("E523", expected, marked)


def test_every_world_of_a_list_is_a_world_of_the_same_robot(tmp_path: Path) -> None:
    """E524 at the list's entry: a file of another kind, a world of another robot, a list
    that gives one world (nowhere to move to)."""
    ruleset = NAVIGATOR / "navigator.yaml"
    document = load_document(ruleset)
    declared = _training("avoidance", ruleset)
    big = tmp_path / "worlds" / "big_robot.yaml"
    shutil.copytree(ROOT / "worlds" / "robots", tmp_path / "worlds" / "robots")
    big.write_text((ROOT / "worlds" / "paper_training.yaml").read_text())
    (tmp_path / "worlds" / "robots" / "paper_robot.yaml").write_text(
        (ROOT / "worlds" / "robots" / "paper_robot.yaml").read_text().replace(
            "radius: 0.20 ", "radius: 0.25 "))
    paper = ROOT / "worlds" / "paper_training.yaml"
    cases = [((paper, ROOT / "worlds" / "cartpole.yaml"), 1,
              "cartpole.yaml is a 'cartpole' document: a training world is a 'world' or a "
              "'world_family' file"),
             ((paper, big), 1, "world 'paper_training' declares another robot, sensors or "
              "sensor groups than 'paper_training': the worlds of one training share them"),
             ((paper,), None, "the list gives 1 world: 'new_world' moves an agent to another, "
              "so it needs two or more")]
    for worlds, entry, expected in cases:
        where = ("training", "behaviours", "avoidance", "world")
        with pytest.raises(ConfigError) as caught:
            robot_world(replace(declared, world=worlds), document)
        [problem] = caught.value.diagnostics
        assert (problem.code, problem.message) == ("E524", expected)
        spot = document.locate(where if entry is None else (*where, entry))
        assert (problem.location.line, problem.location.column) == (spot.line, spot.column)


@pytest.mark.parametrize(("avoidance", "expected"), [
    ("world: ../../worlds/no_such_world.yaml  # <-",
     "no file no_such_world.yaml (at {folder}/../../worlds/no_such_world.yaml): expected a "
     "'world' file"),
    ("world: ../../worlds/families/generalisation.yaml  # <-",
     "generalisation.yaml is a 'world_family' document: expected a 'world' file"),
    ("world:\n        - ../../worlds/paper_training.yaml\n        - ruleset.yaml  # <-\n"
     "      protocol:\n        new_world: {steps: 100}",
     "ruleset.yaml is a 'ruleset' document: expected a 'world' file or a 'world_family' file"),
])
def test_validate_checks_that_a_training_world_is_a_world(
        tmp_path: Path, avoidance: str, expected: str) -> None:
    """E525 from validate, at the line marked ``# <-``: train would refuse these worlds."""
    ruleset, marked = _navigator_training(tmp_path, avoidance)
    [problem] = [d for d in validate(ruleset) if d.severity == "error"]
    assert (problem.code, problem.message, problem.location.line) == (
        "E525", expected.format(folder=ruleset.parent), marked)


def test_an_episodic_protocol_trains_in_one_world(tmp_path: Path) -> None:
    ruleset = NAVIGATOR / "ruleset.yaml"
    declared = _training("goal_seeking", ruleset)
    assert isinstance(declared.world, Path)
    copy = tmp_path / "worlds"
    shutil.copytree(ROOT / "worlds", copy)
    (tmp_path / "rulesets").mkdir()
    shutil.copytree(NAVIGATOR, tmp_path / "rulesets" / "navigator")
    learning = tmp_path / "rulesets" / "navigator" / "learning.yaml"
    text = learning.read_text()
    one = "world: ../../worlds/paper_goal_seeking.yaml"
    assert text.count(one) == 1
    learning.write_text(text.replace(one, f"world: [{one[7:]}, {one[7:]}]"))
    copied = tmp_path / "rulesets" / "navigator" / "ruleset.yaml"
    with pytest.raises(ConfigError) as caught:
        build_training(load_document(copied), load(copied))
    [problem] = caught.value.diagnostics
    assert problem.code == "E523" and problem.message.startswith(
        "a list of worlds needs a continuing protocol"), problem.message
    assert problem.location.file.endswith("learning.yaml")


def test_the_shipped_goal_seeking_reaches_the_goal_in_every_trial(tmp_path: Path) -> None:
    # navigator.yaml's point 2: seeded, all 8 x 10 trials reach the goal; seed 1 is the one on
    # which the unseeded goal seeking (variant_fine_steering.yaml) left 50 trials at the cap.
    result = train(NAVIGATOR / "navigator.yaml", tmp_path, 1, behaviour="goal_seeking")
    (trained,) = result.trained
    assert [r.cause for r in trained.records] == ["goal"] * 80
    assert not any(r.failed for r in trained.records)
