"""Running a controller in a robot world: batched episodes, their metrics and trajectories.

:func:`run_episodes` steps N robots together through :class:`~fuzzyengine.world.Simulator`,
each from its own start pose towards one goal, asking the controller only for the robots
still running (one robot left takes the fuzzy single-sample fast path).  An episode ends when
its robot reaches the goal, stalls, or after ``max_steps`` steps; a collision does not end it
(the simulator stops the robot at the contact, and the controller decides again).

Definitions (declared in :class:`EpisodeLimits`, printed with every result):

- **stalled**: after at least ``stall_window`` steps, the robot stayed within
  ``stall_distance`` (by default its radius R) of where it was ``stall_window`` steps before,
  for the whole window (it stopped, or dithers in place: the force field's local minimum, Fig. 17 D);
- **near collision**: a step after which the smallest reading is below ``near_collision``
  (eq. 17's failure test, min d_i < R (1 + ε), i.e. min δ_j < ε R: R / 10 for ε = 0.1, so
  0.02 m for the paper's R = 0.2 m);
- **failed**: the episode had a collision or a near collision;
- **cells visited**: distinct ``cell_size`` cells of the world's bounds (free space: the
  robot's centre never enters an obstacle) that the robot's centre was in.

Controllers read their inputs by name: the simulator's observations (sensor groups, ``z``,
``psi``, ``readings``) and the world's facts in :data:`WORLD_SCALARS` and ``sensor_angles``
(one per sensor, rad from the heading).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray
from ..atomic import write_text_atomic
from ..control.controllers import Controller
from ..control.selector import State
from ..errors import InputError
from ..world import ACTIONS, Goal, Robot, SimState, Simulator, World
from ..world.geometry import obstacle_clearances

TRAJECTORY_FORMAT = "fuzzyengine-trajectory"
WORLD_SCALARS = ("time_step", "robot_radius", "min_range", "max_range", "top_speed", "max_turn")
"""Per-robot numbers every world gives a controller besides its observations."""
WORLD_VECTORS = ("readings", "sensor_angles")


@dataclass(frozen=True)
class EpisodeLimits:
    """How an episode ends and what counts as stalled, near a collision, visited (module
    docstring); lengths in metres.  :meth:`for_robot` derives the distances from the robot."""

    max_steps: int
    stall_distance: float
    near_collision: float
    stall_window: int = 40
    cell_size: float = 0.5

    @classmethod
    def for_robot(cls, robot: Robot, max_steps: int, *, stall_window: int = 40,
                  stall_distance: float | None = None,
                  near_collision: float | None = None) -> EpisodeLimits:
        """The limits for ``robot``: unless given, stalled means staying within one radius R,
        and a near collision is a reading below R / 10 (eq. 17's failure test with its
        ε = 0.1), so a robot of another size is judged on its own scale."""
        return cls(max_steps,
                   stall_distance if stall_distance is not None else robot.radius,
                   near_collision if near_collision is not None else robot.radius / 10,
                   stall_window)


@dataclass(frozen=True)
class Episode:
    """One robot's run: poses (T + 1, 3) from the start, the behaviour active at each of the
    T steps, the pose indices at which it collided, per-step controller records, and why it
    ended (``reached``, ``stalled`` or ``max_steps``)."""

    poses: FloatArray
    active: tuple[str, ...]
    collisions: tuple[int, ...]
    near_collisions: int
    min_clearance_m: float
    end: str
    cell_size: float
    bounds: tuple[float, float]
    records: dict[str, list[float]] = field(default_factory=dict)

    def metrics(self) -> dict[str, Any]:
        """The documented result: reached_goal, collisions, steps, path_length_m, stalled,
        switches, min_clearance_m, cells_visited, near_collisions, failed, end."""
        steps = np.diff(self.poses[:, :2], axis=0)
        cells = np.floor((self.poses[:, :2] - np.array(self.bounds)) / self.cell_size)
        return {
            "reached_goal": self.end == "reached", "collisions": len(self.collisions),
            "steps": len(self.active),
            "path_length_m": round(float(np.hypot(*steps.T).sum()), 4) if len(steps) else 0.0,
            "stalled": self.end == "stalled",
            "switches": sum(a != b for a, b in pairwise(self.active)),
            "min_clearance_m": round(self.min_clearance_m, 4),
            "cells_visited": len(np.unique(cells, axis=0)),
            "near_collisions": self.near_collisions,
            "failed": bool(self.collisions) or self.near_collisions > 0, "end": self.end}


def world_inputs(world: World, observation: Mapping[str, FloatArray], count: int) -> dict[str, FloatArray]:
    """A controller's inputs: the observations and the world's facts, per robot."""
    robot, sensors = world.robot, world.sensors
    facts = {"time_step": robot.time_step, "robot_radius": robot.radius,
             "min_range": sensors.min_range, "max_range": sensors.max_range,
             "top_speed": robot.top_speed, "max_turn": robot.max_turn}
    inputs = dict(observation)
    inputs.update({name: np.full(count, value) for name, value in facts.items()})
    inputs["sensor_angles"] = np.broadcast_to(np.array(sensors.angles), (count, sensors.count))
    return inputs


def check_inputs(controller: Controller, world: World) -> None:
    """InputError unless the world gives every input the controller reads, shaped as declared."""
    given = {**dict.fromkeys((*world.observation_names, *WORLD_SCALARS), False),
             **dict.fromkeys(WORLD_VECTORS, True)}
    for name, vector in controller.inputs:
        if name not in given:
            raise InputError(f"controller '{controller.name}' reads '{name}', which world "
                             f"'{world.name}' does not give (it gives {', '.join(given)})")
        if given[name] != vector:
            shape = "one value per sensor" if given[name] else "one value per robot"
            raise InputError(f"controller '{controller.name}' declares '{name}' as a "
                             f"{'vector' if vector else 'scalar'}, but world '{world.name}' "
                             f"gives {shape}")
    missing = [a for a in ACTIONS if a not in controller.outputs]
    if missing:
        raise InputError(f"controller '{controller.name}' gives {', '.join(controller.outputs)}"
                         f"; a robot needs {', '.join(ACTIONS)}")


def random_starts(world: World, count: int, rng: np.random.Generator, goal: Goal, *,
                  clearance: float, goal_distance: float) -> FloatArray:
    """``count`` poses (count, 3) drawn uniformly over the free space: the disc's rim at least
    ``clearance`` from every obstacle, the centre at least ``goal_distance`` from the goal,
    the heading uniform.  InputError if the world has too little such space."""
    (x0, x1), (y0, y1) = world.bounds.x, world.bounds.y
    radius = world.robot.radius
    found: list[FloatArray] = []
    for _ in range(1000):
        points = rng.uniform((x0, y0), (x1, y1), size=(max(4 * count, 64), 2))
        rim = obstacle_clearances(world, points).min(axis=1) - radius
        away = np.hypot(points[:, 0] - goal.x, points[:, 1] - goal.y) >= goal_distance
        found += list(points[(rim >= clearance) & away])
        if len(found) >= count:
            chosen = np.array(found[:count])
            return np.column_stack([chosen, rng.uniform(-math.pi, math.pi, count)])
    raise InputError(f"world '{world.name}' has too little free space for {count} random "
                     f"starts (rim clearance >= {clearance} m, >= {goal_distance} m from the goal)")


class _Tracker:
    """Per-robot bookkeeping of a batch of episodes."""

    def __init__(self, state: SimState, limits: EpisodeLimits) -> None:
        count = state.size
        self.limits = limits
        self.poses = [state.poses()]
        self.active: list[NDArray[np.intp]] = []
        self.records: dict[str, list[FloatArray]] = {}
        self.done = np.zeros(count, bool)
        self.end = np.array(["max_steps"] * count, dtype=object)
        self.length = np.zeros(count, np.intp)
        self.near = np.zeros(count, np.intp)
        self.clearance = state.clearance.copy()
        self.collisions: list[list[int]] = [[] for _ in range(count)]

    def record(self, rows: NDArray[np.intp], active: NDArray[np.intp],
               record: Mapping[str, FloatArray]) -> None:
        count = len(self.done)
        used = np.full(count, -1, np.intp)
        used[rows] = active
        self.active.append(used)
        for name, values in record.items():
            self.records.setdefault(name, [np.full(count, np.nan)] * (len(self.active) - 1))
            full = np.full(count, np.nan)
            full[rows] = values
            self.records[name].append(full)

    def advance(self, step: Any, rows: NDArray[np.intp]) -> None:
        t = len(self.poses)
        self.poses.append(step.state.poses())
        self.length[rows] = t
        for row in rows[step.collided[rows]]:
            self.collisions[row].append(t)
        closest = step.observation["readings"][rows].min(axis=1)
        self.near[rows] += closest < self.limits.near_collision
        self.clearance[rows] = np.minimum(self.clearance[rows], step.clearance[rows])
        reached = np.zeros_like(self.done)
        reached[rows] = step.reached[rows]
        stalled = self._stalled() & ~self.done & ~reached
        self.end[reached], self.end[stalled] = "reached", "stalled"
        self.done |= reached | stalled

    def _stalled(self) -> NDArray[np.bool_]:
        window = self.limits.stall_window
        if len(self.poses) <= window:
            return np.zeros_like(self.done)
        recent = np.stack([p[:, :2] for p in self.poses[-window - 1:]])
        spread = np.hypot(*(recent - recent[0]).transpose(2, 0, 1)).max(axis=0)
        result: NDArray[np.bool_] = spread < self.limits.stall_distance
        return result

    def episodes(self, behaviours: Sequence[str], world: World) -> list[Episode]:
        poses = np.stack(self.poses)
        active = np.stack(self.active) if self.active else np.zeros((0, len(self.done)), np.intp)
        bounds = (world.bounds.x[0], world.bounds.y[0])
        stacked = {name: np.stack(values) for name, values in self.records.items()}
        result = []
        for row, end_step in enumerate(self.length):
            records = {name: [float(v) for v in values[:end_step, row]]
                       for name, values in stacked.items()}
            result.append(Episode(
                poses[:end_step + 1, row], tuple(behaviours[i] for i in active[:end_step, row]),
                tuple(self.collisions[row]), int(self.near[row]), float(self.clearance[row]),
                str(self.end[row]), self.limits.cell_size, bounds, records))
        return result


def run_episodes(controller: Controller, world: World, starts: FloatArray, goal: Goal,
                 limits: EpisodeLimits, seed: int | None = None) -> list[Episode]:
    """One episode per start pose (N, 3), all stepped together; sensor noise (if the world
    declares it) drawn from one generator seeded with ``seed`` (None: the world's default)."""
    check_inputs(controller, world)
    simulator = Simulator(world)
    rng = simulator.rng(seed)
    state = simulator.initial_state(starts, goals=(goal.x, goal.y), tolerance=goal.tolerance)
    observation = simulator.observe(state, rng)
    tracker = _Tracker(state, limits)
    memory = {name: value.copy() for name, value in controller.start(state.size).items()}
    columns = [controller.outputs.index(a) for a in ACTIONS]
    facts = world_inputs(world, {}, state.size)  # the same every step
    for _ in range(limits.max_steps):
        rows = np.flatnonzero(~tracker.done)
        if not rows.size:
            break
        inputs = {**observation, **facts}
        decision = controller.act({n: v[rows] for n, v in inputs.items()},
                                  _rows(memory, rows))
        for name, value in decision.state.items():
            memory[name][rows] = value
        actions = np.zeros((state.size, len(ACTIONS)))
        actions[rows] = decision.actions[:, columns]
        tracker.record(rows, decision.active, decision.record)
        step = simulator.step(state, actions, rng)
        tracker.advance(step, rows)
        state, observation = step.state, step.observation
    return tracker.episodes(controller.behaviours, world)


def _rows(state: State, rows: NDArray[np.intp]) -> State:
    return {name: value[rows] for name, value in state.items()}


def summarize(episodes: Sequence[Episode]) -> dict[str, Any]:
    """Counts over episodes: episodes, failed, collided, reached_goal, stalled, and the mean
    steps and path length of those that reached the goal (None if none did)."""
    metrics = [e.metrics() for e in episodes]
    reached = [m for m in metrics if m["reached_goal"]]
    return {"episodes": len(metrics), "failed": sum(m["failed"] for m in metrics),
            "collided": sum(m["collisions"] > 0 for m in metrics),
            "reached_goal": len(reached), "stalled": sum(m["stalled"] for m in metrics),
            "mean_steps_to_goal": _mean([m["steps"] for m in reached]),
            "mean_path_length_m": _mean([m["path_length_m"] for m in reached])}


def _mean(values: list[float]) -> float | None:
    return round(float(np.mean(values)), 4) if values else None


def trajectory_document(episodes: Sequence[Episode], **about: Any) -> dict[str, Any]:
    """The trajectory file's content: ``about`` (world, ruleset, controller, seed, goal,
    limits...) and per episode its poses, active behaviours, collisions, records, result."""
    return {"format": TRAJECTORY_FORMAT, "version": 1, **about, "episodes": [
        {"poses": np.round(e.poses, 6).tolist(), "active": list(e.active),
         "collisions": list(e.collisions), "records": e.records, "result": e.metrics()}
        for e in episodes]}


def save_trajectory(path: str | Path, episodes: Sequence[Episode], **about: Any) -> None:
    """Write :func:`trajectory_document` as JSON (for ``plot run``)."""
    write_text_atomic(path, json.dumps(trajectory_document(episodes, **about)) + "\n")


def limits_dict(limits: EpisodeLimits) -> dict[str, Any]:
    """The limits as plain data (for results and trajectory files)."""
    return asdict(limits)
