"""CPU time of one learning step per agent (issue 14, item 5), beside a hand-written loop.

Times :func:`fuzzyengine.learning.loop.run` (observe, signals, inference, critic, actor, plant)
for the navigator's avoidance in the world its training declares (worlds/paper_training.yaml),
the cart-pole (rulesets/cartpole, worlds/cartpole.yaml) with 1 agent and with 10 agents
batched, and, in the same run, a hand-written numpy loop of 10 cart-poles learning by Barto,
Sutton & Anderson's (1983) equations: the ASE and ACE with eligibility traces over the 162
boxes, on the same physics (their Appendix, with :class:`~fuzzyengine.plants.cartpole.CartPole`'s
constants).  Each figure is the median over ``--repeats`` runs of ``--steps`` batched steps of
one continuing session, in CPU time (``time.process_time``: steadier on a shared machine), per
agent-step.

Targets: avoidance <= 150 us, cart-pole <= 60 us, 10 batched cart-poles <= 1.5 x the
hand-written loop.

    python benchmarks/bench_learning_loop.py [--steps 1000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import systems

from fuzzyengine.config.source import load_document
from fuzzyengine.config.validation import load
from fuzzyengine.learning.loop import prepare, run
from fuzzyengine.learning.session import Context, Session
from fuzzyengine.plants.cartpole import CartPole
from fuzzyengine.training.protocol import build_training
from fuzzyengine.training.robot_plant import robot_world
from fuzzyengine.training.worlds import load_training_world

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator" / "ruleset.yaml"
CARTPOLE = ROOT / "rulesets" / "cartpole" / "cartpole.yaml"
CARTPOLE_WORLD = ROOT / "worlds" / "cartpole.yaml"
FOREVER = 10 ** 9
"""Trials no run reaches: the timed steps never end a run."""


def avoidance() -> Context:
    """The navigator's avoidance in the world its training declares."""
    document = load_document(NAVIGATOR)
    training = next(t for t in build_training(document, load(NAVIGATOR))
                    if t.behaviour == "avoidance")
    return prepare(NAVIGATOR, robot_world(training, document), 0, "avoidance")


def cartpole() -> Context:
    """The cart-pole ruleset in worlds/cartpole.yaml."""
    return prepare(CARTPOLE, load_training_world(CARTPOLE_WORLD), 0)


def engine(context: Context, agents: int, steps: int) -> Callable[[], object]:
    """``steps`` batched steps of one session of ``agents`` agents, continued call by call."""
    session = Session.start(context, range(agents))
    return lambda: run(context, session, FOREVER, budget=steps)


