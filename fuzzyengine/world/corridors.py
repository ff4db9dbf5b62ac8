"""Corridor worlds: a self-avoiding path of square cells with right-angle turns and dead ends.

The bounds are cut into a lattice of ``width`` x ``width`` cells separated by walls of
``wall_thickness`` (the lattice centred, its margins solid).  The corridor's centreline visits
cells along a self-avoiding walk whose straight runs alternate between x and y, so it turns
exactly ``turns`` times; each dead end leaves a cell of the walk at a right angle for 1 to 3
cells and stops.  Every block of the lattice off the corridor is solid, written as few
rectangles as possible (runs of solid blocks in a row, joined with equal runs of the next rows).
The corridor's free width is then exactly ``width`` everywhere.
"""

from __future__ import annotations

from collections.abc import Mapping
from itertools import pairwise
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .layouts import Layout, draw, rectangle, rounded
from .model import Bounds, Obstacle

Cell = tuple[int, int]
_DIRECTIONS = ((1, 0), (-1, 0), (0, 1), (0, -1))


def lattice_size(extent: float, width: float, wall: float) -> int:
    """How many cells of ``width`` with walls of ``wall`` between and around them fit."""
    return int((extent - wall) // (width + wall))


def _free_run(cell: Cell, step: Cell, size: Cell, used: set[Cell]) -> int:
    """How many cells from ``cell`` along ``step`` are inside the lattice and unvisited."""
    count, (i, j) = 0, cell
    while True:
        i, j = i + step[0], j + step[1]
        if not (0 <= i < size[0] and 0 <= j < size[1]) or (i, j) in used:
            return count
        count += 1


def _walk(rng: np.random.Generator, size: Cell, turns: int) -> list[Cell] | None:
    """A self-avoiding walk of ``turns + 1`` straight runs alternating axes, or None."""
    cells = [(int(rng.integers(size[0])), int(rng.integers(size[1])))]
    axis = int(rng.integers(2))
    for _ in range(turns + 1):
        options = [(s, _free_run(cells[-1], s, size, set(cells))) for s in _DIRECTIONS
                   if s[axis] != 0]
        options = [(s, n) for s, n in options if n > 0]
        if not options:
            return None
        step, room = options[int(rng.integers(len(options)))]
        for _ in range(int(rng.integers(1, room + 1))):
            cells.append((cells[-1][0] + step[0], cells[-1][1] + step[1]))
        axis = 1 - axis
    return cells


def _dead_ends(rng: np.random.Generator, path: list[Cell], size: Cell,
               count: int) -> list[list[Cell]] | None:
    """``count`` branches, each from an inner cell of the path, 1 to 3 cells, or None."""
    used, branches = set(path), []
    inner = path[1:-1] or path
    for _ in range(count):
        options = [(c, s, n) for c in inner for s in _DIRECTIONS
                   if (n := _free_run(c, s, size, used)) > 0]
        if not options:
            return None
        cell, step, room = options[int(rng.integers(len(options)))]
        branch = [cell]
        for _ in range(int(rng.integers(1, min(room, 3) + 1))):
            branch.append((branch[-1][0] + step[0], branch[-1][1] + step[1]))
        used.update(branch)
        branches.append(branch)
    return branches


def _open_blocks(size: Cell, runs: list[list[Cell]]) -> NDArray[np.bool_]:
    """Which blocks of the (2 nx + 1, 2 ny + 1) lattice are free: the cells of every run and
    the wall blocks between consecutive cells of a run."""
    free = np.zeros((2 * size[0] + 1, 2 * size[1] + 1), bool)
    for run in runs:
        for (i, j) in run:
            free[2 * i + 1, 2 * j + 1] = True
        for (i, j), (a, b) in pairwise(run):
            free[i + a + 1, j + b + 1] = True
    return free


def _edges(low: float, high: float, count: int, width: float, wall: float) -> list[float]:
    """Block edges along one axis: margin + wall, then cell, wall, cell... wall + margin."""
    margin = (high - low - count * (width + wall) - wall) / 2
    edges, at = [low], low + margin + wall
    for _ in range(count):
        edges += [at, at + width]
        at += width + wall
    return [*edges, high]


def _solid(free: NDArray[np.bool_], xs: list[float], ys: list[float]) -> tuple[Obstacle, ...]:
    """The solid blocks as rectangles: runs along x in each row, equal runs of consecutive
    rows joined."""
    runs: dict[tuple[int, int], int] = {}  # (first column, last column) -> first row of its run
    rectangles = []
    for row in range(free.shape[1] + 1):
        current = set(_row_runs(free[:, row])) if row < free.shape[1] else set()
        for run in [r for r in runs if r not in current]:
            rectangles.append(rectangle(xs[run[0]], ys[runs.pop(run)], xs[run[1] + 1], ys[row]))
        for run in current:
            runs.setdefault(run, row)
    return tuple(sorted(rectangles, key=lambda p: (p.vertices[0][1], p.vertices[0][0])))


def _row_runs(solid_free: NDArray[np.bool_]) -> list[tuple[int, int]]:
    runs, start = [], None
    for k, is_free in enumerate([*solid_free.tolist(), True]):
        if not is_free and start is None:
            start = k
        elif is_free and start is not None:
            runs.append((start, k - 1))
            start = None
    return runs


def corridor_layout(rng: np.random.Generator, params: Mapping[str, Any], bounds: Bounds,
                    radius: float) -> Layout | None:
    """A corridor from its first cell (the starts) to the centre of its last (the goal)."""
    width, wall = draw(rng, params["width"]), float(params.get("wall_thickness", 0.2))
    turns = int(draw(rng, params["turns"], whole=True))
    dead_ends = int(draw(rng, params["dead_ends"], whole=True))
    (x0, x1), (y0, y1) = bounds.x, bounds.y
    size = (lattice_size(x1 - x0, width, wall), lattice_size(y1 - y0, width, wall))
    path = _walk(rng, size, turns) if min(size) >= 1 else None
    branches = None if path is None else _dead_ends(rng, path, size, dead_ends)
    if path is None or branches is None:
        return None
    xs, ys = _edges(x0, x1, size[0], width, wall), _edges(y0, y1, size[1], width, wall)
    obstacles = _solid(_open_blocks(size, [path, *branches]), xs, ys)
    (si, sj), (gi, gj) = path[0], path[-1]
    start = (xs[2 * si + 1], ys[2 * sj + 1], xs[2 * si + 2], ys[2 * sj + 2])
    gx = rounded((xs[2 * gi + 1] + xs[2 * gi + 2]) / 2)
    gy = rounded((ys[2 * gj + 1] + ys[2 * gj + 2]) / 2)
    clearance = radius + max(0.0, width / 2 - radius) / 2
    about = {"width": width, "wall_thickness": wall, "turns": turns, "dead_ends": dead_ends,
             "path": path, "branches": branches}
    return Layout(obstacles, start, (gx, gy, gx, gy), clearance, about)


def corridor_turns(path_cells: list[Cell]) -> int:
    """The number of right-angle turns of a walk of cells (for checks and tests)."""
    steps = [(b[0] - a[0], b[1] - a[1]) for a, b in pairwise(path_cells)]
    return sum(s != t for s, t in pairwise(steps))

