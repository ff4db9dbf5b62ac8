"""World geometry as arrays: obstacle primitives, signed clearance, and the compiled scene.

Every obstacle becomes primitives of two kinds: **segments** (polygon edges, wall pieces and the
four sides of the bounds) and **circles**.  :func:`compile_scene` stacks the primitives of one or
more worlds into read-only column tables and precomputes a culling grid: each cell lists the
primitives that can matter to a robot whose step starts in that cell (those within
R + δ_max + one step of the cell; polygon edges that face away from the whole cell are left
out), padded with a far-away dummy so that every list has the same length.  The simulator
gathers a robot's lists with one index operation and works on (primitive, robot) arrays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray
from .model import Circle, Polygon, Wall, World

SEGMENT_FIELDS = ("ax", "bx", "ay", "by", "nx", "ny", "ux", "uy", "length", "normal_angle")
"""Rows of :attr:`Scene.segments`: endpoints A, B (x row pair, then y row pair, so that both
endpoints can be sliced at once), the unit normal n = (u_y, -u_x), the unit direction u from A
to B, the length and the normal's angle atan2(n_y, n_x)."""

CIRCLE_FIELDS = ("cx", "cy", "radius", "contact2")
"""Rows of :attr:`Scene.circles`: centre, radius and (radius + R)², the squared distance at
which the robot's centre touches the circle."""

FAR = 1.0e9
"""Where the padding dummies sit (metres): beyond every range, so they never count."""


def polygon_area(vertices: Sequence[tuple[float, float]]) -> float:
    """Signed area (shoelace formula): positive for counter-clockwise vertices."""
    n = len(vertices)
    return 0.5 * sum(vertices[i][0] * vertices[(i + 1) % n][1]
                     - vertices[(i + 1) % n][0] * vertices[i][1] for i in range(n))


def world_segments(world: World) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """All segments of ``world`` (obstacles, then the bounds' sides) as start points (S, 2),
    end points (S, 2), and whether each is an edge of a closed shape traversed so that its
    normal n = (u_y, -u_x) points *outwards* (polygons are re-oriented counter-clockwise)."""
    starts: list[tuple[float, float]] = []
    ends: list[tuple[float, float]] = []
    closed: list[bool] = []
    for obstacle in world.obstacles:
        if isinstance(obstacle, Polygon):
            ring = list(obstacle.vertices)
            if polygon_area(ring) < 0:
                ring.reverse()
            pairs = list(zip(ring, ring[1:] + ring[:1], strict=True))
        elif isinstance(obstacle, Wall):
            pairs = list(pairwise(obstacle.points))
        else:
            continue
        starts += [a for a, _ in pairs]
        ends += [b for _, b in pairs]
        closed += [isinstance(obstacle, Polygon)] * len(pairs)
    corners = world.bounds.corners()
    starts += list(corners)
    ends += list(corners[1:] + corners[:1])
    closed += [False] * 4  # the robot is inside the bounds: their sides always face it
    return np.array(starts, float), np.array(ends, float), np.array(closed, bool)


def world_circles(world: World) -> FloatArray:
    """The circles of ``world`` as rows (cx, cy, radius), shape (C, 3)."""
    rows = [(*o.centre, o.radius) for o in world.obstacles if isinstance(o, Circle)]
    return np.array(rows, float).reshape(-1, 3)


def segment_distances(points: FloatArray, starts: FloatArray, ends: FloatArray) -> FloatArray:
    """Euclidean distance from each point (M, 2) to each segment (S, 2)+(S, 2): (M, S)."""
    d = ends - starts
    rel = points[:, None, :] - starts[None, :, :]
    length2 = np.maximum((d * d).sum(-1), np.finfo(float).tiny)
    t = np.clip((rel * d).sum(-1) / length2, 0.0, 1.0)
    return np.asarray(np.hypot(*np.moveaxis(rel - t[..., None] * d, -1, 0)))


