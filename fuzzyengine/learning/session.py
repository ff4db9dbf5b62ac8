"""A training session: the constants of a run (:class:`Context`) and the state of its agents.

:class:`Context` is built once from a ruleset, a world and a seed: the compiled tables, the
plant, the declared signals.  :class:`Session` is everything that changes, for N agents: the
learner's and the plant's state, the previous inputs (for ``prev()``), the random streams and
the trial counters.  A session can be split (:meth:`Session.take`) and merged back
(:meth:`Session.put`), so the loop steps only the agents still running; sessions of several
seeds can be joined into one batch (:meth:`Session.joined`; each row keeps its seed's random
streams), and split again by seed; and a session is flattened to arrays and JSON
(:meth:`Session.arrays`, :meth:`Session.metadata`) for checkpoints.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..compiler.tables import BehaviourTables
from ..config.source import Document
from ..model.declarations import Behaviour, Ruleset
from .plant import PlantState, TrainingWorld
from .spec import BehaviourLearning
from .state import LearnerState, initial_state
from .streams import PLANT, NoiseStreams, generator, restore_generator
from .tables import LearningTables

AgentRows = NDArray[np.int64]
COUNTERS = ("steps", "trials", "total_steps", "solved")
"""Per-agent counters: steps into the current trial, trials ended, steps in all, and whether a
trial reached the world's ``max_steps`` (with ``stop_at_max_steps``: the run is over)."""


def assign_rows(target: NDArray[Any], rows: NDArray[Any], values: NDArray[Any]
                ) -> NDArray[Any]:
    """A copy of ``target`` with ``values`` written at ``rows`` (indices or a mask).

    A plant's array may grow along its other axes as a run goes on (e.g. statistics per window
    of steps): the narrower of the two is zero-padded to the wider first.
    """
    shape = tuple(max(a, b) for a, b in zip(target.shape[1:], values.shape[1:], strict=True))
    merged = _padded(target, shape)
    merged[rows] = _padded(values, shape) if values.shape[1:] != shape else values
    return merged


def _stacked(arrays: list[NDArray[Any]]) -> NDArray[Any]:
    """``arrays`` concatenated along the batch axis, each first zero-padded at the end of its
    trailing axes to the widest."""
    shape = tuple(max(sizes) for sizes in zip(*(a.shape[1:] for a in arrays), strict=True))
    return np.concatenate([a if a.shape[1:] == shape else _padded(a, shape) for a in arrays])


def _stacked_tables(tables: list[dict[str, NDArray[Any]]]) -> dict[str, NDArray[Any]]:
    """Tables of the same names, each name's arrays :func:`_stacked`."""
    return {name: _stacked([table[name] for table in tables]) for name in tables[0]}


def _padded(array: NDArray[Any], shape: tuple[int, ...]) -> NDArray[Any]:
    """A copy of ``array`` zero-padded at the end of its trailing axes to ``shape``."""
    if array.shape[1:] == shape:
        return array.copy()
    return np.pad(array, [(0, 0), *((0, w - n) for w, n in zip(shape, array.shape[1:],
                                                                 strict=True))])


@dataclass(frozen=True)
class TrialRecord:
    """One ended trial: its agent, number (from 1), length in steps, whether it failed (and
    by which condition: the first declared failure that holds, else ``world`` for the plant's
    own), the agent's steps so far, and the seed of the agent's random streams."""

    agent: int
    trial: int
    steps: int
    failed: bool
    cause: str
    total_steps: int
    seed: int


@dataclass(frozen=True, eq=False)
class Context:
    """Constants of a training run: what was loaded and compiled, and the seed of the agents
    started from it (:meth:`Session.start`).  Compared and hashed by identity: what is derived
    from one (a checkpoint's fingerprints) may be kept per context."""

    document: Document
    ruleset: Ruleset
    behaviour: Behaviour
    spec: BehaviourLearning
    tables: BehaviourTables
    learning: LearningTables
    world: TrainingWorld
    seed: int
    constants: dict[str, float] = field(default_factory=dict)
    prev_names: tuple[str, ...] = ()
    """Inputs read through ``prev()`` by some signal."""
    passthrough: tuple[tuple[str, int], ...] = ()
    """Plant actions that are not learned: (name, index of the behaviour output giving it)."""
    endings: tuple[str, ...] = ()
    """The plant's ways of ending a trial without failing (:class:`~.plant.EndingPlant`)."""