class HandWritten:
    """Barto, Sutton & Anderson's ASE/ACE on N cart-poles, written out in numpy.

    Boxes: x at ±0.8 m, ẋ at ±0.5 m/s, θ at 0, ±1°, ±6°, θ̇ at ±50°/s (3·3·6·3 = 162).  At a
    state in box b: p = v_b (0 at a failure), r̂ = r + γ p − p(t−1) (0 on a trial's first step),
    w += α r̂ e, v += β r̂ x̄, p(t−1) = v_b with the updated v, y = +1 if w_b + noise ≥ 0 else −1,
    x̄ ← λ x̄ + (1 − λ) 1_b, e ← δ e + (1 − δ) y 1_b, F = 10 y; a failed cart restarts at rest.
    """

    ALPHA, BETA, GAMMA, DELTA, LAMBDA, SIGMA = 1000.0, 0.5, 0.95, 0.9, 0.8, 0.01
    EDGES = (np.array([-0.8, 0.8]), np.array([-0.5, 0.5]),
             np.radians([-6.0, -1.0, 0.0, 1.0, 6.0]), np.radians([-50.0, 50.0]))

    def __init__(self, plant: CartPole, agents: int, seed: int = 0) -> None:
        self.plant, self.rows = plant, np.arange(agents)
        self.state = np.zeros((4, agents))
        self.w, self.v = np.zeros((agents, 162)), np.zeros((agents, 162))
        self.e, self.trace = np.zeros((agents, 162)), np.zeros((agents, 162))
        self.previous, self.first = np.zeros(agents), np.ones(agents, dtype=bool)
        self.rng = np.random.default_rng(seed)

    def boxes(self) -> np.ndarray:
        """The box of every cart, (N,)."""
        x, x_dot, theta, theta_dot = (np.searchsorted(edges, value, side="right")
                                      for edges, value in zip(self.EDGES, self.state,
                                                              strict=True))
        box: np.ndarray = ((x * 3 + x_dot) * 6 + theta) * 3 + theta_dot
        return box

    def step(self) -> None:
        """One learning step of every cart and its physics."""
        p, rows, box = self.plant, self.rows, self.boxes()
        x, theta = self.state[0], self.state[2]
        failed = (np.abs(x) > p.x_limit) | (np.abs(theta) > p.theta_limit)
        prediction = np.where(failed, 0.0, self.v[rows, box])
        td = np.where(self.first, 0.0, -1.0 * failed + self.GAMMA * prediction - self.previous)
        self.w += self.ALPHA * td[:, None] * self.e
        self.v += self.BETA * td[:, None] * self.trace
        self.previous = np.where(failed, 0.0, self.v[rows, box])
        noise = self.SIGMA * self.rng.standard_normal(len(rows))
        y = np.where(self.w[rows, box] + noise >= 0.0, 1.0, -1.0)
        self.trace *= self.LAMBDA
        self.trace[rows, box] += 1.0 - self.LAMBDA
        self.e *= self.DELTA
        self.e[rows, box] += (1.0 - self.DELTA) * y
        self.state = self.physics(10.0 * y)
        self.first = failed
        if failed.any():
            self.state[:, failed] = 0.0
            self.trace[failed], self.e[failed], self.previous[failed] = 0.0, 0.0, 0.0

    def physics(self, force: np.ndarray) -> np.ndarray:
        """One Euler step of the Appendix's equations, (4, N)."""
        p = self.plant
        x, x_dot, theta, theta_dot = self.state
        cos, sin = np.cos(theta), np.sin(theta)
        total, pole_ml = p.cart_mass + p.pole_mass, p.pole_mass * p.half_length
        push = (force + pole_ml * theta_dot ** 2 * sin - p.cart_friction * np.sign(x_dot)) / total
        theta_acc = ((p.gravity * sin - cos * push - p.pole_friction * theta_dot / pole_ml)
                     / (p.half_length * (4.0 / 3.0 - p.pole_mass * cos ** 2 / total)))
        x_acc = push - pole_ml * theta_acc * cos / total
        tau = p.time_step
        return np.array([x + tau * x_dot, x_dot + tau * x_acc,
                         theta + tau * theta_dot, theta_dot + tau * theta_acc])


def hand_written(context: Context, agents: int, steps: int) -> Callable[[], object]:
    """``steps`` steps of the hand-written loop on ``agents`` carts, continued call by call."""
    plant = context.world.plant
    assert isinstance(plant, CartPole)
    loop = HandWritten(plant, agents)

    def go() -> None:
        for _ in range(steps):
            loop.step()
    return go


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=1000, help="batched steps per repeat")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", type=Path, help="also write the figures here (docs/performance/)")
    args = parser.parse_args(argv)
    nav, pole = avoidance(), cartpole()
    cases = (("avoidance, 1 agent", engine(nav, 1, args.steps), 1, 150.0),
             ("cart-pole, 1 agent", engine(pole, 1, args.steps), 1, 60.0),
             ("cart-pole, 10 agents batched", engine(pole, 10, args.steps), 10, None),
             ("hand-written cart-pole, 10 agents", hand_written(pole, 10, args.steps), 10, None))
    figures = {}
    print(f"{'case':36} {'us per agent-step':>18} {'target':>8}")
    for name, go, agents, target in cases:
        seconds = systems.median_time(go, args.repeats, clock=time.process_time)
        figures[name] = seconds / args.steps / agents * 1e6
        bar = f"{target:8.0f}" if target is not None else f"{'':8}"
        print(f"{name:36} {figures[name]:18.1f} {bar}", flush=True)
    ratio = figures["cart-pole, 10 agents batched"] / figures["hand-written cart-pole, 10 agents"]
    print(f"10 batched cart-poles / hand-written loop: {ratio:.2f} x (target <= 1.5 x)")
    if args.json:
        systems.write_json(args.json, {
            "command": f"python benchmarks/bench_learning_loop.py --steps {args.steps} "
                       f"--repeats {args.repeats}",
            "units": "CPU microseconds per agent-step",
            "cases": [{"case": name, "us": figures[name], "target": target}
                      for name, _, _, target in cases]})
    return 0


if __name__ == "__main__":
    sys.exit(main())
