"""The declared exploration schedule: σ at learning step k follows it, batches and resumed runs
are unchanged by it, σ = 0 stays no noise at all, and bad schedules are located errors.

Runs on the toy of :mod:`test_learning_train` (a drifting point that learns to push back).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest
from test_learning_spec import diagnostics
from test_learning_train import WORLD, ruleset

from fuzzyengine.config.resources import load_schema
from fuzzyengine.errors import CheckpointError
from fuzzyengine.learning import loop
from fuzzyengine.learning.checkpoint import load_checkpoint
from fuzzyengine.learning.learner import exploration_scale, learned_centres
from fuzzyengine.learning.loop import prepare, run
from fuzzyengine.learning.session import Session
from fuzzyengine.learning.spec import ExplorationSchedule
from fuzzyengine.learning.streams import NOISE, generator
from fuzzyengine.training.train import train

CONSTANT = "exploration: {noise: gaussian, sigma: 0.1}"


def scheduled(kind: str = "linear", final: float = 0.02, over_steps: int = 120,
              sigma: float = 0.1) -> tuple[str, str]:
    """The toy's exploration replaced by a scheduled one (a change for :func:`ruleset`)."""
    return CONSTANT, (f"exploration: {{noise: gaussian, sigma: {sigma}, schedule: "
                      f"{{kind: {kind}, final: {final}, over_steps: {over_steps}}}}}")


def test_the_scale_follows_each_curve(tmp_path: Path) -> None:
    steps = np.array([0, 25, 50, 100, 1000])
    (linear,) = prepare(ruleset(tmp_path, scheduled("linear", 0.02, 100)), WORLD, 0
                        ).spec.actions
    assert linear.schedule == ExplorationSchedule("linear", 0.02, 100)
    sigma = 0.1 * exploration_scale([linear], steps)[:, 0]
    assert sigma == pytest.approx([0.1, 0.08, 0.06, 0.02, 0.02], abs=1e-15)
    (exponential,) = prepare(ruleset(tmp_path, scheduled("exponential", 0.025, 100)), WORLD, 0
                             ).spec.actions
    sigma = 0.1 * exploration_scale([exponential], steps)[:, 0]
    assert sigma == pytest.approx([0.1, 0.1 * 0.25 ** 0.25, 0.05, 0.025, 0.025], abs=1e-15)
    (constant,) = prepare(ruleset(tmp_path), WORLD, 0).spec.actions
    assert constant.schedule is None and (exploration_scale([constant], steps) == 1.0).all()


def test_the_loop_draws_the_scheduled_noise(tmp_path: Path, monkeypatch: Any) -> None:
    # Each step's noise is the agent's next standard normal times σ(k)/σ(0), k being its
    # learning steps so far (the step counter, which a failure's discarded step does not count).
    used: list[tuple[int, float]] = []
    scale, act = loop.exploration_scale, loop.act

    def spy_scale(actions: Any, steps: np.ndarray) -> np.ndarray:
        used.append((int(steps[0]), 0.0))
        return scale(actions, steps)

    def spy_act(*args: Any) -> Any:
        used[-1] = (used[-1][0], float(args[4][0, 0]))
        return act(*args)

    monkeypatch.setattr(loop, "exploration_scale", spy_scale)
    monkeypatch.setattr(loop, "act", spy_act)
    context = prepare(ruleset(tmp_path, scheduled("linear", 0.0, 60)), WORLD, 7)
    records = run(context, Session.start(context, [0]), trials=8)
    normals = generator(7, 0, NOISE).standard_normal(len(used))
    steps = np.array([k for k, _ in used])
    expected = normals * np.maximum(1.0 - steps / 60, 0.0)
    assert np.array([noise for _, noise in used]) == pytest.approx(expected, abs=1e-15)
    assert steps[-1] > 60 and any(r.failed for r in records)   # past the schedule's end
    assert (np.diff(steps) >= 0).all() and (np.diff(steps) == 0).any()  # failures not counted


def test_a_batch_reproduces_single_runs(tmp_path: Path) -> None:
    context = prepare(ruleset(tmp_path, scheduled("exponential", 0.01, 80)), WORLD, 4)
    batch = Session.start(context, [0, 1, 2])
    batch_records = run(context, batch, trials=6)
    for row, agent in enumerate([0, 1, 2]):
        single = Session.start(context, [agent])
        assert run(context, single, trials=6) == [r for r in batch_records if r.agent == agent]
        for name, value in single.arrays().items():
            assert value.tobytes() == batch.arrays()[name][row:row + 1].tobytes(), name


