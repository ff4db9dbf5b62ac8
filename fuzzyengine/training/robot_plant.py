"""The robot simulator as a learning plant: N robots in one world or several, under a declared
protocol.

:class:`RobotPlant` implements :class:`~fuzzyengine.learning.plant.EndingPlant` over
:class:`~fuzzyengine.world.simulator.Simulator`, running the two protocol kinds of
:mod:`fuzzyengine.training.protocol`:

- **continuing**: the first trial starts at a named pose or a random free one; the trial after
  a failure starts from the pose ``steps_back`` steps before the failing state (the trial's
  first pose if it is younger), heading reversed or kept; a trial that fails in its first
  state, or a trapped robot (the ending ``trapped``: its last positions, across failure
  restarts, all near their mean, or in a few cells), gets a new random free start; over
  several worlds, each agent's first world is drawn from its generator, and once it has made
  ``new_world`` steps in one, its trial ends (the ending ``new_world``) and the next starts at
  a random free pose of another, drawn likewise;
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
``looping.*``), the steps made in the current world (``world_steps``, over several worlds),
the episodic trial number, and, with a declared curve, the odometry of each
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
from ..config.source import Document, JsonPath, load_document
from ..errors import ConfigError, Diagnostic, InputError, Location
from ..learning.plant import PlantState, TrainingWorld
from ..world.build import load_world
from ..world.geometry import obstacle_clearances
from ..world.model import World
from ..world.simulator import ACTIONS, SimState, Simulator, wrap_angle
from .protocol import (
    ROOT,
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
    """N robots in ``worlds`` (the same robot, sensors and groups in each) trained under
    ``protocol`` (module docstring); several worlds only under a continuing protocol with a
    ``new_world``."""

    worlds: tuple[World, ...]
    protocol: TrialProtocol
    curve: Curve | None = None
    simulator: Simulator = field(init=False, compare=False, repr=False)
    extent: tuple[tuple[float, float], tuple[float, float]] = field(init=False, compare=False,
                                                                    repr=False)
    """The box (x0, x1), (y0, y1) around every world's bounds, which the cells cover."""

    def __post_init__(self) -> None:
        for world in self.worlds:
            if world.sensors.noise is not None:
                raise ConfigError([Diagnostic(world.sensors.loc, "E605", (
                    f"world '{world.name}' declares sensor noise, which training does not "
                    "support yet: a plant step draws no random numbers (remove "
                    "'sensors.noise')"))])
        assert len(self.worlds) == 1 or (isinstance(self.protocol, Continuing)
                                         and self.protocol.new_world is not None)
        object.__setattr__(self, "simulator", Simulator(self.worlds))
        bounds = [w.bounds for w in self.worlds]
        object.__setattr__(self, "extent", (
            (min(b.x[0] for b in bounds), max(b.x[1] for b in bounds)),
            (min(b.y[0] for b in bounds), max(b.y[1] for b in bounds))))

    @property
    def world(self) -> World:
        """The first of the worlds: the only one unless a continuing protocol's new_world moves
        agents between several."""
        return self.worlds[0]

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
            worlds = [self._first_world(rng) for rng in rngs[:agents]]
            sim = self.simulator.initial_state(
                [self.random_pose(rng, w) for rng, w in zip(rngs, worlds, strict=False)],
                world=worlds)
        return self._started(sim)

    def _first_world(self, rng: np.random.Generator) -> int:
        """An agent's first world: drawn from its generator over several (no draw for one)."""
        return int(rng.integers(len(self.worlds))) if len(self.worlds) > 1 else 0

    def _next_world(self, rng: np.random.Generator, world: int) -> int:
        """Another world than ``world``, drawn uniformly from ``rng``."""
        return (world + 1 + int(rng.integers(len(self.worlds) - 1))) % len(self.worlds)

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
            if protocol.new_world is not None:
                state["world_steps"] = np.zeros(agents, dtype=np.int64)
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
        moving = self.moving(state)[rows]
        relocate = self.trapped(state)[rows] | (state["history_count"][rows] <= 1) | moving
        worlds = state["sim.world"][rows].tolist()
        worlds = [self._next_world(rngs[row], world) if move else world
                  for row, world, move in zip(rows.tolist(), worlds, moving.tolist(),
                                              strict=True)]
        poses = [self.random_pose(rngs[row], world) if moved else self._restart_pose(state, row)
                 for row, world, moved in zip(rows.tolist(), worlds, relocate.tolist(),
                                              strict=True)]
        sim = self.simulator.initial_state(poses, world=worlds)
        part = {**self._fresh(sim), **self._history(sim.poses(), protocol)}
        if protocol.new_world is not None:
            part["world_steps"] = np.where(moving, 0, state["world_steps"][rows])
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
        if "world_steps" in state:
            stepped["world_steps"] = state["world_steps"] + 1
        if self.curve is not None:
            stepped.update(self._account(state, poses))
        return stepped

    def failed(self, state: PlantState) -> NDArray[np.bool_]:
        """The robots whose last step collided, if the protocol's collisions ``fail``."""
        collided: NDArray[np.bool_] = state["collided"]
        return collided if self.protocol.collisions == "fail" else np.zeros_like(collided)

    def ends(self, state: PlantState) -> NDArray[np.int64]:
        """Where a trial ends without failing, the number of its ending in :attr:`endings`
        (from 1): the robot is trapped or due in a new world (continuing), or at the goal
        (episodic); else 0."""
        if isinstance(self.protocol, Episodic):
            reached = state["obs.z"] <= state["sim.goal_tolerance"]
            return reached.astype(np.int64)
        endings = self.protocol.endings
        ending = np.zeros(len(state["sim.x"]), dtype=np.int64)
        if "new_world" in endings:
            ending[self.moving(state)] = endings.index("new_world") + 1
        if "trapped" in endings:   # trapped first: a trapped robot also gets a new start
            ending[self.trapped(state)] = endings.index("trapped") + 1
        return ending

    def moving(self, state: PlantState) -> NDArray[np.bool_]:
        """Whether each robot has made the protocol's ``new_world`` steps in its world."""
        limit = self.protocol.new_world if isinstance(self.protocol, Continuing) else None
        if limit is None:
            return np.zeros(len(state["sim.x"]), dtype=bool)
        moving: NDArray[np.bool_] = state["world_steps"] >= limit
        return moving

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

    def random_pose(self, rng: np.random.Generator, world: int = 0
                    ) -> tuple[float, float, float]:
        """A pose in world ``world`` drawn uniformly from ``rng`` until the robot's rim clears
        every obstacle and wall by the protocol's ``clearance`` (InputError if none is found)."""
        clearance = self.protocol.clearance if isinstance(self.protocol, Continuing) else 0.0
        chosen = self.worlds[world]
        (x0, x1), (y0, y1) = chosen.bounds.x, chosen.bounds.y
        margin = chosen.robot.radius + clearance
        for _ in range(ATTEMPTS):
            points = np.column_stack([rng.uniform(x0 + margin, x1 - margin, DRAWS),
                                      rng.uniform(y0 + margin, y1 - margin, DRAWS)])
            heading = float(rng.uniform(-math.pi, math.pi))
            free = obstacle_clearances(chosen, points).min(axis=1) >= margin
            if free.any():
                x, y = points[int(np.argmax(free))]
                return float(x), float(y), heading
        raise InputError(f"no pose in world '{chosen.name}' leaves {clearance:g} m around "
                         f"the robot ({ATTEMPTS * DRAWS} tried): lower new_start.clearance")

    def cell_count(self, size: float) -> tuple[int, int]:
        """Square cells of side ``size`` along x and y over the worlds' bounds."""
        (x0, x1), (y0, y1) = self.extent
        return math.ceil((x1 - x0) / size - 1e-9), math.ceil((y1 - y0) / size - 1e-9)

    def cells_of(self, poses: FloatArray, size: float) -> NDArray[np.int64]:
        """The cell of side ``size`` (numbered x-major) each pose's centre is in."""
        nx, ny = self.cell_count(size)
        (x0, _), (y0, _) = self.extent
        ix = np.minimum(np.maximum(((poses[:, 0] - x0) / size)
                                   .astype(np.int64), 0), nx - 1)  # np.clip, cheaper on ints
        iy = np.minimum(np.maximum(((poses[:, 1] - y0) / size)
                                   .astype(np.int64), 0), ny - 1)
        cells: NDArray[np.int64] = ix * ny + iy
        return cells

    def free_cells(self) -> int:
        """How many of the curve's cells the robot's centre can enter (sampled on a
        :data:`CELL_SAMPLES` grid per cell): the coverage a run could reach; over several
        worlds, the mean over them, rounded."""
        size = self.curve.cell_size if self.curve is not None else 1.0
        nx, ny = self.cell_count(size)
        (x0, _), (y0, _) = self.extent
        offsets = (np.arange(CELL_SAMPLES) + 0.5) / CELL_SAMPLES * size
        ix, iy, ox, oy = np.meshgrid(np.arange(nx), np.arange(ny), offsets, offsets,
                                     indexing="ij")
        points = np.column_stack([(x0 + ix * size + ox).ravel(), (y0 + iy * size + oy).ravel()])
        counts = []
        for world in self.worlds:
            (wx0, wx1), (wy0, wy1) = world.bounds.x, world.bounds.y
            inside = ((points[:, 0] >= wx0) & (points[:, 0] <= wx1)
                      & (points[:, 1] >= wy0) & (points[:, 1] <= wy1))
            fits = inside & (obstacle_clearances(world, points).min(axis=1) >= world.robot.radius)
            counts.append(int(fits.reshape(nx * ny, -1).any(axis=1).sum()))
        return round(sum(counts) / len(counts))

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
    """The world or worlds of ``training`` (``kind: world`` files; ``kind: world_family``
    files give every world they generate) with a :class:`RobotPlant` running its protocol;
    ConfigError if a file is invalid or of another kind, if the worlds declare different
    robots, sensors or groups, or if the world lacks a start or goal the protocol names
    (located in ``document``, the ruleset declaring the training)."""
    protocol, place = training.protocol, training.world
    assert isinstance(protocol, Continuing | Episodic) and isinstance(place, Path | tuple), \
        "world trials run in their own world, not a robot's"
    if isinstance(place, Path):
        worlds: tuple[World, ...] = (load_world(place),)
        check_world_names(training, document, tuple(p.name for p in worlds[0].starts),
                          tuple(g.name for g in worlds[0].goals), worlds[0].name)
        name = worlds[0].name
    else:
        where = (*ROOT, training.behaviour, "world")
        found = [(w, document.locate((*where, k))) for k, path in enumerate(place)
                 for w in _worlds_in(path, document, (*where, k))]
        _check_alike(found)
        worlds = tuple(w for w, _ in found)
        if len(worlds) < 2:
            raise ConfigError([document.diagnostic(where, "E524", (
                f"the list gives {len(worlds)} world: 'new_world' moves an agent to another, "
                "so it needs two or more"))])
        name = f"{len(worlds)} worlds of " + ", ".join(p.stem for p in place)
    plant = RobotPlant(worlds, protocol, training.curve)
    limit = protocol.max_steps if isinstance(protocol, Episodic) else None
    return TrainingWorld(name=name, plant=plant, max_steps=limit, stop_at_max_steps=False)


def _worlds_in(path: Path, document: Document, where: JsonPath) -> tuple[World, ...]:
    """The world of a world file, or every world a world-family file generates; ConfigError
    E524 at ``where`` for another kind (the file's own problems located in it)."""
    from ..world.family import generate, load_family

    kind = load_document(path).data.get("kind") if path.is_file() else "world"
    if kind == "world_family":
        return tuple(generated.world for generated in generate(load_family(path)))
    if kind != "world":
        raise ConfigError([document.diagnostic(where, "E524", (
            f"{path.name} is a '{kind}' document: a training world is a 'world' or a "
            "'world_family' file"))])
    return (load_world(path),)


def _check_alike(found: list[tuple[World, Location]]) -> None:
    """E524 unless every world declares the first one's robot, sensors and sensor groups (the
    simulator steps them together and the behaviour reads the same signals), located at the
    entry of the list that gave the first that does not."""
    first = found[0][0]
    for world, loc in found[1:]:
        if (world.robot, world.sensors, world.groups) != (first.robot, first.sensors,
                                                          first.groups):
            raise ConfigError([Diagnostic(loc, "E524", (
                f"world '{world.name}' declares another robot, sensors or sensor groups than "
                f"'{first.name}': the worlds of one training share them"))])
