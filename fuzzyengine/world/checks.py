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

from ..errors import Diagnostic, Location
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


def _crossing_edges(vertices: Sequence[Point]) -> tuple[int, int] | None:
    """The first pair of edges (1-based, edge i runs from vertex i to i+1) of a closed polygon
    that meet other than at a shared vertex, or None if the polygon is simple."""
    n = len(vertices)
    edges = [(vertices[i], vertices[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            adjacent = j == i + 1 or (i == 0 and j == n - 1)
            if adjacent:
                # adjacent edges share a vertex; they cross only by folding back onto each other
                shared = edges[i][1] if j == i + 1 else edges[i][0]
                far_i = edges[i][0] if j == i + 1 else edges[i][1]
                far_j = edges[j][1] if j == i + 1 else edges[j][0]
                if abs(_cross(shared, far_i, far_j)) <= _EPSILON and \
                        np.dot(np.subtract(far_i, shared), np.subtract(far_j, shared)) > 0:
                    return i + 1, j + 1
            elif segments_intersect(*edges[i], *edges[j]):
                return i + 1, j + 1
    return None


def _short_piece(points: Sequence[Point], closed: bool) -> int | None:
    """The first (1-based) zero-length edge of a polyline (closed: the last point joins the
    first), or None."""
    count = len(points) if closed else len(points) - 1
    for i in range(count):
        a, b = points[i], points[(i + 1) % len(points)]
        if np.hypot(b[0] - a[0], b[1] - a[1]) <= _EPSILON:
            return i + 1
    return None


def _degenerate(obstacle: Obstacle) -> str | None:
    """Why ``obstacle`` has no proper shape, or None."""
    if isinstance(obstacle, Circle) or (isinstance(obstacle, Polygon)
                                         and obstacle.shape != "polygon"):
        return None  # the schema requires radius > 0; the builder checks rectangles' corners
    closed = isinstance(obstacle, Polygon)
    points = obstacle.vertices if isinstance(obstacle, Polygon) else obstacle.points
    short = _short_piece(points, closed)
    if short is not None:
        word = "edge" if closed else "segment"
        return f"has a zero-length {word} ({word} {short}: two equal consecutive points)"
    if not closed:
        return None
    if all(abs(_cross(points[0], points[1], p)) <= _EPSILON for p in points[2:]):
        return "has zero area (its vertices are collinear)"
    crossing = _crossing_edges(points)
    if crossing is not None:
        return f"is self-intersecting (edge {crossing[0]} meets edge {crossing[1]})"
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
            code = "E602" if problem.startswith("is self") else "E601"
            diagnostics.append(Diagnostic(obstacle.loc, code,
                                          f"{_describe(i, obstacle)} {problem}"))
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
