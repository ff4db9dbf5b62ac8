"""Semantic checks of a built world: the geometry a schema cannot see.

Errors (E6xx, docs/design.md): degenerate obstacles (zero-length edges, zero-area or
self-intersecting polygons), obstacles wholly outside the bounds, start poses whose robot disc
leaves the bounds or overlaps an obstacle, goals outside the bounds or inside an obstacle.
Warnings: goals the robot's centre cannot reach (closer than R to an obstacle), sensors in no
group, sensor groups that share sensors.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray
from ..errors import Diagnostic, Location
from ..limits import MAX_POLYGON_PAIRS
from .geometry import obstacle_clearances
from .model import Circle, Obstacle, Point, Polygon, World

_EPSILON = 1e-9
"""Lengths and areas below this (m, m²) count as zero."""


def _describe(index: int, obstacle: Obstacle) -> str:
    shape = obstacle.shape if isinstance(obstacle, Polygon) else type(obstacle).__name__.lower()
    named = f" '{obstacle.name}'" if obstacle.name else ""
    return f"obstacles[{index}] ({shape}{named})"


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _on_segment(p: Point, a: Point, b: Point) -> bool:
    return (min(a[0], b[0]) - _EPSILON <= p[0] <= max(a[0], b[0]) + _EPSILON
            and min(a[1], b[1]) - _EPSILON <= p[1] <= max(a[1], b[1]) + _EPSILON)


def segments_intersect(a: Point, b: Point, c: Point, d: Point) -> bool:
    """Whether the closed segments ab and cd share a point (touching counts)."""
    d1, d2, d3, d4 = _cross(c, d, a), _cross(c, d, b), _cross(a, b, c), _cross(a, b, d)
    if ((d1 > _EPSILON and d2 < -_EPSILON) or (d1 < -_EPSILON and d2 > _EPSILON)) and \
            ((d3 > _EPSILON and d4 < -_EPSILON) or (d3 < -_EPSILON and d4 > _EPSILON)):
        return True
    return any(abs(value) <= _EPSILON and _on_segment(p, s, e) for value, p, s, e in
               ((d1, a, c, d), (d2, b, c, d), (d3, c, a, b), (d4, d, a, b)))


def _crossing_edges(vertices: Sequence[Point], sweep: _Sweep) -> tuple[int, int] | None:
    """The first pair of edges (1-based, edge i runs from vertex i to i+1) of a closed polygon
    that meet other than at a shared vertex, or None if the polygon is simple.

    Adjacent edges are tested in turn; the others only where their boxes (grown by
    ``_EPSILON``, inside which :func:`segments_intersect` reads "touching") overlap, found by
    ``sweep`` along one axis: about n log n for an ordinary polygon, where testing every pair
    was n^2 / 2 (91 s for 8,000 vertices)."""
    n = len(vertices)
    found = [(i + 1, i + 2) for i in range(n - 1)
             if _folds_back(vertices[i + 1], vertices[i], vertices[(i + 2) % n])]
    if n > 2 and _folds_back(vertices[0], vertices[1], vertices[-1]):
        found.append((1, n))
    crossing = sweep.first_crossing()
    if crossing is not None:
        found.append((crossing[0] + 1, crossing[1] + 1))
    return min(found, default=None)


def _folds_back(shared: Point, far_i: Point, far_j: Point) -> bool:
    """Whether two edges from ``shared`` overlap: adjacent edges cross only that way."""
    return abs(_cross(shared, far_i, far_j)) <= _EPSILON and \
        bool(np.dot(np.subtract(far_i, shared), np.subtract(far_j, shared)) > 0)


_BATCH = 1 << 18
"""Pairs of edges tested at once by :meth:`_Sweep.first_crossing` (a few MB of arrays)."""


class _Sweep:
    """The boxes of a closed polygon's edges (grown by ``_EPSILON``), sorted along the axis
    on which fewer of them overlap: ``pairs`` pairs of edges overlap on it."""

    def __init__(self, ring: FloatArray) -> None:
        self.ring = ring
        ends = np.roll(ring, -1, axis=0)
        self.low, self.high = np.minimum(ring, ends) - _EPSILON, np.maximum(ring, ends) + _EPSILON
        n = len(ring)
        sweeps = []
        for axis in (0, 1):
            order = np.argsort(self.low[:, axis], kind="stable")
            reach = np.searchsorted(self.low[order, axis], self.high[order, axis], side="right")
            counts = np.maximum(reach - np.arange(n) - 1, 0)  # later boxes overlapping on it
            sweeps.append((int(counts.sum()), axis, order, counts))
        self.pairs, self.axis, self.order, self.counts = min(sweeps, key=lambda s: s[:2])

    def first_crossing(self) -> tuple[int, int] | None:
        """The first pair (0-based, i < j) of non-adjacent edges that
        :func:`segments_intersect` says meet, or None; tested :data:`_BATCH` pairs at a time."""
        n, other, counts = len(self.ring), 1 - self.axis, self.counts
        starts, ends, low, high = self.ring, np.roll(self.ring, -1, axis=0), self.low, self.high
        best = n * n  # the first pair found so far, as i * n + j
        totals = np.cumsum(counts)
        first = 0
        while first < n:
            last = max(first + 1, int(np.searchsorted(totals, totals[first] - counts[first]
                                                      + _BATCH, "right")))
            sizes = counts[first:last]
            p = np.repeat(np.arange(first, last), sizes)
            q = p + 1 + np.arange(len(p)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
            i, j = np.minimum(self.order[p], self.order[q]), np.maximum(self.order[p],
                                                                          self.order[q])
            keep = ((low[j, other] <= high[i, other]) & (low[i, other] <= high[j, other])
                    & (j - i > 1) & ~((i == 0) & (j == n - 1)))
            i, j = i[keep], j[keep]
            hit = _intersect(starts[i], ends[i], starts[j], ends[j])
            best = min(best, int((i[hit] * n + j[hit]).min(initial=best)))
            first = last
        return divmod(best, n) if best < n * n else None


def _cross_many(o: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """:func:`_cross` row by row, in the same order of operations (so the same values)."""
    result: FloatArray = ((a[:, 0] - o[:, 0]) * (b[:, 1] - o[:, 1])
                          - (a[:, 1] - o[:, 1]) * (b[:, 0] - o[:, 0]))
    return result


def _on_segments(p: FloatArray, a: FloatArray, b: FloatArray) -> NDArray[np.bool_]:
    """:func:`_on_segment` row by row."""
    inside: NDArray[np.bool_] = (np.minimum(a, b) - _EPSILON <= p) & (p <= np.maximum(a, b)
                                                                     + _EPSILON)
    return np.asarray(inside.all(axis=1))


def _intersect(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray
               ) -> NDArray[np.bool_]:
    """:func:`segments_intersect` row by row, with the same tests."""
    d1, d2, d3, d4 = _cross_many(c, d, a), _cross_many(c, d, b), _cross_many(a, b, c), \
        _cross_many(a, b, d)
    crossing = ((((d1 > _EPSILON) & (d2 < -_EPSILON)) | ((d1 < -_EPSILON) & (d2 > _EPSILON)))
                & (((d3 > _EPSILON) & (d4 < -_EPSILON)) | ((d3 < -_EPSILON) & (d4 > _EPSILON))))
    touching = ((np.abs(d1) <= _EPSILON) & _on_segments(a, c, d)) \
        | ((np.abs(d2) <= _EPSILON) & _on_segments(b, c, d)) \
        | ((np.abs(d3) <= _EPSILON) & _on_segments(c, a, b)) \
        | ((np.abs(d4) <= _EPSILON) & _on_segments(d, a, b))
    result: NDArray[np.bool_] = crossing | touching
    return result


def _short_piece(points: Sequence[Point], closed: bool) -> int | None:
    """The first (1-based) zero-length edge of a polyline (closed: the last point joins the
    first), or None."""
    count = len(points) if closed else len(points) - 1
    for i in range(count):
        a, b = points[i], points[(i + 1) % len(points)]
        if np.hypot(b[0] - a[0], b[1] - a[1]) <= _EPSILON:
            return i + 1
    return None


def _degenerate(obstacle: Obstacle) -> tuple[str, str] | None:
    """The code and why ``obstacle`` has no proper shape, or None."""
    if isinstance(obstacle, Circle) or (isinstance(obstacle, Polygon)
                                         and obstacle.shape != "polygon"):
        return None  # the schema requires radius > 0; the builder checks rectangles' corners
    closed = isinstance(obstacle, Polygon)
    points = obstacle.vertices if isinstance(obstacle, Polygon) else obstacle.points
    short = _short_piece(points, closed)
    if short is not None:
        word = "edge" if closed else "segment"
        return "E601", f"has a zero-length {word} ({word} {short}: two equal consecutive points)"
    if not closed:
        return None
    if all(abs(_cross(points[0], points[1], p)) <= _EPSILON for p in points[2:]):
        return "E601", "has zero area (its vertices are collinear)"
    sweep = _Sweep(np.array(points, float))
    if sweep.pairs > MAX_POLYGON_PAIRS:
        return "E612", (f"has {sweep.pairs:,} pairs of edges whose bounding boxes overlap, more "
                        f"than the {MAX_POLYGON_PAIRS:,} its check for self-intersection "
                        "tests: split it into simpler polygons")
    crossing = _crossing_edges(points, sweep)
    if crossing is not None:
        return "E602", f"is self-intersecting (edge {crossing[0]} meets edge {crossing[1]})"
    return None


def _outside_bounds(world: World, obstacle: Obstacle) -> bool:
    if isinstance(obstacle, Circle):
        (cx, cy), r = obstacle.centre, obstacle.radius
        xs, ys = (cx - r, cx + r), (cy - r, cy + r)
    else:
        points = obstacle.vertices if isinstance(obstacle, Polygon) else obstacle.points
        xs = (min(p[0] for p in points), max(p[0] for p in points))
        ys = (min(p[1] for p in points), max(p[1] for p in points))
    (x0, x1), (y0, y1) = world.bounds.x, world.bounds.y
    return xs[1] < x0 or xs[0] > x1 or ys[1] < y0 or ys[0] > y1


def _check_obstacles(world: World, bounded: bool) -> tuple[list[Diagnostic], set[int]]:
    diagnostics, broken = [], set()
    for i, obstacle in enumerate(world.obstacles):
        problem = _degenerate(obstacle)
        if problem is not None:
            diagnostics.append(Diagnostic(obstacle.loc, problem[0],
                                          f"{_describe(i, obstacle)} {problem[1]}"))
            broken.add(i)
        elif bounded and _outside_bounds(world, obstacle):
            diagnostics.append(Diagnostic(obstacle.loc, "E603", f"{_describe(i, obstacle)} lies "
                                          f"entirely outside the bounds x {list(world.bounds.x)}, "
                                          f"y {list(world.bounds.y)}"))
    return diagnostics, broken


def _placement(world: World, point: Point, radius: float, broken: set[int]) -> str | None:
    """Why a disc of ``radius`` at ``point`` does not fit in the world, or None."""
    clearance = obstacle_clearances(world, np.array([point], float))[0]
    if clearance[-1] < radius:
        where = "outside" if clearance[-1] < 0 else f"{clearance[-1]:.3g} m from the side of"
        return f"is {where} the bounds x {list(world.bounds.x)}, y {list(world.bounds.y)}"
    for i, value in enumerate(clearance[:-1]):
        if i not in broken and value < radius:
            where = "inside" if value < 0 else f"{value:.3g} m from"
            return f"is {where} {_describe(i, world.obstacles[i])}"
    return None


def _check_poses(world: World, broken: set[int]) -> list[Diagnostic]:
    radius = world.robot.radius
    diagnostics = []
    for pose in world.starts:
        problem = _placement(world, (pose.x, pose.y), radius, broken)
        if problem is not None:
            diagnostics.append(Diagnostic(pose.loc, "E604", f"start pose '{pose.name}' at "
                                          f"({pose.x:g}, {pose.y:g}) {problem}: the robot's disc "
                                          f"(radius {radius:g} m) does not fit there"))
    for goal in world.goals:
        problem = _placement(world, (goal.x, goal.y), 0.0, broken)
        if problem is not None:
            diagnostics.append(Diagnostic(goal.loc, "E605", f"goal '{goal.name}' at "
                                          f"({goal.x:g}, {goal.y:g}) {problem}"))
        elif _placement(world, (goal.x, goal.y), radius, broken) is not None:
            diagnostics.append(Diagnostic(goal.loc, "W601", f"goal '{goal.name}' is closer than "
                                          f"the robot's radius ({radius:g} m) to an obstacle or "
                                          "the bounds: the robot's centre cannot reach it",
                                          severity="warning"))
    return diagnostics


def _check_groups(world: World) -> list[Diagnostic]:
    if not world.groups:
        return []
    owner: dict[int, str] = {}
    diagnostics = []
    for group in world.groups:
        for number in group.sensors:
            if number in owner:
                diagnostics.append(Diagnostic(group.loc, "W603", f"sensor {number} is in both "
                                              f"sensor groups '{owner[number]}' and "
                                              f"'{group.name}'", severity="warning"))
            owner.setdefault(number, group.name)
    unused = [j for j in range(1, world.sensors.count + 1) if j not in owner]
    if unused:
        where: Location = world.groups[0].loc
        diagnostics.append(Diagnostic(where, "W602", "sensors in no sensor group: "
                                      f"{', '.join(map(str, unused))}", severity="warning"))
    return diagnostics


def check_geometry(world: World) -> list[Diagnostic]:
    """Every geometric problem of ``world`` (module docstring), in file order.  With invalid
    bounds (reported by the builder) the checks that need them are skipped."""
    bounded = world.bounds.x[0] < world.bounds.x[1] and world.bounds.y[0] < world.bounds.y[1]
    diagnostics, broken = _check_obstacles(world, bounded)
    if bounded:
        diagnostics += _check_poses(world, broken)
    diagnostics += _check_groups(world)
    return diagnostics
