"""The cart-pole plant, its world document, the 162-box ruleset, and short learning runs."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.compiler.behaviour import compile_behaviour
from fuzzyengine.config.source import load_document
from fuzzyengine.config.validation import load, validate
from fuzzyengine.errors import ConfigError
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.learning import streams
from fuzzyengine.learning.learner import strengths
from fuzzyengine.learning.loop import prepare, run
from fuzzyengine.learning.plant import TrainingWorld
from fuzzyengine.learning.session import Session
from fuzzyengine.plants.cartpole import CartPole
from fuzzyengine.training.train import train
from fuzzyengine.training.worlds import load_training_world

ROOT = Path(__file__).resolve().parent.parent
RULESET = ROOT / "rulesets" / "cartpole" / "cartpole.yaml"
WORLD = ROOT / "worlds" / "cartpole.yaml"


def barto_step(state: tuple[float, ...], force: float) -> tuple[float, ...]:
    """The 1983 paper's equations written out literally, one state at a time (the oracle)."""
    g, mc, m, half, tau, muc, mup = 9.8, 1.0, 0.1, 0.5, 0.02, 0.0005, 0.000002
    x, x_dot, theta, theta_dot = state
    sgn = float(x_dot > 0) - float(x_dot < 0)
    theta_acc = ((g * math.sin(theta) + math.cos(theta) * (
        (-force - m * half * theta_dot ** 2 * math.sin(theta) + muc * sgn) / (mc + m))
        - mup * theta_dot / (m * half))
        / (half * (4 / 3 - m * math.cos(theta) ** 2 / (mc + m))))
    x_acc = (force + m * half * (theta_dot ** 2 * math.sin(theta) - theta_acc * math.cos(theta))
             - muc * sgn) / (mc + m)
    return (x + tau * x_dot, x_dot + tau * x_acc, theta + tau * theta_dot,
            theta_dot + tau * theta_acc)


def pole_c_box(x: float, x_dot: float, theta: float, theta_dot: float) -> int:
    """Sutton & Anderson's get_box (pole.c), indexed as our grid: x slowest, theta_dot fastest."""
    one, six, fifty = math.radians(1), math.radians(6), math.radians(50)
    index = 0 if x < -0.8 else 1 if x < 0.8 else 2
    index = 3 * index + (0 if x_dot < -0.5 else 1 if x_dot < 0.5 else 2)
    index = 6 * index + sum(theta >= edge for edge in (-six, -one, 0.0, one, six))
    return 3 * index + (0 if theta_dot < -fifty else 1 if theta_dot < fifty else 2)


@pytest.fixture(scope="module")
def world() -> TrainingWorld:
    return load_training_world(WORLD)


def test_world_document_gives_the_1983_constants(world: TrainingWorld) -> None:
    plant = world.plant
    assert isinstance(plant, CartPole)
    assert (plant.gravity, plant.cart_mass, plant.pole_mass, plant.half_length) == (
        9.8, 1.0, 0.1, 0.5)
    assert (plant.time_step, plant.force_limit, plant.x_limit) == (0.02, 10.0, 2.4)
    assert plant.theta_limit == math.radians(12)
    assert (world.max_steps, world.stop_at_max_steps) == (100000, True)


def test_dynamics_match_the_papers_equations(world: TrainingWorld) -> None:
    rng = np.random.default_rng(3)
    states = rng.uniform([-2, -2, -0.2, -2], [2, 2, 0.2, 2], (50, 4))
    forces = rng.choice([-10.0, 10.0], 50)
    names = ("x", "x_dot", "theta", "theta_dot")
    stepped = world.plant.step(dict(zip(names, states.T, strict=True)), {"force": forces})
    for k in range(50):
        expected = barto_step(tuple(states[k]), forces[k])
        got = [stepped[n][k] for n in ("x", "x_dot", "theta", "theta_dot")]
        assert got == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_failure_and_reset(world: TrainingWorld) -> None:
    plant = world.plant
    state = {"x": np.array([2.4, -2.41, 0.0]), "x_dot": np.zeros(3),
             "theta": np.array([0.0, 0.0, -0.21]), "theta_dot": np.ones(3)}
    assert plant.failed(state).tolist() == [False, True, True]
    reset = plant.reset(state, np.array([False, True, True]), [])
    assert reset["x"].tolist() == [2.4, 0.0, 0.0] and reset["theta_dot"].tolist() == [1, 0, 0]


def test_exactly_one_box_fires_and_it_is_pole_c_box() -> None:
    behaviour = load(RULESET).behaviour("balance")
    assert behaviour is not None
    tables = compile_behaviour(behaviour)
    rng = np.random.default_rng(0)
    states = rng.uniform([-2.4, -2, -0.2094, -3], [2.4, 2, 0.2094, 3], (4000, 4))
    edges = [(-0.8, 0.8), (-0.5, 0.5), tuple(math.radians(a) for a in (-6, -1, 0, 1, 6)),
             (-math.radians(50), math.radians(50))]
    for column, values in enumerate(edges):  # put a third of the states on box edges
        on_edge = rng.random(len(states)) < 0.3
        states[on_edge, column] = rng.choice(values, on_edge.sum())
    states[:5] = [[0, 0, 0, 0], [0, 0, -0.0, 0], [2.4, 9, 0.2094, 9], [-2.4, -9, -0.2094, -9],
                  [0.8, 0.5, math.radians(1), math.radians(50)]]
    mu = strengths(tables, states)
    assert set(np.unique(mu)) == {0.0, 1.0}
    assert (mu.sum(axis=1) == 1.0).all()
    assert mu.argmax(axis=1).tolist() == [pole_c_box(*s) for s in states]