def test_a_resumed_run_equals_an_uninterrupted_one(tmp_path: Path) -> None:
    path = ruleset(tmp_path, scheduled("linear", 0.0, 150))
    train(path, tmp_path / "a", 5, world=WORLD, trials=3, agents=2)
    train(path, tmp_path / "a", 5, world=WORLD, trials=9, agents=2)
    uninterrupted = train(path, tmp_path / "b", 5, world=WORLD, trials=9, agents=2)
    a, meta_a = load_checkpoint(tmp_path / "a" / "checkpoint-steer.npz")
    b, meta_b = load_checkpoint(tmp_path / "b" / "checkpoint-steer.npz")
    assert a.keys() == b.keys() and all(a[k].tobytes() == b[k].tobytes() for k in a)
    assert meta_a == meta_b
    constant = train(ruleset(tmp_path), tmp_path / "c", 5, world=WORLD, trials=9, agents=2)
    assert (constant.trained[0].session.learner.actor.tobytes()
            != uninterrupted.trained[0].session.learner.actor.tobytes())


def test_resuming_under_a_changed_schedule_is_refused(tmp_path: Path) -> None:
    train(ruleset(tmp_path, scheduled("linear", 0.0, 150)), tmp_path / "run", 5, world=WORLD, trials=3)
    changed = ruleset(tmp_path, scheduled("linear", 0.05, 150))
    with pytest.raises(CheckpointError, match="tables_sha256"):
        train(changed, tmp_path / "run", 5, world=WORLD, trials=9)


def test_a_schedule_on_sigma_zero_keeps_the_weights_exactly_zero(tmp_path: Path) -> None:
    # The no-exploration ablation merges sigma: 0 over a scheduled action: still no noise, so
    # with g = 0 and symmetric sets (zero tolerance on) nothing is ever learned.
    path = ruleset(tmp_path, scheduled("exponential", 0.05, 50, sigma=0))
    context = prepare(path, WORLD, 0)
    session = Session.start(context, range(2))
    run(context, session, trials=5)
    assert not session.learner.actor.any() and not session.learner.eligibility.any()
    assert not learned_centres(context.learning, session.learner.actor)[:, :, 0].any()


def test_an_exponential_schedule_to_zero_is_a_located_error(tmp_path: Path) -> None:
    text = ruleset(tmp_path, scheduled("exponential", 0.0, 50)).read_text()
    (problem,) = diagnostics(tmp_path, text)
    line = next(n for n, t in enumerate(text.splitlines(), 1) if "schedule" in t)
    assert problem.startswith(f"{line}:") and "error[E514]" in problem
    assert "never reaches 0" in problem and "found final 0.0" in problem
    assert diagnostics(tmp_path, ruleset(tmp_path, scheduled("linear", 0.0, 50)).read_text()
                       ) == []


@pytest.mark.parametrize(("schedule", "message"), [
    ({"kind": "cosine", "final": 0.1, "over_steps": 10}, "'cosine' is not one of"),
    ({"kind": "linear", "final": -0.1, "over_steps": 10}, "-0.1 is less than the minimum"),
    ({"kind": "linear", "final": 0.1, "over_steps": 0}, "0 is less than the minimum of 1"),
    ({"kind": "linear", "final": 0.1, "over_steps": 2.5}, "2.5 is not of type 'integer'"),
    ({"kind": "linear", "over_steps": 10}, "'final' is a required property"),
])
def test_the_schema_refuses_bad_schedules(schedule: dict[str, Any], message: str) -> None:
    node = load_schema("learning")["$defs"]["schedule"]
    errors = [e.message for e in jsonschema.Draft202012Validator(node).iter_errors(schedule)]
    assert len(errors) == 1 and message in errors[0]


def test_a_non_finite_final_is_refused(tmp_path: Path) -> None:
    text = ruleset(tmp_path, scheduled("linear", 0.02, 50)).read_text()
    problems = diagnostics(tmp_path, text.replace("final: 0.02", "final: .nan"))
    assert any("error[E511]" in p and "schedule.final' must be a finite number" in p
               for p in problems)

