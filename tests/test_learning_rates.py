"""Extreme learning rates: refused at validation when surely wrong (E511, E512), stopped at the
step where training diverges (E513) with the last good checkpoint intact, never trained on NaN."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.cli import main
from fuzzyengine.config.validation import validate
from fuzzyengine.errors import ConfigError
from fuzzyengine.learning.checkpoint import load_checkpoint
from fuzzyengine.learning.plant import TrainingWorld
from fuzzyengine.training.train import train
from fuzzyengine.training.worlds import load_training_world

ROOT = Path(__file__).resolve().parent.parent
RULESET = ROOT / "rulesets" / "cartpole" / "cartpole.yaml"
WORLD = ROOT / "worlds" / "cartpole.yaml"


@pytest.fixture(scope="module")
def world() -> TrainingWorld:
    """The cart-pole with trials cut at 300 steps."""
    return replace(load_training_world(WORLD), max_steps=300, stop_at_max_steps=False)


def variant(tmp_path: Path, *changes: tuple[str, str]) -> Path:
    """The cart-pole ruleset with each (old, new) text replaced once, beside the original's
    folder layout (so relative paths keep working)."""
    text = RULESET.read_text(encoding="utf-8")
    for old, new in changes:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path = tmp_path / "cartpole.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def errors(path: Path) -> list[str]:
    """``FILE:LINE:COL code message`` of every error, the file name shortened."""
    return [f"{d.location.line}:{d.location.column} {d.code} {d.message}"
            for d in validate(path) if d.severity == "error"]


@pytest.mark.parametrize(("change", "expected"), [
    (("alpha: 1000 ", "alpha: .nan "), ("75:16 E511 'learning.behaviours.balance.parameters.alpha' "
                                       "must be a finite number; found .nan")),
    (("beta: 0.5 ", "beta: .inf "), ("76:15 E511 'learning.behaviours.balance.parameters.beta' "
                                    "must be a finite number; found .inf")),
    (("gamma: 0.95 ", "gamma: .nan "), ("77:16 E511 'learning.behaviours.balance.parameters."
                                       "gamma' must be a finite number; found .nan")),
    (("low: 0.0,", "low: -.inf,"), ("81:23 E511 'learning.behaviours.balance.initial.critic.low' "
                                   "must be a finite number; found -.inf")),
    (("sigma: 0.01", "sigma: .nan"), ("90:49 E511 'learning.behaviours.balance.outputs.force."
                                     "exploration.sigma' must be a finite number; found .nan")),
    (("alpha: 1000 ", "alpha: 1e200 "), ("75:16 E512 'learning.behaviours.balance.parameters."
                                        "alpha' must lie within +-1e+150 (a larger one "
                                        "overflows the learned weights); found 1e+200")),
    (("F: 10.0", "F: 1e300"), ("88:14 E512 'learning.behaviours.balance.outputs.force.F' must lie "
                              "within +-1e+150 (a larger one overflows the learned weights); "
                              "found 1e+300")),
])
def test_surely_wrong_numbers_are_refused_where_they_are(
        tmp_path: Path, change: tuple[str, str], expected: str) -> None:
    assert errors(variant(tmp_path, change)) == [expected]


def test_negative_rates_are_refused_by_the_schema(tmp_path: Path) -> None:
    (found,) = errors(variant(tmp_path, ("beta: 0.5 ", "beta: -0.5 ")))
    assert found.startswith("76:15 E012 'learning.behaviours.balance.parameters.beta' must be a "
                            "number >= 0; found number -0.5")


def test_large_but_finite_rates_are_allowed(tmp_path: Path) -> None:
    assert errors(variant(tmp_path, ("alpha: 1000 ", "alpha: 1e150 "))) == []


def test_divergence_stops_at_the_step_naming_rate_and_behaviour(tmp_path: Path,
                                                                 world: TrainingWorld) -> None:
    path = variant(tmp_path, ("beta: 0.5 ", "beta: 1e10 "))
    with pytest.raises(ConfigError) as raised:
        train(path, tmp_path / "out", 0, world=world, trials=50)
    (diagnostic,) = raised.value.diagnostics
    assert diagnostic.code == "E513"
    assert (diagnostic.location.line, diagnostic.location.column) == (76, 9)  # the 'beta' key
    assert diagnostic.message.startswith(
        "training of behaviour 'balance' diverged at step 73 of agent 0 of seed 0 (trial 4): its "
        "critic weight v (eq. 23) became nan with beta = 1e+10, gamma = 0.95; lower 'beta' or "
        "'gamma'")


def test_divergence_in_a_batch_of_seeds_names_the_seed(tmp_path: Path, world: TrainingWorld
                                                      ) -> None:
    """With --seeds, agent numbers repeat across seeds: the message says whose agent it was."""
    path = variant(tmp_path, ("beta: 0.5 ", "beta: 1e10 "))
    with pytest.raises(ConfigError, match=r"diverged at step \d+ of agent 0 of seed (3|8) "):
        train(path, tmp_path / "out", seeds=[3, 8], world=world, trials=50)


def test_divergence_keeps_the_last_good_checkpoint(tmp_path: Path, world: TrainingWorld) -> None:
    path = variant(tmp_path, ("beta: 0.5 ", "beta: 1e10 "))
    out = tmp_path / "out"
    with pytest.raises(ConfigError, match="diverged at step 73 "):
        train(path, out, 0, world=world, trials=50, checkpoint_every=20)
    arrays, metadata = load_checkpoint(out / "checkpoint-balance.npz")
    # saved after 60 batched steps (the 2 that ended a trial do not count): the last before 73
    assert metadata["total_steps"] == [58]
    assert all(np.isfinite(a).all() for a in arrays.values() if a.dtype.kind == "f")
    with pytest.raises(ConfigError, match="diverged at step 73 "):   # resuming: the same stop
        train(path, out, 0, world=world, trials=50, checkpoint_every=20)


def test_a_reinforcement_that_gives_nan_is_named(tmp_path: Path, world: TrainingWorld) -> None:
    path = variant(tmp_path, ('reinforcement: "-1 when', 'reinforcement: "sqrt(x) + -1 when'))
    with pytest.raises(ConfigError) as raised:
        train(path, tmp_path / "out", 0, world=world, trials=5)
    (diagnostic,) = raised.value.diagnostics
    assert diagnostic.code == "E513" and diagnostic.location.line == 87  # the 'force' action
    assert "its reinforcement r(t) became nan; the reinforcement of 'force' must be a finite " \
           "number at every state" in diagnostic.message


def test_the_command_line_reports_divergence_without_a_traceback(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = variant(tmp_path, ("beta: 0.5 ", "beta: 1e10 "))
    code = main(["train", str(path), "--world", str(WORLD), "--trials", "50", "--out",
                 str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 1
    assert f"{path}:76:9: error[E513]: training of behaviour 'balance' diverged" in err
    assert "Traceback" not in err and "RuntimeWarning" not in err