def test_ruleset_limits_agree_with_the_world(world: TrainingWorld) -> None:
    constants = dict(load(RULESET).constants)
    assert constants["x_limit"] == world.plant.x_limit
    assert constants["theta_limit"] == world.plant.theta_limit


def test_world_errors_name_the_place(tmp_path: Path) -> None:
    text = WORLD.read_text().replace("time_step: 0.02", "time_step: -1").replace(
        "initial_state: {x: 0.0,", "initial_state: {x: 3.0,")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(ConfigError) as caught:
        load_training_world(bad)
    assert [d.code for d in caught.value.errors] == ["E012"]
    assert "'dynamics.time_step' must be a number > 0; found number -1" in str(caught.value)
    bad.write_text(WORLD.read_text().replace("initial_state: {x: 0.0,", "initial_state: {x: 3.0,"))
    messages = [d.render() for d in validate(bad)]
    assert len(messages) == 1 and "E604" in messages[0] and ":22:20:" in messages[0]
    assert "'initial_state.x' is 3, beyond the failure limit 2.4" in messages[0]


def test_steps_until_failure_rise_over_trials(world: TrainingWorld) -> None:
    short = replace(world, max_steps=1000, stop_at_max_steps=False)
    context = prepare(RULESET, short, seed=0)
    session = Session.start(context, range(5))
    records = run(context, session, trials=30)
    lengths = np.array([[r.steps for r in records if r.agent == a] for a in range(5)])
    assert lengths.shape == (5, 30)
    early, late = np.median(lengths[:, :10]), np.median(lengths[:, 20:])
    assert 10 <= early <= 50  # the published median over the first 10 trials: 17-50
    assert late > 3 * early
    assert all(r.failed == (r.steps < 1000) for r in records)


def pole_c_run(world: TrainingWorld, seed: int, agent: int, trials: int) -> list[int]:
    """Trial lengths of Sutton & Anderson's pole.c learner (scalar, boxes by index), with the
    1983 paper's Gaussian exploration drawn from the agent's noise stream, stepping the plant."""
    alpha, beta, gamma, delta, lam, sigma = 1000, 0.5, 0.95, 0.9, 0.8, 0.01
    stream = streams.generator(seed, agent, streams.NOISE)
    noise = np.concatenate([stream.standard_normal(streams.BLOCK) for _ in range(4)])
    w, v, e, xbar = np.zeros(162), np.zeros(162), np.zeros(162), np.zeros(162)
    plant, state = world.plant, world.plant.start(1, [])
    lengths: list[int] = []
    steps, previous, first, k = 0, 0.0, True, 0
    while len(lengths) < trials:
        box = pole_c_box(*(float(state[n][0]) for n in ("x", "x_dot", "theta", "theta_dot")))
        failed = bool(plant.failed(state)[0])
        p = 0.0 if failed else v[box]
        rhat = 0.0 if first else (-1.0 if failed else 0.0) + gamma * p - previous
        w += alpha * rhat * e
        v += beta * rhat * xbar
        previous, z, k = v[box], noise[k], k + 1
        if failed:
            lengths.append(steps)
            e[:], xbar[:], steps, first = 0.0, 0.0, 0, True
            state = plant.start(1, [])
            continue
        y = 1.0 if w[box] + sigma * z >= 0 else -1.0
        xbar *= lam
        xbar[box] += 1 - lam
        e *= delta
        e[box] += (1 - delta) * y
        state = plant.step(state, {"force": np.array([10.0 * y])})
        steps, first = steps + 1, False
    return lengths


def test_the_engine_reproduces_pole_c(world: TrainingWorld) -> None:
    context = prepare(RULESET, world, seed=9)
    session = Session.start(context, range(2))
    records = run(context, session, trials=12)
    for agent in range(2):
        assert [r.steps for r in records if r.agent == agent] == pole_c_run(world, 9, agent, 12)


def test_the_exported_cartpole_gives_the_noise_free_bang_bang(tmp_path: Path,
                                                             world: TrainingWorld) -> None:
    short = replace(world, max_steps=300, stop_at_max_steps=False)
    result = train(RULESET, tmp_path, 2, world=short, trials=15)
    rules = load_document(tmp_path / "learned.yaml").data["behaviours"]["balance"]["rules"]
    assert len(rules.splitlines()) == 162
    assert {line.rsplit(" ", 1)[1] for line in rules.splitlines()} == {"10.0", "-10.0"}
    engine = compile_ruleset(load(tmp_path / "learned.yaml"))
    states = np.random.default_rng(1).uniform([-2.4, -2, -0.2, -3], [2.4, 2, 0.2, 3], (500, 4))
    weights = result.trained[0].session.learner.actor[0, 0]
    boxes = [pole_c_box(*s) for s in states]
    assert engine.infer(states)[:, 0].tolist() == [10.0 if weights[b] >= 0 else -10.0
                                                    for b in boxes]
