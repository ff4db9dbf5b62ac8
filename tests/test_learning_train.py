"""The training loop on a toy task whose answer is known, and the exported learned ruleset.

The toy: a point x on a line that drifts away from 0 (x' = 1.05 x + 0.2 v) and fails past
|x| = 1; three fuzzy rules (x negative, zero, positive) learn their output centres (eq. 26).
The right answer is to push back: the 'neg' rule's centre > 0 > the 'pos' rule's.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.config.source import load_document
from fuzzyengine.config.validation import load
from fuzzyengine.errors import ConfigError
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.inference.evaluation import defuzzify
from fuzzyengine.learning.learner import learned_centres, strengths
from fuzzyengine.learning.loop import prepare, run
from fuzzyengine.learning.plant import PlantState, TrainingWorld
from fuzzyengine.learning.session import Session, TrialRecord
from fuzzyengine.training.train import train
from fuzzyengine.training.worlds import load_training_world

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
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: error}
    rules:
      - "grid x then v is ?"
learning:
  behaviours:
    steer:
      actor: {mapping: centres, zero_weights: offset}
      critic: {prediction: bipolar_sigmoid, xi: 1.5}
      parameters: {alpha: 0.8, beta: 0.8, gamma: 0.95, rho: 0.85, lambda: 0.5}
      initial: {critic: {low: -0.01, high: 0.01}}
      td: {failure_prediction: zero, previous_prediction: as_predicted}
      zero_tolerance: 1.0e-9
      outputs:
        v:
          F: 1.0
          K: 0.1
          g: 0.0
          exploration: {noise: gaussian, sigma: 0.1}
          reinforcement: "-1 when abs(x) > x_max else 0"
      failures:
        fell: "abs(x) > x_max"
"""


@dataclass(frozen=True)
class Drift:
    """x' = 1.05 x + 0.2 v; each trial starts at ±U(0.05, 0.3) drawn from the agent's stream."""

    signals = ("x",)
    actions = ("v",)

    def start(self, agents: int, rngs: list[np.random.Generator]) -> PlantState:
        return self.reset({"x": np.zeros(agents)}, np.ones(agents, dtype=bool), rngs)

    def reset(self, state: PlantState, ended: np.ndarray, rngs: list[np.random.Generator]
              ) -> PlantState:
        x = state["x"].copy()
        for k in np.flatnonzero(ended):
            x[k] = rngs[k].choice([-1.0, 1.0]) * rngs[k].uniform(0.05, 0.3)
        return {"x": x}

    def observe(self, state: PlantState) -> PlantState:
        return state

    def step(self, state: PlantState, actions: Mapping[str, np.ndarray]) -> PlantState:
        return {"x": 1.05 * state["x"] + 0.2 * actions["v"]}

    def failed(self, state: PlantState) -> np.ndarray:
        return np.zeros(len(state["x"]), dtype=bool)  # the ruleset's 'fell' decides


WORLD = TrainingWorld("drift", Drift(), max_steps=100, stop_at_max_steps=False)


def ruleset(tmp_path: Path, *changes: tuple[str, str]) -> Path:
    text = POINT
    for old, new in changes:
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "point.yaml"
    path.write_text(text)
    return path


def test_learning_happens(tmp_path: Path) -> None:
    failures = np.zeros(12)
    for seed in (0, 1, 2):
        context = prepare(ruleset(tmp_path), WORLD, seed)
        session = Session.start(context, range(3))
        records = run(context, session, trials=12)
        for r in records:
            failures[r.trial - 1] += r.failed
        centres = learned_centres(context.learning, session.learner.actor)[:, :, 0]
        assert (centres[:, 0] > 0.5).all() and (centres[:, 2] < -0.5).all()  # push back
    assert failures[:2].sum() >= 12  # of 9 runs: most fail in their first two trials,
    assert failures[8:].sum() == 0   # none in their last four


def test_without_learning_nothing_improves(tmp_path: Path) -> None:
    path = ruleset(tmp_path, ("alpha: 0.8", "alpha: 0.0"))
    context = prepare(path, WORLD, 0)
    session = Session.start(context, range(3))
    records = run(context, session, trials=12)
    assert sum(r.failed for r in records if r.trial > 8) >= 10  # of 12


def test_alpha_does_not_matter_to_eq26(tmp_path: Path) -> None:
    # ω starts at 0 and eq. 26 is scale-invariant in ω, so any α > 0 learns the same centres.
    results = []
    for alpha in ("0.8", "0.05"):
        context = prepare(ruleset(tmp_path, ("alpha: 0.8", f"alpha: {alpha}")), WORLD, 3)
        session = Session.start(context, range(2))
        results.append((run(context, session, trials=4),
                        learned_centres(context.learning, session.learner.actor)))
    assert results[0][0] == results[1][0]
    assert results[0][1] == pytest.approx(results[1][1], abs=1e-12)


