"""The robot simulator as a learning plant: N robots in one world, under a declared protocol.

:class:`RobotPlant` implements :class:`~fuzzyengine.learning.plant.EndingPlant` over
:class:`~fuzzyengine.world.simulator.Simulator`, running the two protocol kinds of
:mod:`fuzzyengine.training.protocol`:

- **continuing**: the first trial starts at a named pose or a random free one; the trial after
  a failure starts from the pose ``steps_back`` steps before the failing state (the trial's
  first pose if it is younger), heading reversed or kept; a trial that fails in its first
  state, or a trapped robot (the ending ``trapped``: its last positions, across failure
  restarts, all near their mean, or in a few cells), gets a new random free start;
- **episodic**: trial k starts at the protocol's k-th scheduled start pose and ends at the
  goal (the ending ``goal``), at a failure, or after ``max_steps`` (the loop's cut-off).

A failure of the plant itself is a collision (the simulator's swept-disc test), unless the
protocol says collisions only ``stop`` the robot; rulesets declare other failures (e.g. a
clearance threshold) in their learning section.  Random starts come from each agent's own
generator, so runs are reproducible and a batch reproduces single runs.

Signals are the world's sensor groups, ``z`` and ``psi``; actions ``v`` and ``dtheta``.  The
state (a dict of arrays, batch axis first, so it is checkpointed with the learner) holds the
simulator's state (``sim.*``), the last observations (``obs.*``), the collisions so far
(``contacts``), the pose history and the trapped tests' windows (``confined.*``,
``looping.*``), the episodic trial number, and, with a declared curve, the odometry of each
window: distance travelled (``travel.W``) and cells visited (``cells.W``, each cell counted
once per window; ``stamp.W`` remembers the last window that counted it).  Sensor noise is not
supported yet (E605): a step draws no random numbers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..arrays import FloatArray
from ..config.source import Document
from ..errors import ConfigError, Diagnostic, InputError
from ..learning.plant import PlantState, TrainingWorld
from ..world.build import load_world
from ..world.geometry import obstacle_clearances
from ..world.model import World
from ..world.simulator import ACTIONS, SimState, Simulator, wrap_angle
from .protocol import (
    BehaviourTraining,
    Confined,
    Continuing,
    Curve,
    Episodic,
    Looping,
    TrialProtocol,
    check_world_names,
)

SIM_FIELDS = tuple(f.name for f in fields(SimState))
"""The simulator state's fields, kept in the plant state as ``sim.NAME``."""
DRAWS = 64
"""Candidate poses drawn at a time when looking for a random free start."""
ATTEMPTS = 200
"""Rounds of :data:`DRAWS` candidates before a random start is given up on."""
CELL_SAMPLES = 6
"""Points per side sampled in a cell to decide whether the robot fits anywhere in it."""


