"""The actor-critic equations (paper eqs. 14, 21-26) against hand computations on 2 rules.

One agent, one action, two rules with strengths μ = (0.25, 0.75) unless a test says otherwise.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzyengine.learning.learner import act, critique, learned_centres
from fuzzyengine.learning.state import LearnerState, reset_trials
from fuzzyengine.learning.tables import LearningTables
from fuzzyengine.learning.updates import (
    actor_step,
    bipolar_sigmoid,
    critic_step,
    eligibility_step,
    predictions,
    rule_centres,
    rule_traces,
    snap_to_zero,
    td_errors,
    terminal_predictions,
    threshold_signal,
)

MU = np.array([[0.25, 0.75]])
NO = np.array([False])


def one(values: list[float]) -> np.ndarray:
    """A (1, 1, R) weight array of one agent and one action."""
    return np.array([[values]])


def test_rule_traces_eq14() -> None:
    # λ = 0.5: 0.5 * (0.5, 0) + 0.5 * (0.25, 0.75)
    assert rule_traces(np.array([[0.5, 0.0]]), MU, 0.5).tolist() == [[0.375, 0.375]]


def test_linear_prediction_is_the_weighted_sum() -> None:
    # 0.2 * 0.25 - 0.4 * 0.75 = 0.05 - 0.3
    assert predictions(one([0.2, -0.4]), MU, "linear", 1.5) == pytest.approx(np.array([[-0.25]]))


def test_bipolar_sigmoid_prediction_eq22() -> None:
    # G(x) = 2 / (1 + exp(-ξx)) - 1 = tanh(ξx / 2)
    p = predictions(one([0.2, -0.4]), MU, "bipolar_sigmoid", 1.5)
    assert p == pytest.approx(np.array([[math.tanh(1.5 * -0.25 / 2)]]), abs=1e-15)
    assert bipolar_sigmoid(np.array([0.0]), 1.5).tolist() == [0.0]


def test_td_error_eq21() -> None:
    # r = 0, γ = 0.95, p(t) = -0.25, p(t-1) = 0.1: 0.95 * -0.25 - 0.1
    td = td_errors(np.array([[0.0]]), np.array([[-0.25]]), np.array([[0.1]]), 0.95, NO)
    assert td == pytest.approx(np.array([[-0.3375]]))


def test_td_error_is_zero_on_a_trials_first_step() -> None:
    td = td_errors(np.array([[-1.0]]), np.array([[-0.25]]), np.array([[0.1]]), 0.95,
                   np.array([True]))
    assert td.tolist() == [[0.0]]


def test_terminal_td_error_does_not_bootstrap() -> None:
    # At a failure: r̂ = r + γ·0 - p(t-1) = -1 - 0.1, not -1 + 0.95 * (-0.25) - 0.1 = -1.3375.
    failed = np.array([True])
    p = terminal_predictions(np.array([[-0.25]]), failed)
    td = td_errors(np.array([[-1.0]]), p, np.array([[0.1]]), 0.95, NO)
    assert td == pytest.approx(np.array([[-1.1]]))


def test_critic_eq23() -> None:
    # β = 0.8, r̂ = -0.3375, μ̄ = (0.5, 0): v1 += 0.8 * -0.3375 * 0.5
    v = critic_step(one([0.2, -0.4]), np.array([[-0.3375]]), np.array([[0.5, 0.0]]), 0.8)
    assert v == pytest.approx(one([0.065, -0.4]))


def test_actor_eq24_and_its_mask() -> None:
    # α = 0.8, r̂ = -0.3375, e = (0.2, -0.1): ω = (0, 0.5) + 0.8 * -0.3375 * e
    everything = np.array([[True, True]])
    w = actor_step(one([0.0, 0.5]), np.array([[-0.3375]]), one([0.2, -0.1]), 0.8, everything)
    assert w == pytest.approx(one([-0.054, 0.527]))
    frozen_first = np.array([[False, True]])
    w = actor_step(one([0.0, 0.5]), np.array([[-0.3375]]), one([0.2, -0.1]), 0.8, frozen_first)
    assert w == pytest.approx(one([0.0, 0.527]))


def test_eligibility_eq25() -> None:
    # ρ = 0.85, u = 0.3: 0.85 * (0.2, -0.1) + 0.15 * 0.3 * (0.25, 0.75)
    e = eligibility_step(one([0.2, -0.1]), np.array([[0.3]]), MU, 0.85)
    assert e == pytest.approx(one([0.18125, -0.05125]))


def test_centres_eq26() -> None:
    # F = 0.15, K = 0.1, g = 0.2, ω = (-0.054, 0.527): max|ω| = 0.527;
    # f1 = -0.054 * 0.15 / (0.0527 + 0.054) + 0.2; f2 = 0.15 / 1.1 + 0.2 (the largest sits at
    # g + F / (K + 1)).
    f = rule_centres(one([-0.054, 0.527]), np.array([0.15]), np.array([0.1]),
                     np.array([[0.2, 0.2]]))
    assert f == pytest.approx(one([0.2 - 0.0081 / 0.1067, 0.2 + 0.15 / 1.1]))


def test_centres_eq26_zero_over_zero_gives_the_offsets() -> None:
    f = rule_centres(one([0.0, 0.0]), np.array([0.15]), np.array([0.1]),
                     np.array([[0.2, 0.35]]))
    assert f.tolist() == one([0.2, 0.35]).tolist()


def test_snap_to_zero_and_threshold_unit() -> None:
    assert snap_to_zero(np.array([1e-17, -3e-12, 0.5]), 1e-9).tolist() == [0.0, 0.0, 0.5]
    assert threshold_signal(np.array([0.0, -0.1, 0.1]), np.array([0.0, 0.05, -0.2])).tolist() \
        == [1.0, -1.0, -1.0]


def tables(mapping: str = "centres", previous: str = "as_predicted",
           learnable: tuple[bool, bool] = (True, True)) -> LearningTables:
    """Learning tables of the 2-rule system with one action at output 0."""
    return LearningTables(
        behaviour="b", mapping=mapping, prediction="linear", failure_prediction="zero",
        previous_prediction=previous, alpha=0.8, beta=0.8, gamma=0.95, rho=0.85, lam=0.5,
        xi=1.5, zero_tolerance=1e-9, critic_init=(0.0, 0.0), action_names=("v",),
        action_outputs=np.array([0]), scale=np.array([0.15]), sharpness=np.array([0.1]),
        action_offset=np.array([0.2]), noise_sigma=np.array([0.5]),
        offset=np.array([[0.2, 0.2]]), learnable=np.array([learnable]),
        base_centres=np.array([[0.2], [0.2]]))


def state(agents: int = 1) -> LearnerState:
    return LearnerState(critic=np.tile(one([0.2, -0.4]), (agents, 1, 1)),
                        actor=np.tile(one([0.0, 0.5]), (agents, 1, 1)),
                        eligibility=np.tile(one([0.2, -0.1]), (agents, 1, 1)),
                        trace=np.tile([[0.5, 0.0]], (agents, 1)),
                        previous=np.full((agents, 1), 0.1), first=np.zeros(agents, bool))


def test_critique_composes_eqs_22_21_23_24() -> None:
    after, td = critique(tables(), state(), MU, np.array([[0.0]]), NO)
    assert td == pytest.approx(np.array([[-0.3375]]))
    assert after.critic == pytest.approx(one([0.065, -0.4]))
    assert after.actor == pytest.approx(one([-0.054, 0.527]))
    assert after.previous == pytest.approx(np.array([[-0.25]]))  # p(t) as predicted, for t + 1


def test_critique_recomputed_previous_uses_the_updated_critic() -> None:
    after, _ = critique(tables(previous="recomputed"), state(), MU, np.array([[0.0]]), NO)
    assert after.previous == pytest.approx(np.array([[0.065 * 0.25 - 0.4 * 0.75]]))


def test_threshold_act_is_barto_ase() -> None:
    # Σ ω μ = 0.5 * 0.75 > 0, noise 0.5 * -0.2: y = +1, u = g + F; eligibility on y, not u.
    action, after = act(tables("threshold"), None, state(), MU, np.array([[-0.2]]))
    assert action == pytest.approx(np.array([[0.35]]))
    assert after.eligibility == pytest.approx(one([0.17 + 0.15 * 0.25, -0.085 + 0.15 * 0.75]))
    assert after.trace == pytest.approx(np.array([[0.375, 0.375]]))
    # A large negative noise flips the sign.
    action, _ = act(tables("threshold"), None, state(), MU, np.array([[-1.0]]))
    assert action == pytest.approx(np.array([[0.05]]))


def test_threshold_export_centres_are_the_votes() -> None:
    centres = learned_centres(tables("threshold"), one([-0.3, 0.0]))
    assert centres == pytest.approx(np.array([[[0.05], [0.35]]]))  # sign(0) = +1, as Barto's f


def test_reset_keeps_weights_and_clears_traces() -> None:
    after = reset_trials(state(2), np.array([False, True]))
    assert after.actor.tolist() == state(2).actor.tolist()
    assert after.critic.tolist() == state(2).critic.tolist()
    assert after.eligibility[1].tolist() == [[0.0, 0.0]] and after.trace[1].tolist() == [0, 0]
    assert after.previous[1].tolist() == [0.0] and after.first.tolist() == [False, True]
    assert after.eligibility[0].tolist() == state(2).eligibility[0].tolist()


def test_batched_equals_single_agents() -> None:
    rng = np.random.default_rng(7)
    many = LearnerState(critic=rng.normal(size=(3, 1, 2)), actor=rng.normal(size=(3, 1, 2)),
                        eligibility=rng.normal(size=(3, 1, 2)), trace=rng.random((3, 2)),
                        previous=rng.normal(size=(3, 1)), first=np.array([False, True, False]))
    mu, r = rng.random((3, 2)), rng.normal(size=(3, 1))
    failed, noise = np.array([True, False, False]), rng.normal(size=(3, 1))
    batch, td = critique(tables("threshold"), many, mu, r, failed)
    batch_u, batch = act(tables("threshold"), None, batch, mu, noise)
    for k in range(3):
        rows = np.array([k])
        single, single_td = critique(tables("threshold"), many.take(rows), mu[rows], r[rows],
                                     failed[rows])
        single_u, single = act(tables("threshold"), None, single, mu[rows], noise[rows])
        assert single_td.tolist() == td[rows].tolist()
        assert single_u.tolist() == batch_u[rows].tolist()
        for name, value in single.arrays().items():
            assert value.tolist() == getattr(batch, name)[rows].tolist(), name