@pytest.mark.parametrize(("tolerance", "learns"), [("1.0e-9", False), ("0.0", True)])
def test_zero_tolerance_guard(tmp_path: Path, tolerance: str, learns: bool) -> None:
    # No exploration and symmetric sets at g = 0: the centroid is ~1e-17, not 0.  With the
    # guard, u = 0 exactly, so every eligibility and every actor weight stays exactly 0;
    # without it, that round-off is learned into full-size centres (eq. 26 is scale-free).
    path = ruleset(tmp_path, ("exploration: {noise: gaussian, sigma: 0.1}",
                              "exploration: {noise: none}"),
                   ("zero_tolerance: 1.0e-9", f"zero_tolerance: {tolerance}"))
    context = prepare(path, WORLD, 0)
    session = Session.start(context, range(2))
    run(context, session, trials=5)
    actor = session.learner.actor
    if learns:
        assert np.abs(learned_centres(context.learning, actor)).max() > 0.5
    else:
        assert not actor.any() and not session.learner.eligibility.any()


def test_a_batch_reproduces_single_runs(tmp_path: Path) -> None:
    context = prepare(ruleset(tmp_path), WORLD, 4)
    batch = Session.start(context, [0, 1, 2])
    batch_records = run(context, batch, trials=6)
    for row, agent in enumerate([0, 1, 2]):
        single = Session.start(context, [agent])
        records = run(context, single, trials=6)
        assert records == [r for r in batch_records if r.agent == agent]
        for name, value in single.arrays().items():
            assert value.tobytes() == batch.arrays()[name][row:row + 1].tobytes(), name


def test_seed_rules_frozen_or_initial(tmp_path: Path) -> None:
    seeded = ('- "grid x then v is ?"', ('- "grid x then v is ?"\n'
              '      - {text: "if x is zero then v is 0.25", tag: expert}'))
    for policy, moves in (("frozen", False), ("initial", True)):
        path = ruleset(tmp_path, seeded, ("zero_tolerance:", (f"seeds: {{expert: {policy}}}\n"
                                                             "      zero_tolerance:")))
        context = prepare(path, WORLD, 1)
        session = Session.start(context, range(2))
        before = learned_centres(context.learning, session.learner.actor)[:, 1, 0]
        assert before.tolist() == [0.25, 0.25]  # the seed's centre (all ω = 0: 0/0 -> offset)
        run(context, session, trials=8)
        after = learned_centres(context.learning, session.learner.actor)[:, 1, 0]
        assert (after != 0.25).any() == moves, policy


def test_training_writes_its_files(tmp_path: Path) -> None:
    seen: list[TrialRecord] = []
    result = train(ruleset(tmp_path), tmp_path / "out", 0, world=WORLD, trials=3, progress=seen.append)
    assert [r.trial for r in seen] == [1, 2, 3]
    lines = (tmp_path / "out" / "metrics.csv").read_text().splitlines()
    # The one metrics.csv format of every training run; this world schedules no start poses.
    assert lines[0] == "behaviour,agent,trial,start,steps,failed,cause,total_steps"
    assert [line.split(",")[:4] for line in lines[1:]] == [
        ["steer", "0", "1", ""], ["steer", "0", "2", ""], ["steer", "0", "3", ""]]
    assert lines[1].split(",")[6] in ("fell", "")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [  # the lock: atomic.py
        ".fuzzyengine.lock", "checkpoint-steer.npz", "learned.yaml", "metrics.csv",
        "metrics.jsonl"]
    assert result.files == tuple(tmp_path / "out" / name for name in (
        "checkpoint-steer.npz", "learned.yaml", "metrics.csv", "metrics.jsonl"))


def test_the_exported_ruleset_runs_without_learning(tmp_path: Path) -> None:
    result = train(ruleset(tmp_path), tmp_path / "out", 2, world=WORLD, trials=8)
    exported = tmp_path / "out" / "learned.yaml"
    text = exported.read_text()
    assert "learning" not in load_document(exported).data
    rules = load_document(exported).data["behaviours"]["steer"]["rules"].splitlines()
    assert len(rules) == 3 and rules[0].startswith("if x is neg then v is ")
    learned = load(exported)
    context = result.trained[0].context
    centres = learned_centres(context.learning, result.trained[0].session.learner.actor)[0]
    assert [r.consequents[0].centre for r in learned.behaviours[0].rules] == centres[:, 0].tolist()
    x = np.linspace(-1, 1, 41)[:, None]
    expected = defuzzify(context.tables, strengths(context.tables, x), centres)
    assert np.array_equal(compile_ruleset(learned).infer(x), expected)
    assert "Learned by fuzzyengine train" in text.splitlines()[0]


