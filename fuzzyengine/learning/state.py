"""The learner's state: the only mutable numbers of learning, kept apart from its constants.

A :class:`LearnerState` holds arrays for ``N`` independent agents; functions take a state and
return a new one.  A trial's end resets the traces, eligibilities and last prediction of the
agents that ended it and keeps their actor weights ω and critic weights v (paper IV-C:
"keeping the actor weights"; Barto et al. keep both).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray
from .streams import INITIAL, generator
from .tables import LearningTables


@dataclass(frozen=True)
class LearnerState:
    """Learned and per-trial arrays of N agents (M actions, R rules).

    ``critic`` v, ``actor`` ω, ``eligibility`` e: ``(N, M, R)``; ``trace`` μ̄: ``(N, R)``;
    ``previous`` p(t−1): ``(N, M)``; ``first`` ``(N,)``: the next step is a trial's first
    (there is no p(t−1) yet).
    """

    critic: FloatArray
    actor: FloatArray
    eligibility: FloatArray
    trace: FloatArray
    previous: FloatArray
    first: NDArray[np.bool_]

    @property
    def agents(self) -> int:
        """N, the number of agents."""
        return int(self.first.shape[0])

    def arrays(self) -> dict[str, NDArray[Any]]:
        """Every array by field name (for checkpoints)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_arrays(cls, arrays: dict[str, NDArray[Any]]) -> LearnerState:
        """The state saved by :meth:`arrays` (missing or extra names raise KeyError)."""
        names = {f.name for f in fields(cls)}
        if set(arrays) != names:
            raise KeyError(f"learner state needs arrays {sorted(names)}; found {sorted(arrays)}")
        return cls(**{name: np.array(arrays[name]) for name in names})

    def take(self, rows: NDArray[np.int64]) -> LearnerState:
        """The agents at ``rows``."""
        return LearnerState(**{k: v[rows] for k, v in self.arrays().items()})

    def put(self, rows: NDArray[np.int64], part: LearnerState) -> LearnerState:
        """A copy with the agents at ``rows`` replaced by ``part``."""
        merged = {}
        for name, values in self.arrays().items():
            values = values.copy()
            values[rows] = getattr(part, name)
            merged[name] = values
        return LearnerState(**merged)


def initial_state(tables: LearningTables, seed: int, agents: list[int]) -> LearnerState:
    """Fresh agents: critic weights uniform in the declared ``critic_init`` range, drawn from
    each agent's own stream (paper IV-C: "small non-zero"); everything else 0."""
    count, shape = len(agents), (len(agents), tables.actions, tables.rules)
    low, high = tables.critic_init
    critic = np.zeros(shape)
    if high > low:
        for row, agent in enumerate(agents):
            critic[row] = generator(seed, agent, INITIAL).uniform(low, high, shape[1:])
    else:
        critic += low
    return LearnerState(critic=critic, actor=np.zeros(shape), eligibility=np.zeros(shape),
                        trace=np.zeros((count, tables.rules)),
                        previous=np.zeros((count, tables.actions)),
                        first=np.ones(count, dtype=bool))


def reset_trials(state: LearnerState, ended: NDArray[np.bool_]) -> LearnerState:
    """Start a new trial for the agents in ``ended``: traces, eligibilities and p(t−1) to 0."""
    if not ended.any():
        return state
    return replace(state,
                   eligibility=np.where(ended[:, None, None], 0.0, state.eligibility),
                   trace=np.where(ended[:, None], 0.0, state.trace),
                   previous=np.where(ended[:, None], 0.0, state.previous),
                   first=state.first | ended)
