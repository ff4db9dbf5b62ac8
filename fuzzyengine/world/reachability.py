"""Is a goal reachable for the robot's disc, and how long is the shortest collision-free path?

An occupancy grid covers the bounds with square cells of side at most R / 2; a cell is free
when its centre is at least R from every obstacle and from the bounds' sides (the obstacles
inflated by the robot's radius, :func:`~fuzzyengine.world.geometry.obstacle_clearances`).  A
Dijkstra search over the 8-connected free cells, from the goal's cell, gives every cell's
distance to the goal, so one search serves every start of a world.  A start's path follows the
search's parents from its cell to the goal's, then is shortened by line of sight: a corner is
cut whenever the straight segment keeps the disc clear of every obstacle (sampled every cell / 2
and checked on the exact geometry, not the grid).

How close to the true shortest length (derived, and checked in tests/test_world_family.py):
the 8-connected grid length is at most 1.0824 (= sqrt(1 + (sqrt 2 - 1)^2)) times the straight
distance between the cells plus a cell diagonal at each end; the line-of-sight shortening is
never longer than that, and in free space it is the straight segment itself.  Near an obstacle
the shortened path bends only at cell centres, so it is longer than the true shortest path by
at most about a cell per corner it turns.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray
from ..errors import InputError
from ..limits import MAX_GRID_CELLS
from .geometry import obstacle_clearances
from .model import Point, World

_STEPS = tuple((dx, dy, math.hypot(dx, dy)) for dx in (-1, 0, 1) for dy in (-1, 0, 1)
               if dx or dy)
"""The 8 neighbours of a cell (x step, y step, length in cells)."""


@dataclass(frozen=True)
class Grid:
    """The occupancy grid of a world for a disc of ``radius``: each cell's centre's
    ``clearance`` (nx, ny; m) and whether it is ``free`` (clearance >= radius), cell (i, j)
    centred at ``origin + (i + 0.5, j + 0.5) * cell``."""

    origin: Point
    cell: float
    clearance: FloatArray
    radius: float

    @property
    def free(self) -> NDArray[np.bool_]:
        """Whether each cell's centre is at least ``radius`` from every obstacle."""
        result: NDArray[np.bool_] = self.clearance >= self.radius
        return result

    def index(self, point: Point) -> tuple[int, int]:
        """The cell holding ``point`` (clipped into the grid)."""
        nx, ny = self.free.shape
        i = int((point[0] - self.origin[0]) // self.cell)
        j = int((point[1] - self.origin[1]) // self.cell)
        return min(max(i, 0), nx - 1), min(max(j, 0), ny - 1)

    def centre(self, i: int, j: int) -> Point:
        """The centre of cell (i, j)."""
        return self.origin[0] + (i + 0.5) * self.cell, self.origin[1] + (j + 0.5) * self.cell


@dataclass(frozen=True)
class Field:
    """Dijkstra's result from a goal: each cell's path length to it (m, inf if unreachable)
    and the flat index of its next cell towards it (-1 at the goal and where unreachable)."""

    grid: Grid
    goal: Point
    distance: FloatArray
    parent: NDArray[np.intp]


@dataclass(frozen=True)
class ShortestPath:
    """A collision-free path (points (K, 2), start first) and its length (m); ``grid_length``
    is the 8-connected grid path's length before the line-of-sight shortening."""

    points: FloatArray
    length: float
    grid_length: float


def grid_cell(world: World) -> float:
    """The cell side for ``world``: R / 2; InputError if the bounds then need more than
    :data:`~fuzzyengine.limits.MAX_GRID_CELLS` cells."""
    cell = world.robot.radius / 2
    cells = grid_cells(world.bounds.x, world.bounds.y, cell)
    if cells > MAX_GRID_CELLS:
        raise InputError(f"world '{world.name}' needs {cells} grid cells of {cell:g} m (R / 2) "
                         f"for its shortest-path search; at most {MAX_GRID_CELLS} are allowed")
    return cell


def grid_cells(x: tuple[float, float], y: tuple[float, float], cell: float) -> int:
    """How many cells of side ``cell`` cover the rectangle ``x`` by ``y``."""
    return math.ceil((x[1] - x[0]) / cell) * math.ceil((y[1] - y[0]) / cell)


def occupancy(world: World, cell: float | None = None) -> Grid:
    """The occupancy grid of ``world`` for its robot's disc (cell: :func:`grid_cell`)."""
    size = grid_cell(world) if cell is None else cell
    (x0, x1), (y0, y1) = world.bounds.x, world.bounds.y
    nx, ny = math.ceil((x1 - x0) / size), math.ceil((y1 - y0) / size)
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    centres = np.stack([x0 + (ix.ravel() + 0.5) * size, y0 + (iy.ravel() + 0.5) * size], axis=1)
    clearance = obstacle_clearances(world, centres).min(axis=1).reshape(nx, ny)
    return Grid((x0, y0), size, clearance, world.robot.radius)


def distance_field(grid: Grid, goal: Point) -> Field:
    """Dijkstra over the free cells from the goal's cell (all inf if that cell is blocked)."""
    nx, ny = grid.free.shape
    free = grid.free.ravel().tolist()
    distance = [math.inf] * (nx * ny)
    parent = [-1] * (nx * ny)
    gi, gj = grid.index(goal)
    source = gi * ny + gj
    queue: list[tuple[float, int]] = []
    if free[source]:
        distance[source] = 0.0
        queue.append((0.0, source))
    while queue:
        d, node = heapq.heappop(queue)
        if d > distance[node]:
            continue
        i, j = divmod(node, ny)
        for dx, dy, step in _STEPS:
            a, b = i + dx, j + dy
            if 0 <= a < nx and 0 <= b < ny:
                other = a * ny + b
                cost = d + step * grid.cell
                if free[other] and cost < distance[other]:
                    distance[other], parent[other] = cost, node
                    heapq.heappush(queue, (cost, other))
    return Field(grid, goal, np.array(distance), np.array(parent, np.intp))


def shortest_path(field: Field, world: World, start: Point) -> ShortestPath | None:
    """The shortest collision-free path from ``start`` to the field's goal, or None when the
    goal is unreachable from there (module docstring: how it is found, how exact it is)."""
    grid = field.grid
    i, j = grid.index(start)
    node = i * grid.free.shape[1] + j
    if not math.isfinite(field.distance[node]):
        return None
    points = [start]
    while node >= 0:
        points.append(grid.centre(*divmod(node, grid.free.shape[1])))
        node = int(field.parent[node])
    points.append(field.goal)
    raw = np.array(points, float)
    grid_length = float(np.hypot(*np.diff(raw, axis=0).T).sum())
    short = _shortened(world, grid, raw)
    while len(short) > 2:  # the look-ahead is bounded: shorten the kept points again
        again = _shortened(world, grid, short)
        if len(again) == len(short):
            break
        short = again
    return ShortestPath(short, float(np.hypot(*np.diff(short, axis=0).T).sum()), grid_length)


def _shortened(world: World, grid: Grid, points: FloatArray) -> FloatArray:
    """``points`` with every corner cut whose shortcut keeps the disc clear (greedy: from each
    kept point, straight on to the last of the next points up to which every shortcut is
    clear).  The shortcuts from one point are tried in one batch of at most 64, on the grid
    first: a shortcut through a cell whose centre is closer than R - cell / sqrt 2 to an
    obstacle cannot be clear (no point of the cell is R away), so only those before the first
    such are checked on the geometry."""
    kept = [0]
    last = len(points) - 1
    hopeless = grid.clearance < grid.radius - grid.cell * math.sqrt(0.5)
    while kept[-1] < last:
        i = kept[-1]
        ahead = np.arange(i + 2, min(last, i + _AHEAD) + 1)
        ahead = ahead[:_first(_hits(grid, hopeless, points[i], points[ahead]))]
        clear = _clear(world, points[i], points[ahead], grid.cell / 2, grid.radius)
        blocked = np.flatnonzero(~clear)
        reach = len(ahead) if not blocked.size else int(blocked[0])
        kept.append(i + 1 + reach)
    return points[kept]


_AHEAD = 64
"""How many points ahead a shortcut is tried from each kept point."""


def _first(flags: NDArray[np.bool_]) -> int:
    """The index of the first true flag, or the number of flags."""
    found = np.flatnonzero(flags)
    return int(found[0]) if found.size else len(flags)


def _samples(a: FloatArray, ends: FloatArray, spacing: float) -> tuple[FloatArray, NDArray[np.intp]]:
    """Points at most ``spacing`` apart along each segment from ``a`` to an end, and the
    segment each belongs to."""
    counts = np.maximum(2, np.ceil(np.hypot(*(ends - a).T) / spacing).astype(np.intp) + 1)
    owner = np.repeat(np.arange(len(ends)), counts)
    starts = np.cumsum(counts) - counts
    t = (np.arange(counts.sum()) - starts[owner]) / (counts[owner] - 1)
    return a + t[:, None] * (ends[owner] - a), owner


def _hits(grid: Grid, cells: NDArray[np.bool_], a: FloatArray, ends: FloatArray
          ) -> NDArray[np.bool_]:
    """For each end, whether the segment from ``a`` to it passes a cell flagged in ``cells``."""
    if not len(ends):
        return np.zeros(0, bool)
    samples, owner = _samples(a, ends, grid.cell / 2)
    nx, ny = cells.shape
    i = np.clip(((samples[:, 0] - grid.origin[0]) // grid.cell).astype(np.intp), 0, nx - 1)
    j = np.clip(((samples[:, 1] - grid.origin[1]) // grid.cell).astype(np.intp), 0, ny - 1)
    hit = np.zeros(len(ends), bool)
    np.logical_or.at(hit, owner, cells[i, j])
    return hit


def _clear(world: World, a: FloatArray, ends: FloatArray, spacing: float,
           radius: float) -> NDArray[np.bool_]:
    """For each end, whether a disc of ``radius`` moving straight from ``a`` to it keeps clear
    of every obstacle and the bounds (checked at points at most ``spacing`` apart)."""
    if not len(ends):
        return np.zeros(0, bool)
    samples, owner = _samples(a, ends, spacing)
    lowest = np.full(len(ends), np.inf)
    np.minimum.at(lowest, owner, obstacle_clearances(world, samples).min(axis=1))
    result: NDArray[np.bool_] = lowest >= radius
    return result