def test_mismatched_ruleset_and_world(tmp_path: Path) -> None:
    root = Path(__file__).resolve().parent.parent
    cartpole_world = root / "worlds" / "cartpole.yaml"
    with pytest.raises(ConfigError) as caught:
        prepare(ruleset(tmp_path), load_training_world(cartpole_world), 0)
    assert [d.message for d in caught.value.errors] == [
        ("world 'barto1983' takes action 'force', which behaviour 'steer' does not output (its "
        "outputs are v)")]
    with pytest.raises(ConfigError) as caught:
        prepare(root / "rulesets" / "cartpole" / "cartpole.yaml", WORLD, 0)
    assert [d.code for d in caught.value.errors] == ["E601", "E601", "E601", "E602"]
    assert caught.value.errors[0].message == (
        "behaviour 'balance' reads input 'x_dot', which world 'drift' does not give (it gives x)")
    with pytest.raises(ConfigError, match=r"E603.*a 'ruleset' document is not a world"):
        load_training_world(ruleset(tmp_path))
    with pytest.raises(ConfigError, match=r"E510.*no behaviour 'walk' learns; choose one of steer"):
        prepare(ruleset(tmp_path), WORLD, 0, behaviour="walk")


def test_a_bootstrapping_failure_is_a_declared_choice(tmp_path: Path) -> None:
    zero = prepare(ruleset(tmp_path), WORLD, 0)
    predicted = prepare(ruleset(tmp_path, ("failure_prediction: zero",
                                           "failure_prediction: predicted")), WORLD, 0)
    assert (zero.learning.failure_prediction, predicted.learning.failure_prediction) == (
        "zero", "predicted")
    runs = []
    for context in (zero, predicted):
        session = Session.start(context, range(1))
        run(context, session, trials=1)
        runs.append(session.learner.critic)
    assert runs[0].tobytes() != runs[1].tobytes()


@dataclass(frozen=True)
class DriftWithW(Drift):
    """Drift that also takes an action 'w' the behaviour outputs but does not learn (a
    pass-through action), logging each step's (x, w)."""

    actions = ("v", "w")
    log: list[tuple[float, float]] = field(default_factory=list)

    def step(self, state: PlantState, actions: Mapping[str, np.ndarray]) -> PlantState:
        self.log.extend(zip(state["x"].tolist(), actions["w"].tolist(), strict=True))
        return super().step(state, actions)


W_OUTPUT = """\
      w:
        universe: [-1.0, 1.0]
        rule_sets: {shape: triangle, half_width: 0.2, initial_centre: 0.0}
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: error}
      v:
        universe"""
W_RULES = "\n".join(f'      - "if x is {term} then v is ?, w is {w}"'
                    for term, w in (("neg", 0.5), ("zero", 0.0), ("pos", -0.5)))
PASS_THROUGH = (("      v:\n        universe", W_OUTPUT),
                ('      - "grid x then v is ?"', W_RULES))


def test_an_output_not_learned_passes_through(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                              ) -> None:
    """The plant gets the behaviour's noise-free 'w' under its declared centres, and handing
    act() those outputs gives the same run as letting it infer them again."""
    from fuzzyengine.inference.evaluation import infer_one
    from fuzzyengine.learning import loop

    def run_with(plant: DriftWithW) -> tuple[Session, list[TrialRecord]]:
        context = prepare(ruleset(tmp_path, *PASS_THROUGH), TrainingWorld("drift", plant, 100, False), 4)
        session = Session.start(context, range(2))
        return session, run(context, session, trials=4)

    plant = DriftWithW()
    session, records = run_with(plant)
    context = prepare(ruleset(tmp_path, *PASS_THROUGH), TrainingWorld("drift", plant, 100, False), 4)
    w = context.tables.output_names.index("w")
    assert len(plant.log) > 20 and {round(w_, 6) for _, w_ in plant.log} != {0.0}
    for x, applied in plant.log:
        assert applied == infer_one(context.tables, np.array([x]))[w]
    original = loop.act
    monkeypatch.setattr(loop, "act", lambda *args: original(*args[:6]))  # infer again
    again, records_again = run_with(DriftWithW())
    assert records_again == records
    assert again.learner.actor.tobytes() == session.learner.actor.tobytes()
