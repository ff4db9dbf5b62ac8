"""The batched robot simulator: explicit state in, state and observations out.

N robots, in the same world or in different worlds (sharing one robot and sensor
declaration), step together as arrays.  Each step, per robot:

1. the action (v, Δθ) is clipped to the robot's limits (reported in ``clipped``);
2. the move is a straight segment: along θ + Δθ for ``turn_then_move`` (the paper's
   incremental steering angle), along the arc's chord θ + Δθ/2 for ``unicycle``;
3. the swept disc (a capsule) is tested against every nearby primitive for the first contact
   (:mod:`fuzzyengine.world.collision`); the robot stops there (less 1 nm), so it never
   passes through a thin wall, however fast it goes.  The state's ``clearance`` is the exact
   broad phase: a robot whose rim is farther from every obstacle than its step is long cannot
   touch one, and when that holds for the whole batch the test is skipped;
4. the heading becomes θ + Δθ, wrapped into (−π, π];
5. the sensors read at the new pose (:mod:`fuzzyengine.world.sensors`), and the observations
   are formed: each sensor group R + min δ (eq. 2), the goal distance ``z`` = ‖X_g − X‖, the
   heading error ``psi`` = the goal's bearing minus the heading in (−π, π] (positive: the goal
   is to the left, where a positive Δθ turns), and the raw ``readings`` (N, sensors).

Randomness (sensor noise) only comes from the generator passed in; one generator serves the
whole batch.  Nothing here needs gymnasium (see :mod:`fuzzyengine.world.env`).

One robot (what a training loop or ``fuzzyengine run`` steps) takes a twin path on Python
floats, as numpy's cost per call dwarfs the arithmetic at N = 1: the same floating-point
operations in the same order, so the same values bit for bit (tests/test_world_single.py).
The state and step types are :mod:`fuzzyengine.world.sim_state`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from operator import itemgetter

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..arrays import FloatArray
from ..errors import InputError
from .collision import first_contact, first_contact_one
from .geometry import Scene, cell_rows, compile_scene, obstacle_clearances
from .model import Robot, Sensors, World
from .sensors import beam_matrix, beam_rows, sense_circles, sense_one, sense_segments
from .sim_state import (
    ACTIONS,
    Observation,
    SimState,
    Step,
    action_error,
    per_robot,
    wrap_angle,
    wrap_one,
)

__all__ = ["ACTIONS", "BACK_OFF", "SimState", "Simulator", "Step", "wrap_angle"]

BACK_OFF = 1e-9
"""How far (m) before first contact a colliding robot stops, so it never overlaps."""


class Simulator:
    """A compiled batch of worlds; every method is a pure function of its arguments."""

    def __init__(self, worlds: World | Sequence[World]) -> None:
        self.worlds: tuple[World, ...] = (worlds,) if isinstance(worlds, World) else tuple(worlds)
        if not self.worlds:
            raise ValueError("a Simulator needs at least one world")
        first = self.worlds[0]
        for world in self.worlds[1:]:
            if (world.robot, world.sensors, world.groups) != (first.robot, first.sensors,
                                                               first.groups):
                raise ValueError(f"world '{world.name}' declares another robot, sensors or "
                                 f"sensor groups than '{first.name}': worlds stepped together "
                                 "must share them")
        self.robot: Robot = first.robot
        self.sensors: Sensors = first.sensors
        self.scene: Scene = compile_scene(self.worlds)
        self._beams = beam_matrix(self.sensors)
        self._beam_rows = beam_rows(self.sensors, self._beams)
        self._per_cell = 1.0 / self.scene.cell_size
        self._action_low = np.array([self.robot.min_speed, -self.robot.max_turn])
        self._action_high = np.array([self.robot.top_speed, self.robot.max_turn])
        members = np.full((len(first.groups), self.sensors.count, 1), np.inf)
        for g, group in enumerate(first.groups):
            members[g, [j - 1 for j in group.sensors]] = self.robot.radius
        self._group_offsets = members  # group g: min over j of (δ_j + this) = R + min δ_j
        self.group_names = tuple(g.name for g in first.groups)
        # each world's grid origin, cells along y and first cell, as plain numbers (a gather
        # less per step); for one robot's step, each cell's rows (without noise, the far-away
        # padding cannot change a reading), each suit's readings as a tuple (a sensor named
        # twice, so that a one-sensor suit gives a tuple too) and the observations' order
        self._grids = [(x, y, int(ny), int(base))
                       for x, y, ny, _, base in self.scene.grid.T.tolist()]
        self._cell_segments, self._cell_circles = cell_rows(
            self.scene, padded=self.sensors.noise is not None)
        self._last_cell = self.scene.segment_cells.shape[1] - 1
        self._suits = [itemgetter(*(j - 1 for j in g.sensors), g.sensors[0] - 1)
                       for g in first.groups]
        self._names = tuple(enumerate((*self.group_names, "z", "psi")))

    @property
    def default_seed(self) -> int:
        """The seed to use when the caller gives none: the sensors' declared noise seed, or 0
        for ideal sensors."""
        return self.sensors.noise.seed if self.sensors.noise is not None else 0

    def rng(self, seed: int | None = None) -> np.random.Generator:
        """The one generator for a run: ``numpy.random.default_rng(seed)``, with
        :attr:`default_seed` when ``seed`` is None (never the clock)."""
        return np.random.default_rng(self.default_seed if seed is None else seed)

    @property
    def observation_names(self) -> tuple[str, ...]:
        """The observation names: sensor groups, then ``z``, ``psi``, ``readings``."""
        return self.worlds[0].observation_names

    def initial_state(self, poses: ArrayLike, *, world: ArrayLike = 0,
                      goals: ArrayLike | None = None,
                      tolerance: ArrayLike | None = None) -> SimState:
        """N robots at ``poses`` (N, 3: x, y, θ in radians) in worlds ``world`` (an index or
        (N,)), heading for ``goals`` (N, 2; None: no goal) reached within ``tolerance``.

        Raises InputError if a robot's disc leaves the bounds or overlaps an obstacle.
        """
        pose = np.array(poses, float)
        pose = pose[None] if pose.ndim == 1 else pose
        if pose.ndim != 2 or pose.shape[1] != 3:
            raise InputError(f"poses must be an (N, 3) array of x, y, theta; found shape "
                             f"{np.shape(poses)}")
        count = pose.shape[0]
        index = per_robot(world, (count,), "world", np.intp)
        if index.min(initial=0) < 0 or index.max(initial=0) >= len(self.worlds):
            raise InputError(f"world indices must be in 0..{len(self.worlds) - 1}")
        clearance = self._check_poses(pose, index)
        if goals is None:
            target, tol = np.full((count, 2), np.nan), np.full(count, np.nan)
        elif tolerance is None:
            raise InputError("goals need a tolerance (the distance at which one is reached)")
        else:
            target = per_robot(goals, (count, 2), "goals", np.float64)
            tol = per_robot(tolerance, (count,), "tolerance", np.float64)
        return SimState(pose[:, 0].copy(), pose[:, 1].copy(), wrap_angle(pose[:, 2]), index,
                        target[:, 0], target[:, 1], tol, np.zeros(count, np.int64), clearance)

    def start_state(self, starts: str | Sequence[str], *, goal: str | None = None,
                    world: int = 0) -> SimState:
        """Robots at the named start poses of world ``world``, heading for its goal ``goal``."""
        chosen = self.worlds[world]
        names = [starts] if isinstance(starts, str) else list(starts)
        poses = []
        for name in names:
            pose = chosen.start(name)
            if pose is None:
                known = ", ".join(p.name for p in chosen.starts) or "none"
                raise InputError(f"world '{chosen.name}' has no start pose '{name}' "
                                 f"(it has: {known})")
            poses.append((pose.x, pose.y, pose.heading))
        if goal is None:
            return self.initial_state(poses, world=world)
        target = chosen.goal(goal)
        if target is None:
            known = ", ".join(g.name for g in chosen.goals) or "none"
            raise InputError(f"world '{chosen.name}' has no goal '{goal}' (it has: {known})")
        return self.initial_state(poses, world=world, goals=(target.x, target.y),
                                  tolerance=target.tolerance)

    def _check_poses(self, pose: FloatArray, index: NDArray[np.intp]) -> FloatArray:
        """The rim clearance of each pose (N,); InputError if a disc does not fit."""
        radius = self.robot.radius
        clearance = np.full(pose.shape[0], -np.inf)
        for w, world in enumerate(self.worlds):
            rows = np.flatnonzero(index == w)
            if rows.size:
                clearance[rows] = obstacle_clearances(world, pose[rows, :2]).min(axis=1) - radius
        bad = np.flatnonzero(~(clearance >= 0.0))
        if bad.size:
            listed = ", ".join(map(str, bad[:10])) + (", ..." if bad.size > 10 else "")
            raise InputError(f"robots {listed}: the robot's disc (radius {radius:g} m) must lie "
                             "inside the bounds and clear of every obstacle (finite poses)")
        clipped: FloatArray = np.minimum(clearance, self.sensors.max_range)
        return clipped

    def observe(self, state: SimState, rng: np.random.Generator | None = None) -> Observation:
        """The observations at ``state`` (noise drawn from ``rng`` if the sensors declare it)."""
        if state.size == 1:
            x, y = state.x.item(), state.y.item()
            return self._sense_one(self._cell(x, y, state.world.item()), x, y,
                                   state.theta.item(), state, rng)[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            return self._sense(*self._gather(state), state.x, state.y, state.theta, state,
                               rng)[0]

    def step(self, state: SimState, action: ArrayLike | Mapping[str, ArrayLike],
             rng: np.random.Generator | None = None) -> Step:
        """Advance every robot one time step under ``action`` ((N, 2): v, Δθ; or a mapping
        with keys ``v`` and ``dtheta``); noise is drawn from ``rng`` if the sensors declare it."""
        if state.size == 1:
            return self._step_one(state, action, rng)
        v, turn, clipped = self._clip(action, state.size)
        with np.errstate(divide="ignore", invalid="ignore"):
            return self._advance(state, v, turn, clipped, rng)

    def _advance(self, state: SimState, v: FloatArray, turn: FloatArray, clipped: NDArray[np.bool_],
                 rng: np.random.Generator | None) -> Step:
        robot = self.robot
        if robot.kinematics == "unicycle":
            direction = state.theta + 0.5 * turn
            length = v * robot.time_step * np.sinc(turn / (2 * math.pi))
        else:
            direction = state.theta + turn
            length = v * robot.time_step
        mx, my = length * np.cos(direction), length * np.sin(direction)
        segments, circles = self._gather(state)
        travel = np.abs(length)
        if (state.clearance > travel).all():
            collided = np.zeros(state.size, bool)
            x, y = state.x + mx, state.y + my
        else:
            tau = first_contact(segments, circles, state.x, state.y, mx, my, robot.radius)
            collided = tau <= 1.0
            fraction = np.where(collided, np.maximum(tau - BACK_OFF / travel, 0.0), 1.0)
            x, y = state.x + fraction * mx, state.y + fraction * my
        theta = wrap_angle(state.theta + turn)
        observation, clearance = self._sense(segments, circles, x, y, theta, state, rng)
        moved = SimState(x, y, theta, state.world, state.goal_x, state.goal_y,
                         state.goal_tolerance, state.steps + 1, clearance)
        reached = observation["z"] <= moved.goal_tolerance
        return Step(moved, observation, collided, reached, clipped, clearance)

    def _step_one(self, state: SimState, action: ArrayLike | Mapping[str, ArrayLike],
                  rng: np.random.Generator | None) -> Step:
        """:meth:`step` for one robot, on Python floats where numpy's cost per call would
        dominate: the same operations in the same order as :meth:`_advance`, so the same
        values (numpy for the transcendental functions, whose results may differ from
        :mod:`math`'s)."""
        raw = self._actions(action, 1)
        clipped = np.minimum(np.maximum(raw, self._action_low), self._action_high)
        (v, turn), given = clipped.tolist()[0], raw.tolist()[0]
        if not (math.isfinite(given[0]) and math.isfinite(given[1])):
            raise action_error(raw.shape, 1)
        robot = self.robot
        x0, y0, theta0 = state.x.item(), state.y.item(), state.theta.item()
        if robot.kinematics == "unicycle":
            direction = theta0 + 0.5 * turn
            length = v * robot.time_step * float(np.sinc(turn / (2 * math.pi)))
        else:
            direction, length = theta0 + turn, v * robot.time_step
        mx, my = length * float(np.cos(direction)), length * float(np.sin(direction))
        cell = self._cell(x0, y0, state.world.item())
        travel = abs(length)
        collided = False
        if state.clearance.item() > travel:
            x, y = x0 + mx, y0 + my
        else:
            tau = first_contact_one(self._cell_segments[cell], self._cell_circles[cell], x0, y0,
                                    mx, my, robot.radius)
            collided = tau <= 1.0
            fraction = max(tau - BACK_OFF / travel, 0.0) if collided else 1.0
            x, y = x0 + fraction * mx, y0 + fraction * my
        theta = wrap_one(theta0 + turn)
        observation, clearance = self._sense_one(cell, x, y, theta, state, rng)
        moved = SimState(np.array([x]), np.array([y]), np.array([theta]), state.world,
                         state.goal_x, state.goal_y, state.goal_tolerance,
                         np.array([state.steps.item() + 1], np.int64), np.array([clearance]))
        return Step(moved, observation, np.array([collided]),
                    observation["z"] <= moved.goal_tolerance,
                    np.array([v != given[0] or turn != given[1]]), moved.clearance)

    def _actions(self, action: ArrayLike | Mapping[str, ArrayLike], count: int) -> FloatArray:
        """``action`` as a (count, 2) array; InputError if it has another shape."""
        raw: FloatArray
        if isinstance(action, Mapping):
            raw = np.stack([np.broadcast_to(np.asarray(action[name], float), (count,))
                            for name in ACTIONS], axis=1)
        else:
            raw = np.asarray(action, float)
        if raw.shape != (count, 2):
            raise action_error(raw.shape, count)
        return raw

    def _clip(self, action: ArrayLike | Mapping[str, ArrayLike],
              count: int) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
        raw = self._actions(action, count)
        if not np.isfinite(raw).all():
            raise action_error(raw.shape, count)
        clipped = np.minimum(np.maximum(raw, self._action_low), self._action_high)
        return clipped[:, 0], clipped[:, 1], (clipped != raw).any(axis=1)

    def _gather(self, state: SimState) -> tuple[FloatArray, FloatArray | None]:
        """The segment (fields, K_s, N) and circle (fields, K_c, N; None if no circle is
        near any robot) columns listed in each robot's grid cell."""
        scene = self.scene
        grid = self._grids[0] if len(self.worlds) == 1 else scene.grid[[0, 1, 2, 4]][:, state.world]
        ix = ((state.x - grid[0]) * self._per_cell).astype(np.intp)
        iy = ((state.y - grid[1]) * self._per_cell).astype(np.intp)
        cell = (ix * grid[2] + (iy + grid[3])).astype(np.intp, copy=False)
        segments = np.take(scene.cell_segments, cell, axis=2, mode="clip")
        if not np.take(scene.cell_has_circles, cell, mode="clip").any():
            return segments, None
        return segments, np.take(scene.cell_circles, cell, axis=2, mode="clip")

    def _cell(self, x: float, y: float, world: int) -> int:
        """The grid cell of one robot at (x, y) in world ``world`` (as :meth:`_gather`)."""
        x0, y0, ny, first = self._grids[world]
        ix, iy = int((x - x0) * self._per_cell), int((y - y0) * self._per_cell)
        return int(min(max(ix * ny + (iy + first), 0), self._last_cell))

    def _sense_one(self, cell: int, x: float, y: float, theta: float, goals: SimState,
                   rng: np.random.Generator | None) -> tuple[Observation, float]:
        """:meth:`_sense` for one robot, from the rows of grid cell ``cell``."""
        sensors, radius = self.sensors, self.robot.radius
        noise = sensors.noise
        centre, nearest = sense_one(self._cell_segments[cell], self._cell_circles[cell],
                                    self._beam_rows, x, y, theta, radius,
                                    sensors.max_range if noise is None else math.inf)
        low, high = sensors.min_range, sensors.max_range
        if noise is None:
            readings = [low if (r := value - radius) < low else (min(r, high))
                        for value in centre]
        else:
            draws = (noise.sigma * self._draw(rng, (sensors.count,))).tolist()
            readings = [low if (r := value - radius + draw) < low else (min(r, high))
                        for value, draw in zip(centre, draws, strict=True)]
        # min over a suit of (reading + R) is (min of its readings) + R: rounding is monotone
        groups = [min(pick(readings)) + radius for pick in self._suits]
        dx, dy = goals.goal_x.item() - x, goals.goal_y.item() - y
        values = np.array([*groups, float(np.hypot(dx, dy)),
                           wrap_one(float(np.arctan2(dy, dx)) - theta), *readings])
        observation: Observation = {name: values[k:k + 1] for k, name in self._names}
        observation["readings"] = values[None, len(self._names):]
        nearest -= radius
        return observation, min(high, nearest)

    def _sense(self, segments: FloatArray, circles: FloatArray | None, x: FloatArray,
               y: FloatArray, theta: FloatArray, goals: SimState,
               rng: np.random.Generator | None) -> tuple[Observation, FloatArray]:
        """Observations and rim clearance at pose (x, y, θ) from the gathered primitives
        (the goals from ``goals``)."""
        sensors, radius = self.sensors, self.robot.radius
        beams, nearest = sense_segments(self._beams, segments, x, y, theta)
        centre, nearest = np.sqrt(beams), np.sqrt(nearest)
        if circles is not None:
            beams, closest = sense_circles(self._beams, circles, x, y, theta)
            centre, nearest = np.minimum(centre, beams), np.minimum(nearest, closest)
        readings = centre - radius
        if sensors.noise is not None:
            readings = readings + sensors.noise.sigma * self._draw(rng, readings.shape)
        readings = np.minimum(np.maximum(readings, sensors.min_range), sensors.max_range)
        groups = (readings + self._group_offsets).min(axis=1)
        dx, dy = goals.goal_x - x, goals.goal_y - y
        observation: Observation = dict(zip(self.group_names, groups, strict=True))
        observation["z"] = np.hypot(dx, dy)
        observation["psi"] = wrap_angle(np.arctan2(dy, dx) - theta)
        observation["readings"] = readings.T
        return observation, np.minimum(nearest - radius, sensors.max_range)

    @staticmethod
    def _draw(rng: np.random.Generator | None, shape: tuple[int, ...]) -> FloatArray:
        """Standard normal noise of ``shape`` from ``rng``; InputError if there is none."""
        if rng is None:
            raise InputError("the sensors declare noise: pass rng (a numpy Generator, e.g. "
                             "numpy.random.default_rng(seed))")
        return rng.standard_normal(shape)
