"""The cart-pole of Barto, Sutton & Anderson (1983), a batched plant for the training loop.

A pole hinged on a cart that a force F pushes along a track (their Appendix, friction
included; Euler steps of τ seconds):

    θ̈ = [g sin θ + cos θ (−F − m l θ̇² sin θ + μ_c sgn ẋ) / (m_c + m) − μ_p θ̇ / (m l)]
         / [l (4/3 − m cos² θ / (m_c + m))]
    ẍ = [F + m l (θ̇² sin θ − θ̈ cos θ) − μ_c sgn ẋ] / (m_c + m)

    x ← x + τ ẋ,  ẋ ← ẋ + τ ẍ,  θ ← θ + τ θ̇,  θ̇ ← θ̇ + τ θ̈

(l is half the pole's length.)  A trial fails when |x| > x_limit or |θ| > theta_limit.  Every
constant comes from a ``kind: cartpole`` world document (``worlds/cartpole.yaml``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray
from ..config.source import Document
from ..errors import Diagnostic
from ..learning.plant import PlantState, TrainingWorld

STATE = ("x", "x_dot", "theta", "theta_dot")
"""The state variables (m, m/s, rad, rad/s), which are also the observed signals."""


@dataclass(frozen=True)
class CartPole:
    """The cart-pole's constants (SI units) and its batched dynamics (module docstring)."""

    gravity: float
    cart_mass: float
    pole_mass: float
    half_length: float
    cart_friction: float
    pole_friction: float
    time_step: float
    force_limit: float
    x_limit: float
    theta_limit: float
    initial: tuple[float, float, float, float]

    @property
    def signals(self) -> tuple[str, ...]:
        """Observed signals: the state."""
        return STATE

    @property
    def actions(self) -> tuple[str, ...]:
        """The one action: the force on the cart (N), clipped to ±force_limit."""
        return ("force",)

    def start(self, agents: int, rngs: list[np.random.Generator]) -> PlantState:
        """``agents`` carts at the declared initial state."""
        return {name: np.full(agents, value)
                for name, value in zip(STATE, self.initial, strict=True)}

    def reset(self, state: PlantState, ended: NDArray[np.bool_],
              rngs: list[np.random.Generator]) -> PlantState:
        """The carts in ``ended`` back at the initial state; the others unchanged."""
        if not ended.any():
            return state
        return {name: np.where(ended, value, state[name])
                for name, value in zip(STATE, self.initial, strict=True)}

    def observe(self, state: PlantState) -> Mapping[str, FloatArray]:
        """The state itself."""
        return state

    def step(self, state: PlantState, actions: Mapping[str, FloatArray]) -> PlantState:
        """One Euler step of the equations in the module docstring."""
        limit = self.force_limit
        force = np.minimum(np.maximum(actions["force"], -limit), limit)
        x, x_dot, theta, theta_dot = (state[name] for name in STATE)
        cos, sin = np.cos(theta), np.sin(theta)
        total = self.cart_mass + self.pole_mass
        pole_ml = self.pole_mass * self.half_length
        spin = pole_ml * theta_dot * theta_dot * sin
        push = (self.cart_friction * np.sign(x_dot) - force - spin) / total
        theta_acc = ((self.gravity * sin + cos * push - (self.pole_friction / pole_ml) * theta_dot)
                     / (self.half_length * 4.0 / 3.0 - (pole_ml / total) * cos * cos))
        x_acc = -push - (pole_ml / total) * theta_acc * cos
        tau = self.time_step
        return {"x": x + tau * x_dot, "x_dot": x_dot + tau * x_acc,
                "theta": theta + tau * theta_dot, "theta_dot": theta_dot + tau * theta_acc}

    def failed(self, state: PlantState) -> NDArray[np.bool_]:
        """|x| > x_limit (off the track) or |θ| > theta_limit (the pole has fallen)."""
        failed: NDArray[np.bool_] = ((np.abs(state["x"]) > self.x_limit)
                                     | (np.abs(state["theta"]) > self.theta_limit))
        return failed


def cartpole_world(document: Document) -> TrainingWorld:
    """The world of a checked ``kind: cartpole`` document (angles there are in degrees)."""
    data = document.data
    dynamics, limits, start = data["dynamics"], data["failure"], data["initial_state"]
    plant = CartPole(
        gravity=float(dynamics["gravity"]), cart_mass=float(dynamics["cart_mass"]),
        pole_mass=float(dynamics["pole_mass"]), half_length=float(dynamics["pole_half_length"]),
        cart_friction=float(dynamics["cart_friction"]),
        pole_friction=float(dynamics["pole_friction"]),
        time_step=float(dynamics["time_step"]), force_limit=float(data["force_limit"]),
        x_limit=float(limits["x"]), theta_limit=math.radians(float(limits["theta_degrees"])),
        initial=(float(start["x"]), float(start["x_dot"]),
                 math.radians(float(start["theta_degrees"])),
                 math.radians(float(start["theta_dot_degrees"]))))
    trials = data["trials"]
    return TrainingWorld(name=str(data["name"]), plant=plant, max_steps=trials.get("max_steps"),
                 stop_at_max_steps=bool(trials["stop_at_max_steps"]))


def check_cartpole(document: Document) -> list[Diagnostic]:
    """E604: trials must start inside the failure limits (the schema pass is done)."""
    data = document.data
    limits, start = data["failure"], data["initial_state"]
    problems = []
    for key, limit in (("x", limits["x"]), ("theta_degrees", limits["theta_degrees"])):
        if abs(start[key]) > limit:
            problems.append(document.diagnostic(("initial_state", key), "E604", (
                f"'initial_state.{key}' is {start[key]:g}, beyond the failure limit {limit:g}: "
                "every trial would fail at once")))
    return problems

