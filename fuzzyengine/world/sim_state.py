"""The simulator's state and step results, and the helpers both of its paths share.

:class:`SimState` is the explicit state of N robots (arrays of shape (N,)), made only by
:class:`~fuzzyengine.world.simulator.Simulator`; :class:`Step` is what one step gives.  The
angle wrap comes twice: on arrays for a batch, on floats for one robot, with the same
arithmetic (so the same values bit for bit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..arrays import FloatArray
from ..errors import InputError

__all__ = ["ACTIONS", "FloatArray", "Observation", "SimState", "Step", "action_error", "per_robot",
           "wrap_angle", "wrap_one"]

Observation = dict[str, FloatArray]

ACTIONS = ("v", "dtheta")
"""The action columns: speed and turn (long forms in :data:`fuzzyengine.world.model.SIGNAL_MEANINGS`)."""

def wrap_angle(angle: FloatArray) -> FloatArray:
    """``angle`` wrapped into (−π, π]."""
    result: FloatArray = math.pi - np.remainder(math.pi - angle, 2 * math.pi)
    return result


def wrap_one(angle: float) -> float:
    """:func:`wrap_angle` of one float (Python's % is numpy's remainder: fmod, then the same
    sign fix)."""
    return math.pi - (math.pi - angle) % (2 * math.pi)


def action_error(shape: tuple[int, ...], count: int) -> InputError:
    """The error for an action that is not a finite (count, 2) array."""
    return InputError(f"action must be a finite ({count}, 2) array of (v, dtheta); found shape "
                      f"{shape}")


def per_robot(value: ArrayLike, shape: tuple[int, ...], name: str,
               dtype: type[np.generic]) -> NDArray[Any]:
    """``value`` broadcast to ``shape`` (a fresh array); InputError if it does not fit."""
    try:
        return np.broadcast_to(np.asarray(value, dtype), shape).copy()
    except ValueError:
        raise InputError(f"{name} must broadcast to shape {shape}; found shape "
                         f"{np.shape(value)}") from None


@dataclass(frozen=True)
class SimState:
    """The state of N robots, (N,) each: pose, world index, goal (NaN when none), steps taken,
    and the rim's clearance (distance to the nearest obstacle point, saturated at the sensors'
    max_range; the collision test's broad phase).  Made by :meth:`Simulator.initial_state` and
    :meth:`Simulator.step` only; treat as immutable."""

    x: FloatArray
    y: FloatArray
    theta: FloatArray
    world: NDArray[np.intp]
    goal_x: FloatArray
    goal_y: FloatArray
    goal_tolerance: FloatArray
    steps: NDArray[np.int64]
    clearance: FloatArray

    @property
    def size(self) -> int:
        """N, the number of robots."""
        return int(self.x.shape[0])

    def poses(self) -> FloatArray:
        """The poses as an (N, 3) array of x, y, θ."""
        return np.stack([self.x, self.y, self.theta], axis=1)


@dataclass(frozen=True)
class Step:
    """What one step gives: the new state, its observations, and per robot whether it
    collided (and stopped), reached its goal, had its action clipped, and its clearance (the
    rim's distance to the nearest obstacle point in any direction, saturated at max_range)."""

    state: SimState
    observation: Observation
    collided: NDArray[np.bool_]
    reached: NDArray[np.bool_]
    clipped: NDArray[np.bool_]
    clearance: FloatArray

    @property
    def info(self) -> dict[str, NDArray[Any]]:
        """The per-robot flags and clearance by name (``collided``, ``reached``, ``clipped``,
        ``clearance``), each (N,)."""
        return {"collided": self.collided, "reached": self.reached, "clipped": self.clipped,
                "clearance": self.clearance}
