"""The frozen model of a world: bounds, obstacles, named poses and goals, the robot, its sensors.

Built from a validated ``kind: world`` document by :mod:`fuzzyengine.world.build`; compiled into
read-only arrays by :mod:`fuzzyengine.world.geometry`.  Lengths are in metres and angles in
radians (the file gives degrees).  Every rectangle is kept as the :class:`Polygon` of its four
corners (``shape`` says what was declared), so the rest of the package knows three kinds of
obstacle: circles, closed polygons and open wall polylines.  No numpy, no randomness.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import Location, located

Point = tuple[float, float]

KINEMATICS = ("turn_then_move", "unicycle")
"""``turn_then_move``: heading += Δθ, then move v·Δt along the new heading (the paper's actions:
an incremental steering angle, then a straight move; the swept disc of a step is then exactly a
capsule).  ``unicycle``: constant v and turn rate Δθ/Δt over the step; the robot ends on the
exact arc, and the swept test runs along the arc's chord (off by at most v·Δt·|Δθ|/8)."""

OBSERVATION_NAMES = ("z", "psi", "readings")
"""Observation names the simulator always gives (sensor groups may not take them); their long
forms are in :data:`SIGNAL_MEANINGS`."""

SIGNAL_MEANINGS = {
    "z": "goal distance: from the robot's centre to the goal (m)",
    "psi": "goal bearing: the goal's direction minus the heading, in (-pi, pi] "
           "(rad; positive: the goal is to the left)",
    "readings": "the raw beam readings delta_j, one column per sensor (m)",
    "v": "speed: the distance a step moves, per second (m/s)",
    "dtheta": "turn: the incremental steering angle of one step (rad; positive: left)",
}
"""The long form of each short name the simulator observes (:data:`OBSERVATION_NAMES`) or takes
as an action (:data:`fuzzyengine.world.sim_state.ACTIONS`); the short names are the paper's
symbols (z, psi, v and its incremental steering angle), which rulesets and selectors read."""


@dataclass(frozen=True)
class Bounds:
    """The world's rectangle ``x[0] <= x <= x[1]``, ``y[0] <= y <= y[1]``; its sides are walls."""

    x: tuple[float, float]
    y: tuple[float, float]
    loc: Location = located()

    def corners(self) -> tuple[Point, Point, Point, Point]:
        """The four corners, counter-clockwise from (x low, y low)."""
        (x0, x1), (y0, y1) = self.x, self.y
        return (x0, y0), (x1, y0), (x1, y1), (x0, y1)

    def contains(self, point: Point, margin: float = 0.0) -> bool:
        """Whether ``point`` is inside, at least ``margin`` from every side."""
        return (self.x[0] + margin <= point[0] <= self.x[1] - margin
                and self.y[0] + margin <= point[1] <= self.y[1] - margin)


@dataclass(frozen=True)
class Circle:
    """A disc obstacle."""

    centre: Point
    radius: float
    name: str = ""
    loc: Location = located()


@dataclass(frozen=True)
class Polygon:
    """A closed, simple polygon obstacle (its inside is solid).

    ``shape`` is what the file declared: ``polygon``, ``rectangle`` (axis-aligned, from its
    ``min`` and ``max`` corners) or ``rotated_rectangle`` (centre, size, angle).
    """

    vertices: tuple[Point, ...]
    shape: str = "polygon"
    name: str = ""
    loc: Location = located()


@dataclass(frozen=True)
class Wall:
    """An open polyline of zero thickness (a thin wall): solid only along its segments."""

    points: tuple[Point, ...]
    name: str = ""
    loc: Location = located()


Obstacle = Circle | Polygon | Wall


@dataclass(frozen=True)
class Pose:
    """A named start pose: position and heading (radians, counter-clockwise from +x)."""

    name: str
    x: float
    y: float
    heading: float
    loc: Location = located()


@dataclass(frozen=True)
class Goal:
    """A named goal point; the robot has reached it when its centre is within ``tolerance``."""

    name: str
    x: float
    y: float
    tolerance: float
    loc: Location = located()


@dataclass(frozen=True)
class Robot:
    """A disc robot: radius, speed and turn limits, kinematics and time step.

    Actions are (v, Δθ) per step; the simulator clips v to ``[min_speed, top_speed]`` and Δθ to
    ``±max_turn`` and reports which actions it clipped.
    """

    radius: float
    top_speed: float
    max_turn: float
    time_step: float
    kinematics: str = "turn_then_move"
    reverse: bool = False
    loc: Location = located()

    @property
    def min_speed(self) -> float:
        """The lowest speed: ``-top_speed`` if the robot may reverse, else 0."""
        return -self.top_speed if self.reverse else 0.0


@dataclass(frozen=True)
class Noise:
    """Additive Gaussian noise of standard deviation ``sigma`` (m) on every reading, before
    clipping; ``seed`` is the default seed of the generator when the caller gives none."""

    sigma: float
    seed: int
    model: str = "gaussian"
    loc: Location = located()


@dataclass(frozen=True)
class Sensors:
    """Range sensors at the robot's centre, sensor j (1-based) pointing ``angles[j-1]`` from the
    heading (negative to the right).

    A reading is the distance from the robot's rim to the nearest obstacle point inside the
    sensor's beam (a sector of ``beam_width`` about its axis), clipped to
    ``[min_range, max_range]`` (the paper's δ_j, section II).
    """

    angles: tuple[float, ...]
    beam_width: float
    min_range: float
    max_range: float
    noise: Noise | None = None
    loc: Location = located()

    @property
    def count(self) -> int:
        """The number of sensors."""
        return len(self.angles)


@dataclass(frozen=True)
class SensorGroup:
    """A named group of sensors (1-based numbers); it reports R + the minimum of their readings
    (the paper's sensor suits, eq. 2: d_i = R + min δ_j)."""

    name: str
    sensors: tuple[int, ...]
    description: str = ""
    loc: Location = located()


@dataclass(frozen=True)
class World:
    """A whole world file."""

    name: str
    bounds: Bounds
    robot: Robot
    sensors: Sensors
    obstacles: tuple[Obstacle, ...] = ()
    starts: tuple[Pose, ...] = ()
    goals: tuple[Goal, ...] = ()
    groups: tuple[SensorGroup, ...] = ()
    description: str = ""
    path: str = ""
    loc: Location = located()

    def start(self, name: str) -> Pose | None:
        """The start pose called ``name``, or None."""
        return next((p for p in self.starts if p.name == name), None)

    def goal(self, name: str) -> Goal | None:
        """The goal called ``name``, or None."""
        return next((g for g in self.goals if g.name == name), None)

    @property
    def observation_names(self) -> tuple[str, ...]:
        """Names the simulator observes: the sensor groups, then ``z``, ``psi``, ``readings``."""
        return (*(g.name for g in self.groups), *OBSERVATION_NAMES)
