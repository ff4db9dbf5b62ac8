"""What a training loop needs from a world: a batched plant with explicit state, and a protocol.

A plant simulates N independent copies of a system.  Its state is a mapping of named arrays
(batch axis first) passed in and out, like gymnasium's functional environments, so it can be
checkpointed with the learner and reset one agent at a time.  The cart-pole implements it; so
does the robot simulator (:mod:`fuzzyengine.training.robot_plant`), which also implements
:class:`EndingPlant`: its trials can end without a failure (a goal reached, a robot trapped).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray

PlantState = dict[str, NDArray[Any]]


class Plant(Protocol):
    """A batched simulator.  ``signals`` are the names :meth:`observe` gives (the behaviour's
    inputs are looked up among them); ``actions`` the names :meth:`step` accepts."""

    @property
    def signals(self) -> tuple[str, ...]:
        """Names of the observed signals."""

    @property
    def actions(self) -> tuple[str, ...]:
        """Names of the actions the plant takes."""

    def start(self, agents: int, rngs: list[np.random.Generator]) -> PlantState:
        """The state of ``agents`` fresh copies (``rngs[k]``: agent k's own generator)."""

    def reset(self, state: PlantState, ended: NDArray[np.bool_],
              rngs: list[np.random.Generator]) -> PlantState:
        """``state`` with the agents in ``ended`` put back at a trial's start.

        The training loop passes the state at which the trials ended (x(t), before the step
        whose action it discards), so a restart may depend on where and how a trial ended.
        """

    def observe(self, state: PlantState) -> Mapping[str, FloatArray]:
        """The signals of every agent, each ``(N,)``."""

    def step(self, state: PlantState, actions: Mapping[str, FloatArray]) -> PlantState:
        """The state one time step later under ``actions`` (each ``(N,)``)."""

    def failed(self, state: PlantState) -> NDArray[np.bool_]:
        """Which agents are in a state that ends the trial as a failure (e.g. a collision)."""


@runtime_checkable
class EndingPlant(Plant, Protocol):
    """A plant whose trials can also end without failing (e.g. a goal reached)."""

    @property
    def endings(self) -> tuple[str, ...]:
        """The names of the ways a trial can end without failing."""

    def ends(self, state: PlantState) -> NDArray[np.int64]:
        """Per agent: 0 if its trial goes on at ``state``, else k (1-based) for
        ``endings[k - 1]``.  Such an end is a truncation, not a failure: the TD error
        bootstraps as usual."""


@dataclass(frozen=True)
class TrainingWorld:
    """A plant plus the trial protocol declared with it in the world document.

    ``max_steps``: a trial that lasts this many steps without failure is cut off (a truncation,
    not a failure: the TD error bootstraps as usual).  ``stop_at_max_steps``: such a trial also
    ends the agent's run (the task counts as solved, as in Sutton & Anderson's pole.c).
    """

    name: str
    plant: Plant
    max_steps: int | None
    stop_at_max_steps: bool