@dataclass(frozen=True, eq=False)
class RobotPlant:
    """N robots of ``world`` trained under ``protocol`` (module docstring)."""

    world: World
    protocol: TrialProtocol
    curve: Curve | None = None
    simulator: Simulator = field(init=False, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.world.sensors.noise is not None:
            raise ConfigError([Diagnostic(self.world.sensors.loc, "E605", (
                f"world '{self.world.name}' declares sensor noise, which training does not "
                "support yet: a plant step draws no random numbers (remove 'sensors.noise')"))])
        object.__setattr__(self, "simulator", Simulator(self.world))

    @property
    def signals(self) -> tuple[str, ...]:
        """The sensor groups, ``z`` and ``psi``."""
        return (*self.simulator.group_names, "z", "psi")

    @property
    def actions(self) -> tuple[str, ...]:
        """Speed ``v`` (m/s) and heading change ``dtheta`` (rad)."""
        return ACTIONS

    @property
    def endings(self) -> tuple[str, ...]:
        """``trapped`` (continuing, if declared) or ``goal`` (episodic)."""
        return self.protocol.endings

    def start(self, agents: int, rngs: list[np.random.Generator]) -> PlantState:
        """Every agent at the protocol's first start."""
        protocol = self.protocol
        if isinstance(protocol, Episodic):
            sim = self.simulator.start_state([protocol.start_of(0)] * agents, goal=protocol.goal)
        elif protocol.first_start is not None:
            sim = self.simulator.start_state([protocol.first_start] * agents)
        else:
            sim = self.simulator.initial_state([self.random_pose(rng) for rng in rngs[:agents]])
        return self._started(sim)

    def placed(self, poses: ArrayLike) -> PlantState:
        """Robots at ``poses`` ((N, 3): x, y, θ in radians), each at its first trial's start
        (heading for the protocol's goal, if it has one)."""
        if isinstance(self.protocol, Episodic):
            goal = self.world.goal(self.protocol.goal)
            assert goal is not None  # robot_world checked the name
            count = len(np.atleast_2d(poses))
            return self._started(self.simulator.initial_state(
                poses, goals=np.tile([goal.x, goal.y], (count, 1)), tolerance=goal.tolerance))
        return self._started(self.simulator.initial_state(poses))

    def _started(self, sim: SimState) -> PlantState:
        """The state of robots starting their first trial in ``sim``."""
        protocol, agents = self.protocol, sim.size
        state = self._fresh(sim)
        state["contacts"] = np.zeros(agents, dtype=np.int64)
        if isinstance(protocol, Episodic):
            state["trial"] = np.zeros(agents, dtype=np.int64)
        else:
            state.update(self._history(sim.poses(), protocol))
            state.update(self._trap_window(agents))
        if self.curve is not None:
            state.update(self._odometry(agents))
        return state

    def reset(self, state: PlantState, ended: NDArray[np.bool_],
              rngs: list[np.random.Generator]) -> PlantState:
        """The agents in ``ended`` at their next trial's start, from the state they ended in."""
        rows = np.flatnonzero(ended)
        if not rows.size:
            return state
        protocol = self.protocol
        if isinstance(protocol, Episodic):
            trial = state["trial"][rows] + 1
            sim = self.simulator.start_state([protocol.start_of(int(t)) for t in trial],
                                             goal=protocol.goal)
            return _scatter(state, rows, {**self._fresh(sim), "trial": trial})
        relocate = self.trapped(state)[rows] | (state["history_count"][rows] <= 1)
        poses = [self.random_pose(rngs[row]) if moved else self._restart_pose(state, row)
                 for row, moved in zip(rows.tolist(), relocate.tolist(), strict=True)]
        sim = self.simulator.initial_state(poses)
        part = {**self._fresh(sim), **self._history(sim.poses(), protocol)}
        fresh = self._trap_window(len(rows))          # forgotten at a new start, else kept
        part.update({name: np.where(relocate.reshape(-1, *[1] * (value.ndim - 1)), value,
                                    state[name][rows]) for name, value in fresh.items()})
        return _scatter(state, rows, part)

    def observe(self, state: PlantState) -> Mapping[str, FloatArray]:
        """The signals, as observed after the last step (or at the start)."""
        return {name: state[f"obs.{name}"] for name in self.signals}

    def step(self, state: PlantState, actions: Mapping[str, FloatArray]) -> PlantState:
        """One simulator step under ``actions``; the history, trapped window and odometry
        follow the robots."""
        result = self.simulator.step(self._sim_state(state), {a: actions[a] for a in ACTIONS})
        stepped = {**state, **self._fresh(result.state, result.observation)}
        stepped["collided"] = result.collided
        stepped["contacts"] = state["contacts"] + result.collided
        poses = result.state.poses()
        if "history" in state:
            stepped["history"] = np.concatenate([state["history"][:, 1:], poses[:, None]], axis=1)
            stepped["history_count"] = np.minimum(state["history_count"] + 1,
                                                  state["history"].shape[1])
        stepped.update(self._trap_step(state, poses))
        if self.curve is not None:
            stepped.update(self._account(state, poses))
        return stepped

    def failed(self, state: PlantState) -> NDArray[np.bool_]:
        """The robots whose last step collided, if the protocol's collisions ``fail``."""
        collided: NDArray[np.bool_] = state["collided"]
        return collided if self.protocol.collisions == "fail" else np.zeros_like(collided)

    def ends(self, state: PlantState) -> NDArray[np.int64]:
        """1 where a trial ends without failing: the robot is trapped (continuing) or at the
        goal (episodic); else 0."""
        if isinstance(self.protocol, Episodic):
            reached = state["obs.z"] <= state["sim.goal_tolerance"]
            return reached.astype(np.int64)
        return self.trapped(state).astype(np.int64)

    def trapped(self, state: PlantState) -> NDArray[np.bool_]:
        """Whether each robot is trapped by a declared test (:class:`~fuzzyengine.learning.
        protocol.Trapped`; never before the test's ``steps`` since its last new start)."""
        trapped = np.zeros(len(state["sim.x"]), dtype=bool)
        confined, looping = self._trap_tests()
        if confined is not None:
            ring = state["confined.ring"]
            spread = np.hypot(*(ring - ring.mean(axis=1, keepdims=True)).transpose(2, 0, 1))
            trapped |= ((state["confined.count"] >= confined.steps)
                        & (spread.max(axis=1) < confined.radius))
        if looping is not None:
            trapped |= ((state["looping.count"] >= looping.steps)
                        & (state["looping.distinct"] < looping.cells))
        return trapped

    def _trap_tests(self) -> tuple[Confined | None, Looping | None]:
        trapped = self.protocol.trapped if isinstance(self.protocol, Continuing) else None
        return (None, None) if trapped is None else (trapped.confined, trapped.looping)

    def _trap_window(self, agents: int) -> PlantState:
        """Empty windows of the trapped tests: the confined test's last positions, the
        looping test's last cells (-1: none yet) and visits per cell."""
        confined, looping = self._trap_tests()
        part: PlantState = {}
        if confined is not None:
            part["confined.ring"] = np.zeros((agents, confined.steps, 2))
            part["confined.count"] = np.zeros(agents, dtype=np.int64)
        if looping is not None:
            nx, ny = self.cell_count(looping.cell_size)
            part["looping.ring"] = np.full((agents, looping.steps), -1, dtype=np.int64)
            part["looping.visits"] = np.zeros((agents, nx * ny), dtype=np.int64)
            part["looping.distinct"] = np.zeros(agents, dtype=np.int64)
            part["looping.count"] = np.zeros(agents, dtype=np.int64)
        return part

    def _trap_step(self, state: PlantState, poses: FloatArray) -> PlantState:
        """The trapped tests' windows after the robots moved to ``poses``."""
        confined, looping = self._trap_tests()
        part: PlantState = {}
        rows = np.arange(len(poses))
        if confined is not None:
            ring, count = state["confined.ring"].copy(), state["confined.count"]
            ring[rows, count % confined.steps] = poses[:, :2]
            part["confined.ring"], part["confined.count"] = ring, count + 1
        if looping is not None:
            ring, count = state["looping.ring"].copy(), state["looping.count"]
            visits, distinct = state["looping.visits"].copy(), state["looping.distinct"].copy()
            slot, old = count % looping.steps, ring[rows, count % looping.steps]
            leaving = old >= 0
            visits[rows[leaving], old[leaving]] -= 1
            distinct -= leaving & (visits[rows, np.maximum(old, 0)] == 0)
            cell = self.cells_of(poses, looping.cell_size)
            distinct += visits[rows, cell] == 0
            visits[rows, cell] += 1
            ring[rows, slot] = cell
            part.update({"looping.ring": ring, "looping.visits": visits,
                         "looping.distinct": distinct, "looping.count": count + 1})
        return part

    def random_pose(self, rng: np.random.Generator) -> tuple[float, float, float]:
        """A pose drawn uniformly from ``rng`` until the robot's rim clears every obstacle and
        wall by the protocol's ``clearance`` (InputError if none is found)."""
        clearance = self.protocol.clearance if isinstance(self.protocol, Continuing) else 0.0
        (x0, x1), (y0, y1) = self.world.bounds.x, self.world.bounds.y
        margin = self.world.robot.radius + clearance
        for _ in range(ATTEMPTS):
            points = np.column_stack([rng.uniform(x0 + margin, x1 - margin, DRAWS),
                                      rng.uniform(y0 + margin, y1 - margin, DRAWS)])
            heading = float(rng.uniform(-math.pi, math.pi))
            free = obstacle_clearances(self.world, points).min(axis=1) >= margin
            if free.any():
                x, y = points[int(np.argmax(free))]
                return float(x), float(y), heading
        raise InputError(f"no pose in world '{self.world.name}' leaves {clearance:g} m around "
                         f"the robot ({ATTEMPTS * DRAWS} tried): lower new_start.clearance")

    def cell_count(self, size: float) -> tuple[int, int]:
        """Square cells of side ``size`` along x and y over the world's bounds."""
        (x0, x1), (y0, y1) = self.world.bounds.x, self.world.bounds.y
        return math.ceil((x1 - x0) / size - 1e-9), math.ceil((y1 - y0) / size - 1e-9)

    def cells_of(self, poses: FloatArray, size: float) -> NDArray[np.int64]:
        """The cell of side ``size`` (numbered x-major) each pose's centre is in."""
        nx, ny = self.cell_count(size)
        ix = np.minimum(np.maximum(((poses[:, 0] - self.world.bounds.x[0]) / size)
                                   .astype(np.int64), 0), nx - 1)  # np.clip, cheaper on ints
        iy = np.minimum(np.maximum(((poses[:, 1] - self.world.bounds.y[0]) / size)
                                   .astype(np.int64), 0), ny - 1)
        cells: NDArray[np.int64] = ix * ny + iy
        return cells

    def free_cells(self) -> int:
        """How many of the curve's cells the robot's centre can enter (sampled on a
        :data:`CELL_SAMPLES` grid per cell): the coverage a run could reach."""
        size = self.curve.cell_size if self.curve is not None else 1.0
        nx, ny = self.cell_count(size)
        offsets = (np.arange(CELL_SAMPLES) + 0.5) / CELL_SAMPLES * size
        ix, iy, ox, oy = np.meshgrid(np.arange(nx), np.arange(ny), offsets, offsets,
                                     indexing="ij")
        points = np.column_stack([(self.world.bounds.x[0] + ix * size + ox).ravel(),
                                  (self.world.bounds.y[0] + iy * size + oy).ravel()])
        fits = obstacle_clearances(self.world, points).min(axis=1) >= self.world.robot.radius
        return int(fits.reshape(nx * ny, -1).any(axis=1).sum())

    def _sim_state(self, state: PlantState) -> SimState:
        return SimState(**{name: state[f"sim.{name}"] for name in SIM_FIELDS})

    def _fresh(self, sim: SimState, observation: Mapping[str, FloatArray] | None = None
               ) -> PlantState:
        """The simulator's state, its observations and no collision, for ``sim.size`` robots."""
        seen = observation if observation is not None else self.simulator.observe(sim)
        part: PlantState = {f"sim.{name}": getattr(sim, name) for name in SIM_FIELDS}
        part.update({f"obs.{name}": np.asarray(seen[name]) for name in self.signals})
        part["collided"] = np.zeros(sim.size, dtype=bool)
        return part

    @staticmethod
    def _history(poses: FloatArray, protocol: Continuing) -> PlantState:
        """A fresh pose history: ``steps_back + 1`` slots, all the start pose, one valid."""
        slots = protocol.steps_back + 1
        return {"history": np.repeat(poses[:, None], slots, axis=1),
                "history_count": np.ones(len(poses), dtype=np.int64)}

    def _restart_pose(self, state: PlantState, row: int) -> tuple[float, float, float]:
        """The pose ``steps_back`` steps before the failing state (or the trial's first)."""
        protocol = self.protocol
        assert isinstance(protocol, Continuing)
        back = min(protocol.steps_back, int(state["history_count"][row]) - 1)
        x, y, theta = state["history"][row, -1 - back].tolist()
        return x, y, float(wrap_angle(np.array(theta + math.pi))) if protocol.reverse_heading \
            else theta

    def _odometry(self, agents: int) -> PlantState:
        assert self.curve is not None
        nx, ny = self.cell_count(self.curve.cell_size)
        part: PlantState = {"moves": np.zeros(agents, dtype=np.int64)}
        for window in self.curve.windows:
            part[f"travel.{window}"] = np.zeros((agents, 1))
            part[f"cells.{window}"] = np.zeros((agents, 1), dtype=np.int64)
            part[f"stamp.{window}"] = np.zeros((agents, nx * ny), dtype=np.int64)
        return part

    def _account(self, state: PlantState, poses: FloatArray) -> PlantState:
        """The odometry after every robot moved from its pose in ``state`` to ``poses``."""
        assert self.curve is not None
        moves = state["moves"] + 1
        rows = np.arange(len(moves))
        distance = np.hypot(poses[:, 0] - state["sim.x"], poses[:, 1] - state["sim.y"])
        cell = self.cells_of(poses, self.curve.cell_size)
        part: PlantState = {"moves": moves}
        for window in self.curve.windows:
            index = (moves - 1) // window
            travel = _widened(state[f"travel.{window}"], int(index.max()) + 1)
            cells = _widened(state[f"cells.{window}"], travel.shape[1])
            stamp = state[f"stamp.{window}"].copy()
            fresh = stamp[rows, cell] != index + 1
            stamp[rows, cell] = index + 1
            travel[rows, index] += distance
            cells[rows, index] += fresh
            part.update({f"travel.{window}": travel, f"cells.{window}": cells,
                         f"stamp.{window}": stamp})
        return part


def _widened(values: NDArray[Any], columns: int) -> NDArray[Any]:
    """A copy of ``values`` (N, C) with at least ``columns`` columns (doubling; new ones 0)."""
    width = values.shape[1]
    while width < columns:
        width *= 2
    return np.pad(values, ((0, 0), (0, width - values.shape[1]))) if width > values.shape[1] \
        else values.copy()


def _scatter(state: PlantState, rows: NDArray[np.int64], part: PlantState) -> PlantState:
    """A copy of ``state`` with ``part``'s arrays written at ``rows``."""
    merged = dict(state)
    for name, values in part.items():
        column = state[name].copy()
        column[rows] = values
        merged[name] = column
    return merged


def robot_world(training: BehaviourTraining, document: Document) -> TrainingWorld:
    """The world of ``training`` (its ``kind: world`` file) with a :class:`RobotPlant` running
    its protocol; ConfigError if the file is invalid or lacks a start or goal it names
    (located in ``document``, the ruleset declaring the training)."""
    protocol, path = training.protocol, training.world
    assert isinstance(protocol, Continuing | Episodic) and isinstance(path, Path), \
        "world trials run in their own world, not a robot's"
    world = load_world(path)
    check_world_names(training, document, tuple(p.name for p in world.starts),
                      tuple(g.name for g in world.goals), world.name)
    plant = RobotPlant(world, protocol, training.curve)
    limit = protocol.max_steps if isinstance(protocol, Episodic) else None
    return TrainingWorld(name=world.name, plant=plant, max_steps=limit, stop_at_max_steps=False)