@dataclass
class Session:
    """The changing state of N agents (agent numbers ``agents``, each drawing from the random
    streams of its agent number and seed in ``seeds``); see the module docstring."""

    agents: AgentRows
    seeds: AgentRows
    learner: LearnerState
    plant: PlantState
    previous: dict[str, NDArray[Any]]
    noise: NoiseStreams
    plant_rngs: list[np.random.Generator]
    counters: dict[str, NDArray[Any]]

    @classmethod
    def start(cls, context: Context, agents: Sequence[int]) -> Session:
        """Fresh agents numbered ``agents``, at their first trial's start."""
        numbers = list(agents)
        rngs = [generator(context.seed, agent, PLANT) for agent in numbers]
        plant = context.world.plant.start(len(numbers), rngs)
        observed = context.world.plant.observe(plant)
        return cls(np.array(numbers, dtype=np.int64),
                   np.full(len(numbers), context.seed, dtype=np.int64),
                   initial_state(context.learning, context.seed, numbers), plant,
                   {name: np.array(observed[name]) for name in context.prev_names},
                   NoiseStreams.start(context.seed, numbers), rngs,
                   {name: np.zeros(len(numbers), dtype=np.int64) for name in COUNTERS})

    def take(self, rows: AgentRows) -> Session:
        """The agents at ``rows`` (a copy, to step on its own)."""
        return Session(self.agents[rows], self.seeds[rows], self.learner.take(rows),
                       {k: v[rows] for k, v in self.plant.items()},
                       {k: v[rows] for k, v in self.previous.items()}, self.noise.take(rows),
                       [self.plant_rngs[r] for r in rows],
                       {k: v[rows] for k, v in self.counters.items()})

    @classmethod
    def joined(cls, parts: Sequence[Session]) -> Session:
        """The agents of every part, in order, as one session (to step in one batch): e.g. a
        session per seed.  A plant's array that has grown along its other axes in one part
        is zero-padded in the others (:func:`assign_rows`)."""
        noise = NoiseStreams([g for p in parts for g in p.noise.generators],
                             _stacked([p.noise.block for p in parts]),
                             _stacked([p.noise.position for p in parts]))
        return cls(_stacked([p.agents for p in parts]), _stacked([p.seeds for p in parts]),
                   LearnerState.from_arrays(_stacked_tables([p.learner.arrays() for p in parts])),
                   _stacked_tables([p.plant for p in parts]),
                   _stacked_tables([p.previous for p in parts]), noise,
                   [rng for p in parts for rng in p.plant_rngs],
                   _stacked_tables([p.counters for p in parts]))

    def of_seed(self, seed: int) -> Session:
        """The agents of ``seed`` (a copy, as :meth:`take`)."""
        return self.take(np.flatnonzero(self.seeds == seed))

    def put(self, rows: AgentRows, part: Session) -> None:
        """Write ``part`` (taken at ``rows`` and stepped) back."""
        self.learner = self.learner.put(rows, part.learner)
        for table, values in ((self.plant, part.plant), (self.previous, part.previous),
                              (self.counters, part.counters)):
            for name, array in values.items():
                table[name] = assign_rows(table[name], rows, array)
        self.noise.put(rows, part.noise)
        for row, rng in zip(rows, part.plant_rngs, strict=True):
            self.plant_rngs[row] = rng

    def arrays(self) -> dict[str, NDArray[Any]]:
        """Every array, by a dotted name (for a checkpoint)."""
        arrays = {"agents": self.agents, "noise.block": self.noise.block,
                  "noise.position": self.noise.position}
        for prefix, table in (("learner", self.learner.arrays()), ("plant", self.plant),
                              ("previous", self.previous), ("counters", self.counters)):
            arrays.update({f"{prefix}.{name}": value for name, value in table.items()})
        return arrays

    def metadata(self) -> dict[str, Any]:
        """The generators' states (JSON-ready)."""
        return {"noise_generators": self.noise.generator_states(),
                "plant_generators": [dict(g.bit_generator.state) for g in self.plant_rngs]}

    @classmethod
    def restore(cls, arrays: dict[str, NDArray[Any]], metadata: dict[str, Any], seed: int
                ) -> Session:
        """The session saved by :meth:`arrays` and :meth:`metadata`, of agents of ``seed``
        (KeyError if incomplete)."""
        def group(prefix: str) -> dict[str, NDArray[Any]]:
            return {k[len(prefix) + 1:]: v for k, v in arrays.items() if k.startswith(prefix + ".")}
        noise = NoiseStreams([restore_generator(s) for s in metadata["noise_generators"]],
                             arrays["noise.block"], arrays["noise.position"])
        agents = arrays["agents"]
        return cls(agents, np.full(len(agents), seed, dtype=np.int64),
                   LearnerState.from_arrays(group("learner")), group("plant"),
                   group("previous"), noise,
                   [restore_generator(s) for s in metadata["plant_generators"]],
                   {name: group("counters")[name] for name in COUNTERS})
