"""The obstacles of each kind of generated world, drawn from one random stream.

Each ``*_layout`` function takes the stream, the kind's parameters (as the world-family
document gives them, schema-checked: :mod:`fuzzyengine.world.family`), the bounds and the
robot's radius, and returns a :class:`Layout`: the obstacles and the regions where the start
poses and the goal are drawn, or None when this draw does not fit (the family then draws again,
a bounded number of times).  Coordinates are rounded to 0.1 mm, so a world written to YAML and
read back is the same world.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .geometry import obstacle_clearances
from .model import Bounds, Circle, Obstacle, Point, Polygon, Robot, Sensors, World

Region = tuple[float, float, float, float]
"""A rectangle (x low, y low, x high, y high) where points are drawn."""

DIGITS = 4
"""Generated coordinates are rounded to this many decimals (0.1 mm)."""

STRIP = 0.2
"""The start and goal strips of clutter and trap worlds: this share of the bounds' width on
the left (start) and on the right (goal)."""


@dataclass(frozen=True)
class Layout:
    """Generated obstacles, where starts and the goal go, how far (m) their centres must be
    from every obstacle, and what was drawn (``about``: e.g. a corridor's width and walk)."""

    obstacles: tuple[Obstacle, ...]
    start_region: Region
    goal_region: Region
    clearance: float
    about: dict[str, Any] = field(default_factory=dict)


def rounded(value: float) -> float:
    """``value`` rounded to :data:`DIGITS` decimals."""
    return round(float(value), DIGITS)


def draw(rng: np.random.Generator, interval: Sequence[float], *, whole: bool = False) -> float:
    """One value drawn uniformly from ``[low, high]`` (a whole number if ``whole``)."""
    low, high = interval
    if whole:
        return float(rng.integers(int(low), int(high) + 1))
    return rounded(rng.uniform(low, high)) if high > low else rounded(low)


def rectangle(x0: float, y0: float, x1: float, y1: float) -> Polygon:
    """An axis-aligned rectangle obstacle from its corners (rounded)."""
    a, b, c, d = rounded(x0), rounded(y0), rounded(x1), rounded(y1)
    return Polygon(((a, b), (c, b), (c, d), (a, d)), "rectangle")


def _probe(bounds: Bounds, obstacles: Sequence[Obstacle]) -> World:
    """A world of just these obstacles, to measure clearances in."""
    robot = Robot(1.0, 1.0, 1.0, 1.0)
    return World("probe", bounds, robot, Sensors((0.0,), 0.1, 0.0, 1.0), tuple(obstacles))


def clearance_of(bounds: Bounds, obstacles: Sequence[Obstacle], points: Any) -> Any:
    """Each point's distance (m) to the nearest obstacle or side of the bounds."""
    return obstacle_clearances(_probe(bounds, obstacles), np.asarray(points, float)).min(axis=1)


def place_discs(rng: np.random.Generator, params: Mapping[str, Any], bounds: Bounds,
                region: Region, around: Sequence[Obstacle] = ()) -> tuple[Circle, ...] | None:
    """``count`` discs inside ``region``, rims at least ``min_gap`` from each other, from the
    bounds' sides and from ``around``; None if they do not fit in 50 tries per disc."""
    count = int(draw(rng, params["count"], whole=True))
    gap = float(params["min_gap"])
    discs: list[Circle] = []
    for _ in range(count):
        disc = _one_disc(rng, params, gap, bounds, region, [*around, *discs])
        if disc is None:
            return None
        discs.append(disc)
    return tuple(discs)


def _one_disc(rng: np.random.Generator, params: Mapping[str, Any], gap: float, bounds: Bounds,
              region: Region, placed: Sequence[Obstacle]) -> Circle | None:
    radius = draw(rng, params["radius"])
    x0, y0, x1, y1 = region
    low = (x0 + radius, max(y0, bounds.y[0] + gap) + radius)
    high = (x1 - radius, min(y1, bounds.y[1] - gap) - radius)
    if low[0] > high[0] or low[1] > high[1]:
        return None
    centres = np.round(rng.uniform(low, high, size=(50, 2)), DIGITS)
    room = clearance_of(bounds, placed, centres) - radius
    fits = np.flatnonzero(room >= gap - 1e-12)
    return Circle((float(centres[fits[0], 0]), float(centres[fits[0], 1])), radius) if fits.size \
        else None


def _strips(bounds: Bounds) -> tuple[Region, Region, Region]:
    (x0, x1), (y0, y1) = bounds.x, bounds.y
    strip = STRIP * (x1 - x0)
    return (x0, y0, x0 + strip, y1), (x0 + strip, y0, x1 - strip, y1), (x1 - strip, y0, x1, y1)


def clutter_layout(rng: np.random.Generator, params: Mapping[str, Any], bounds: Bounds,
                   radius: float) -> Layout | None:
    """Discs in the middle 60% of the bounds, between the start and goal strips."""
    start, middle, goal = _strips(bounds)
    discs = place_discs(rng, params, bounds, middle)
    return None if discs is None else Layout(discs, start, goal, 1.5 * radius)


def trap_polygon(depth: float, width: float, wall: float, centre: Point, angle: float) -> Polygon:
    """A U of inside ``depth`` x ``width`` and wall thickness ``wall``, its outer rectangle
    centred at ``centre``, its back wall towards ``angle`` (radians) and its opening away."""
    length, half = depth + wall, width / 2 + wall
    local = ((0.0, -half), (length, -half), (length, half), (0.0, half), (0.0, width / 2),
             (depth, width / 2), (depth, -width / 2), (0.0, -width / 2))
    c, s = math.cos(angle), math.sin(angle)
    return Polygon(tuple((rounded(centre[0] + c * (u - length / 2) - s * v),
                          rounded(centre[1] + s * (u - length / 2) + c * v)) for u, v in local))


def trap_extent(params: Mapping[str, Any]) -> float:
    """The largest diameter a trap of these parameters can have (m)."""
    wall = float(params.get("wall_thickness", 0.2))
    return math.hypot(params["depth"][1] + wall, params["width"][1] + 2 * wall)


def _trap(rng: np.random.Generator, params: Mapping[str, Any],
          bounds: Bounds) -> tuple[Polygon, float]:
    """A trap drawn near the middle of the bounds, and the y of its centre."""
    depth, width = draw(rng, params["depth"]), draw(rng, params["width"])
    angle = math.radians(draw(rng, params["opening_degrees"]))
    wall = float(params.get("wall_thickness", 0.2))
    (x0, x1), (y0, y1) = bounds.x, bounds.y
    room = (1 - 2 * STRIP) * (x1 - x0) - math.hypot(depth + wall, width + 2 * wall)
    jitter = max(0.0, min(room, y1 - y0 - math.hypot(depth + wall, width + 2 * wall))) / 2
    centre = (rounded((x0 + x1) / 2 + rng.uniform(-jitter, jitter)),
              rounded((y0 + y1) / 2 + rng.uniform(-jitter, jitter)))
    return trap_polygon(depth, width, wall, centre, angle), centre[1]


def _facing(bounds: Bounds, y: float, half: float) -> tuple[Region, Region]:
    """The start and goal strips cut to ``y +- half``: the start in front of the trap's
    opening, the goal behind it."""
    start, _, goal = _strips(bounds)
    low, high = max(bounds.y[0], y - half), min(bounds.y[1], y + half)
    return (start[0], low, start[2], high), (goal[0], low, goal[2], high)


def trap_layout(rng: np.random.Generator, params: Mapping[str, Any], bounds: Bounds,
                radius: float) -> Layout | None:
    """A U near the middle, opening towards the start strip (turned by its opening angle); the
    starts and the goal within the U's largest inside width of its centre's y."""
    trap, y = _trap(rng, params, bounds)
    start, goal = _facing(bounds, y, params["width"][1] / 2)
    return Layout((trap,), start, goal, 1.5 * radius)


def mixed_layout(rng: np.random.Generator, params: Mapping[str, Any], bounds: Bounds,
                 radius: float) -> Layout | None:
    """A trap, then clutter around it (at least ``min_gap`` from it too)."""
    _, middle, _ = _strips(bounds)
    trap, y = _trap(rng, params["trap"], bounds)
    start, goal = _facing(bounds, y, params["trap"]["width"][1] / 2)
    discs = place_discs(rng, params["clutter"], bounds, middle, (trap,))
    return None if discs is None else Layout((trap, *discs), start, goal, 1.5 * radius)


def rooms_layout(rng: np.random.Generator, params: Mapping[str, Any], bounds: Bounds,
                 radius: float) -> Layout | None:
    """Rooms along x, each wall with a door offset up or down from the middle line."""
    count = int(draw(rng, params["rooms"], whole=True))
    wall = float(params.get("wall_thickness", 0.2))
    (x0, x1), (y0, y1) = bounds.x, bounds.y
    middle, span = (y0 + y1) / 2, (x1 - x0) / count
    walls: list[Obstacle] = []
    for k in range(1, count):
        door = draw(rng, params["door_width"])
        offset = draw(rng, params["door_offset"]) * (1 if rng.random() < 0.5 else -1)
        x = x0 + k * span
        low, high = middle + offset - door / 2, middle + offset + door / 2
        walls += [rectangle(x - wall / 2, y0, x + wall / 2, low),
                  rectangle(x - wall / 2, high, x + wall / 2, y1)]
    inset = wall / 2 + 1.5 * radius
    start = (x0, middle, x0 + span - inset, middle)
    goal = (x1 - span + inset, middle, x1, middle)
    return Layout(tuple(walls), start, goal, 1.5 * radius)
