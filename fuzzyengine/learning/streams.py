"""Random streams, one per agent and purpose, all derived from one user-visible seed.

Agent ``k`` of a run seeded ``s`` draws from ``SeedSequence(s, spawn_key=(k, purpose))``: its
draws do not depend on how many agents run beside it, nor of which seeds, nor on when it
pauses, so a batch of N agents reproduces N single runs (a batch of seeds, the single runs of
each seed) and a resumed run reproduces an uninterrupted one.

Exploration noise is drawn in blocks of :data:`BLOCK` standard normals per agent and consumed
in order, so one batched step costs one gather instead of one generator call per agent.  The
block and its read position are state like any other, saved in checkpoints.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

BLOCK = 4096
"""Standard normals drawn at a time for each agent's exploration noise."""

INITIAL, NOISE, PLANT = 0, 1, 2
"""Purposes: initial weights, exploration noise, the plant's own draws (resets)."""


def generator(seed: int, agent: int, purpose: int) -> np.random.Generator:
    """The generator of ``agent`` for ``purpose`` in a run seeded ``seed``."""
    return np.random.Generator(np.random.PCG64(
        np.random.SeedSequence(seed, spawn_key=(agent, purpose))))


@dataclass
class NoiseStreams:
    """Per-agent exploration noise: a block of standard normals per agent and a read position.

    ``block`` is ``(N, BLOCK)``, ``position`` ``(N,)``; ``generators[k]`` refills row ``k``.
    """

    generators: list[np.random.Generator]
    block: NDArray[np.float64]
    position: NDArray[np.int64]

    @classmethod
    def start(cls, seed: int, agents: list[int]) -> NoiseStreams:
        """Fresh streams for the given agent numbers (their first block drawn)."""
        generators = [generator(seed, agent, NOISE) for agent in agents]
        block = np.array([g.standard_normal(BLOCK) for g in generators]).reshape(-1, BLOCK)
        return cls(generators, block, np.zeros(len(agents), dtype=np.int64))

    def draw(self, count: int) -> NDArray[np.float64]:
        """The next ``count`` standard normals of every agent, ``(N, count)``."""
        if self.position.max(initial=0) > BLOCK - count:
            for row in np.flatnonzero(self.position > BLOCK - count):
                self.block[row] = self.generators[row].standard_normal(BLOCK)
                self.position[row] = 0
        rows = np.arange(len(self.position))[:, None]
        values: NDArray[np.float64] = self.block[rows, self.position[:, None] + np.arange(count)]
        self.position += count
        return values

    def take(self, rows: NDArray[np.int64]) -> NoiseStreams:
        """The streams of the agents at ``rows`` (the generators are shared, not copied)."""
        return NoiseStreams([self.generators[r] for r in rows], self.block[rows].copy(),
                            self.position[rows].copy())

    def put(self, rows: NDArray[np.int64], part: NoiseStreams) -> None:
        """Write the streams of ``part`` back at ``rows``."""
        self.block[rows] = part.block
        self.position[rows] = part.position
        for row, gen in zip(rows, part.generators, strict=True):
            self.generators[row] = gen

    def generator_states(self) -> list[dict[str, Any]]:
        """The bit-generator state of every agent (JSON-ready: plain ints and strings)."""
        return [dict(g.bit_generator.state) for g in self.generators]


def restore_generator(state: dict[str, Any]) -> np.random.Generator:
    """A generator continuing exactly from a saved ``bit_generator.state``."""
    if state.get("bit_generator") != "PCG64":
        raise ValueError(f"expected a PCG64 generator state; found {state.get('bit_generator')!r}")
    bit_generator = np.random.PCG64()
    setattr(bit_generator, "state", state)  # noqa: B010  (numpy types it as a TypedDict)
    return np.random.Generator(bit_generator)
