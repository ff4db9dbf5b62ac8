"""A Gymnasium environment around the simulator: one robot, one world.

``WorldEnv(world, goal="G", max_steps=1000)``; ``reset(seed=..., options={"start": name})``
puts the robot at a declared start pose (a random one, drawn from the env's generator, when
``options`` names none); ``step((v, dtheta))`` returns ``(obs, reward, terminated, truncated,
info)``.  gymnasium is an optional dependency, imported only by this module.

- Observations: a ``Dict`` of the world's sensor groups (R + min δ, eq. 2), ``z`` and ``psi``
  (only when the env has a goal) as float32 scalars, and ``readings`` (the raw δ_j).
- Actions: a float32 ``Box`` (v, dtheta) within the robot's declared limits.
- Reward (a simple default; the reinforcement signals of the paper come from rulesets):
  ``collision_reward`` (−1.0) on a step that collides, else 0.
- Termination: a collision, or the goal reached.  Truncation: ``max_steps`` steps (the time
  limit, as gymnasium's ``TimeLimit`` would).
- Seeding: ``reset(seed=s)`` seeds the one generator behind start choice and sensor noise; a
  first ``reset()`` without a seed uses the world's declared noise seed, or 0 for ideal
  sensors, so every run is reproducible.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, SupportsFloat

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from .build import load_world
from .model import World
from .simulator import SimState, Simulator, Step

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as exc:  # pragma: no cover - exercised only without the extra
    raise ImportError("fuzzyengine.world.env needs gymnasium: pip install gymnasium") from exc


Observation = dict[str, NDArray[np.float32]]


class WorldEnv(gymnasium.Env[dict[str, Any], NDArray[np.float32]]):
    """The simulator as a single-robot Gymnasium environment (module docstring)."""

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012 (gymnasium's declaration)

    def __init__(self, world: World | str | Path, *, goal: str | None = None,
                 max_steps: int = 1000, collision_reward: float = -1.0) -> None:
        self.world = world if isinstance(world, World) else load_world(world)
        if not self.world.starts:
            raise InputError(f"world '{self.world.name}' declares no start pose")
        if goal is None and len(self.world.goals) > 1:
            names = ", ".join(g.name for g in self.world.goals)
            raise InputError(f"world '{self.world.name}' has several goals ({names}): name one")
        chosen = goal if goal is not None else (self.world.goals[0].name
                                                if self.world.goals else None)
        if chosen is not None and self.world.goal(chosen) is None:
            raise InputError(f"world '{self.world.name}' has no goal '{chosen}'")
        if max_steps < 1:
            raise InputError(f"max_steps must be >= 1; found {max_steps}")
        self.goal, self.max_steps, self.collision_reward = chosen, max_steps, collision_reward
        self.simulator = Simulator(self.world)
        self._spaces = self._observation_space()
        self.observation_space = self._spaces
        robot = self.world.robot
        self.action_space = spaces.Box(np.array([robot.min_speed, -robot.max_turn], np.float32),
                                       np.array([robot.top_speed, robot.max_turn], np.float32),
                                       dtype=np.float32)
        self.default_seed = self.simulator.default_seed
        self._state: SimState | None = None

    def _observation_space(self) -> spaces.Dict:
        sensors, radius = self.world.sensors, self.world.robot.radius
        low, high = sensors.min_range, sensors.max_range
        entries: dict[str, spaces.Space[Any]] = {
            name: spaces.Box(np.float32(radius + low), np.float32(radius + high), shape=(),
                             dtype=np.float32)
            for name in self.simulator.group_names}
        if self.goal is not None:
            (x0, x1), (y0, y1) = self.world.bounds.x, self.world.bounds.y
            entries["z"] = spaces.Box(np.float32(0), np.float32(np.hypot(x1 - x0, y1 - y0)),
                                      shape=(), dtype=np.float32)
            entries["psi"] = spaces.Box(np.float32(-np.pi), np.float32(np.pi), shape=(),
                                        dtype=np.float32)
        entries["readings"] = spaces.Box(np.float32(low), np.float32(high),
                                         shape=(sensors.count,), dtype=np.float32)
        return spaces.Dict(entries)

    def _obs(self, observation: dict[str, NDArray[np.float64]]) -> Observation:
        return {name: np.asarray(observation[name][0], np.float32) for name in self._spaces}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[Observation, dict[str, Any]]:
        """Start an episode at ``options["start"]`` (a start pose's name) or a random start."""
        if seed is None and self._np_random is None:
            seed = self.default_seed
        super().reset(seed=seed)
        starts = [p.name for p in self.world.starts]
        start = (options or {}).get("start")
        if start is None:
            start = starts[int(self.np_random.integers(len(starts)))]
        self._state = self.simulator.start_state(start, goal=self.goal)
        observation = self.simulator.observe(self._state, self.np_random)
        return self._obs(observation), {"start": start, "pose": self._state.poses()[0]}

    def step(self, action: NDArray[np.float32]
             ) -> tuple[Observation, SupportsFloat, bool, bool, dict[str, Any]]:
        """One simulator step under ``action`` = (v, dtheta)."""
        if self._state is None:
            raise InputError("call reset() before step()")
        result: Step = self.simulator.step(self._state, np.asarray(action, float).reshape(1, 2),
                                           self.np_random)
        self._state = result.state
        collided, reached = bool(result.collided[0]), bool(result.reached[0])
        info = {"collided": collided, "reached": reached, "clipped": bool(result.clipped[0]),
                "clearance": float(result.clearance[0]), "pose": result.state.poses()[0]}
        reward = self.collision_reward if collided else 0.0
        truncated = int(result.state.steps[0]) >= self.max_steps
        return self._obs(result.observation), reward, collided or reached, truncated, info