def _inside_polygon(points: FloatArray, vertices: FloatArray) -> NDArray[np.bool_]:
    """Even-odd rule (ray casting towards +x) for each point (M, 2)."""
    a, b = vertices, np.roll(vertices, -1, axis=0)
    px, py = points[:, None, 0], points[:, None, 1]
    straddles = (a[:, 1] > py) != (b[:, 1] > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        cross_x = a[:, 0] + (py - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    result: NDArray[np.bool_] = ((straddles & (px < cross_x)).sum(axis=1) % 2) == 1
    return result


def obstacle_clearances(world: World, points: FloatArray) -> FloatArray:
    """Signed distance from each point (M, 2) to each obstacle: (M, obstacles + 1), the last
    column for the bounds.  Negative inside a polygon or circle, or outside the bounds."""
    columns = []
    for obstacle in world.obstacles:
        if isinstance(obstacle, Circle):
            columns.append(np.hypot(*(points - obstacle.centre).T) - obstacle.radius)
            continue
        ring = np.array(obstacle.vertices if isinstance(obstacle, Polygon) else obstacle.points,
                        float)
        ends = np.roll(ring, -1, axis=0) if isinstance(obstacle, Polygon) else ring[1:]
        starts = ring if isinstance(obstacle, Polygon) else ring[:-1]
        distance = segment_distances(points, starts, ends).min(axis=1)
        if isinstance(obstacle, Polygon):
            distance = np.where(_inside_polygon(points, ring), -distance, distance)
        columns.append(distance)
    (x0, x1), (y0, y1) = world.bounds.x, world.bounds.y
    px, py = points[:, 0], points[:, 1]
    columns.append(np.minimum(np.minimum(px - x0, x1 - px), np.minimum(py - y0, y1 - py)))
    return np.stack(columns, axis=1)


@dataclass(frozen=True)
class Scene:
    """The compiled, read-only primitive tables and culling grid of one or more worlds.

    ``segments`` (len(SEGMENT_FIELDS), S + 1) and ``circles`` (4, C + 1) hold one column per
    primitive, the last a dummy at :data:`FAR`.  ``segment_cells`` (K_s, cells) and
    ``circle_cells`` (K_c, cells) list, per grid cell, the primitive columns to consider;
    ``cell_segments`` (fields, K_s, cells) and ``cell_circles`` (fields, K_c, cells) are those
    columns gathered once, so a step needs one ``take`` per family; ``cell_has_circles``
    (cells,) says which cells list a real circle.  ``grid`` (5, worlds) holds each world's
    grid origin x, y, its number of cells along y, along x, and its first cell; all worlds
    share ``cell_size``.
    """

    segments: FloatArray
    circles: FloatArray
    segment_cells: NDArray[np.intp]
    circle_cells: NDArray[np.intp]
    cell_segments: FloatArray
    cell_circles: FloatArray
    cell_has_circles: NDArray[np.bool_]
    grid: FloatArray
    cell_size: float


def _segment_table(world: World) -> tuple[FloatArray, NDArray[np.bool_]]:
    starts, ends, closed = world_segments(world)
    d = ends - starts
    length = np.hypot(d[:, 0], d[:, 1])
    u = d / length[:, None]
    n = np.stack([u[:, 1], -u[:, 0]], axis=1)
    table = np.stack([starts[:, 0], ends[:, 0], starts[:, 1], ends[:, 1], n[:, 0], n[:, 1],
                      u[:, 0], u[:, 1], length, np.arctan2(n[:, 1], n[:, 0])])
    return table, closed


def _cell_centres(world: World, cell: float) -> tuple[FloatArray, int, int, tuple[float, float]]:
    """Cell centres (cells, 2) of a grid one cell larger than the bounds on every side."""
    (x0, x1), (y0, y1) = world.bounds.x, world.bounds.y
    origin = (x0 - cell, y0 - cell)
    nx, ny = math.ceil((x1 - x0) / cell) + 2, math.ceil((y1 - y0) / cell) + 2
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    centres = np.stack([origin[0] + (ix.ravel() + 0.5) * cell,
                        origin[1] + (iy.ravel() + 0.5) * cell], axis=1)
    return centres, nx, ny, origin


def _segment_lists(table: FloatArray, closed: NDArray[np.bool_], centres: FloatArray, reach: float,
                   cell: float, step: float) -> list[NDArray[np.intp]]:
    """Per cell, the segments within ``reach`` of its centre that some point of the cell
    (grown by one ``step``) sees from their outer side."""
    starts, ends = table[[0, 2]].T, table[[1, 3]].T
    near = segment_distances(centres, starts, ends) <= reach
    half = cell / 2 + step
    corners = centres[:, None, :] + half * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    outer = ((corners[:, :, None, 0] - starts[:, 0]) * table[4]
             + (corners[:, :, None, 1] - starts[:, 1]) * table[5]) > 0
    faces = outer.any(axis=1) | ~closed
    return [np.flatnonzero(row) for row in near & faces]


def _circle_lists(circles: FloatArray, centres: FloatArray, reach: float) -> list[NDArray[np.intp]]:
    gap = np.hypot(centres[:, None, 0] - circles[:, 0], centres[:, None, 1] - circles[:, 1])
    return [np.flatnonzero(row) for row in (gap - circles[:, 2]) <= reach]


def _padded(lists: list[NDArray[np.intp]], dummy: int) -> NDArray[np.intp]:
    width = max(1, max(len(row) for row in lists))
    table = np.full((width, len(lists)), dummy, dtype=np.intp)
    for column, row in enumerate(lists):
        table[:len(row), column] = row
    return table


_A = TypeVar("_A", bound="np.ndarray[Any, Any]")


def _read_only(array: _A) -> _A:
    array.setflags(write=False)
    return array


def compile_scene(worlds: Sequence[World]) -> Scene:
    """Compile ``worlds`` (sharing one robot and sensor declaration) into a :class:`Scene`."""
    robot, sensors = worlds[0].robot, worlds[0].sensors
    step = robot.top_speed * robot.time_step
    reach_base = robot.radius + sensors.max_range + step
    cell = reach_base / 6
    reach = reach_base + cell * math.sqrt(0.5)
    tables, circle_rows, segment_lists, circle_lists, grid = [], [], [], [], []
    segment_base = circle_base = cell_base = 0
    for world in worlds:
        table, closed = _segment_table(world)
        circles = world_circles(world)
        centres, nx, ny, origin = _cell_centres(world, cell)
        segment_lists += [row + segment_base for row in
                          _segment_lists(table, closed, centres, reach, cell, step)]
        circle_lists += [row + circle_base for row in _circle_lists(circles, centres, reach)]
        grid.append((origin[0], origin[1], ny, nx, cell_base))
        tables.append(table)
        circle_rows.append(np.concatenate([circles, (circles[:, 2:] + robot.radius) ** 2], 1))
        segment_base, circle_base = segment_base + table.shape[1], circle_base + len(circles)
        cell_base += nx * ny
    dummy_segment = np.array([[FAR], [FAR + 1], [FAR], [FAR], [0], [-1], [1], [0], [1],
                              [-math.pi / 2]])
    dummy_circle = np.array([[FAR], [FAR], [0.0], [robot.radius ** 2]])
    segments = np.concatenate([*tables, dummy_segment], axis=1)
    circles = np.concatenate([np.concatenate(circle_rows).T, dummy_circle], axis=1)
    segment_cells = _padded(segment_lists, segment_base)
    circle_cells = _padded(circle_lists, circle_base)
    return Scene(
        segments=_read_only(segments), circles=_read_only(circles),
        segment_cells=_read_only(segment_cells), circle_cells=_read_only(circle_cells),
        cell_segments=_read_only(np.ascontiguousarray(segments[:, segment_cells])),
        cell_circles=_read_only(np.ascontiguousarray(circles[:, circle_cells])),
        cell_has_circles=_read_only((circle_cells != circle_base).any(axis=0)),
        grid=_read_only(np.array(grid, float).T.copy()), cell_size=cell)


PrimitiveRows = tuple[tuple[float, ...], ...]


def cell_rows(scene: Scene, *, padded: bool
              ) -> tuple[tuple[PrimitiveRows, ...], tuple[PrimitiveRows, ...]]:
    """Per grid cell, the rows (fields as in :data:`SEGMENT_FIELDS`, :data:`CIRCLE_FIELDS`) of
    the segment and circle columns it lists, as tuples of Python floats for the single-robot
    step; the padding dummies only if ``padded``.  A cell that lists no real circle gets no
    circle row (the arrays' path then skips circles too)."""
    segment_rows = [tuple(row) for row in scene.segments.T.tolist()]
    circle_rows = [tuple(row) for row in scene.circles.T.tolist()]
    real_segments, real_circles = len(segment_rows) - 1, len(circle_rows) - 1  # then the dummy
    return (tuple(tuple(segment_rows[k] for k in column if padded or k < real_segments)
                  for column in scene.segment_cells.T.tolist()),
            tuple(tuple(circle_rows[k] for k in column if padded or k < real_circles)
                  if has else () for column, has in zip(scene.circle_cells.T.tolist(),
                                                       scene.cell_has_circles.tolist(),
                                                       strict=True)))
