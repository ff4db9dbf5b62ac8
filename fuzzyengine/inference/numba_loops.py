"""The loops of :mod:`.compiled`, jitted by numba (imported only when ``kernel="numba"``)."""

from __future__ import annotations

import numba  # type: ignore[import-untyped,import-not-found,unused-ignore]
import numpy as np

from ..arrays import Array

__all__ = ["centroid_loop", "pairwise_sum"]


BLOCK = 128
"""numpy's ``PW_BLOCKSIZE``: runs up to this long are summed in eight running sums."""


@numba.njit(cache=True, nogil=True)
def _block_sum(a: Array, first: int, n: int) -> float:  # pragma: no cover (compiled)
    """The sum of a run of at most :data:`BLOCK` terms as numpy adds it: in order below 8, else
    in eight running sums combined pairwise, then the remainder in order."""
    if n < 8:
        total = 0.0
        for i in range(n):
            total += a[first + i]
        return total
    r0, r1, r2, r3 = a[first], a[first + 1], a[first + 2], a[first + 3]
    r4, r5, r6, r7 = a[first + 4], a[first + 5], a[first + 6], a[first + 7]
    i = 8
    while i < n - n % 8:
        r0 += a[first + i]
        r1 += a[first + i + 1]
        r2 += a[first + i + 2]
        r3 += a[first + i + 3]
        r4 += a[first + i + 4]
        r5 += a[first + i + 5]
        r6 += a[first + i + 6]
        r7 += a[first + i + 7]
        i += 8
    total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        total += a[first + i]
        i += 1
    return float(total)


DEPTH = 64
"""Frames of :func:`pairwise_sum`'s stack: enough for any run an int64 can count."""


@numba.njit(cache=True, nogil=True)
def pairwise_sum(a: Array, n: int, frames: Array, sums: Array) -> float:  # pragma: no cover
    """The sum of ``a[:n]`` in numpy's pairwise order (``pairwise_sum``, ``loops_utils.h``): a
    run longer than :data:`BLOCK` is the sum of its halves, the first cut to a multiple of 8.

    The recursion is unrolled onto a stack, ``frames`` (3, DEPTH) int64 and ``sums`` (DEPTH,)
    float64 given by the caller (no allocation per call): numba's disk cache cannot hold
    recursive code.  A frame is a run's start, length and how many of its halves are done."""
    if n <= BLOCK:
        return _block_sum(a, 0, n)
    frames[0, 0], frames[1, 0], frames[2, 0] = 0, n, 0
    top, found = 1, 0
    while top:
        first, count = frames[0, top - 1], frames[1, top - 1]
        if count <= BLOCK:
            sums[found] = _block_sum(a, first, count)
            found += 1
            top -= 1
            continue
        half = count // 2
        half -= half % 8
        done = frames[2, top - 1]
        if done == 2:  # both halves summed: left + right, in that order
            sums[found - 2] = sums[found - 2] + sums[found - 1]
            found -= 1
            top -= 1
            continue
        frames[2, top - 1] = done + 1
        frames[0, top] = first if done == 0 else first + half
        frames[1, top] = half if done == 0 else count - half
        frames[2, top] = 0
        top += 1
    return float(sums[0])


@numba.njit(cache=True, nogil=True)
def centroid_loop(rows: Array, which: Array, degrees: Array, n_rows: int, starts: Array,
                  values: Array, grid: Array, implication: int, aggregation: int
                  ) -> Array:  # pragma: no cover (compiled)
    """:func:`.compiled.centroid_outputs`' loop: the firings bucketed by row (stable), then per
    row the fold of its firings' windows and the centroid of the first ``len(grid)`` points."""
    points, width = len(grid), values.shape[1]
    begin = np.zeros(n_rows + 1, dtype=np.int64)
    for k in range(len(rows)):
        begin[rows[k] + 1] += 1
    for r in range(n_rows):
        begin[r + 1] += begin[r]
    order = np.empty(len(rows), dtype=np.int64)
    filled = begin[:-1].copy()
    for k in range(len(rows)):
        order[filled[rows[k]]] = k
        filled[rows[k]] += 1
    acc = np.zeros(points + width)
    moment = np.empty(points)
    frames, sums = np.empty((3, DEPTH), dtype=np.int64), np.empty(DEPTH)
    out = np.empty(n_rows)
    for r in range(n_rows):
        acc[:] = 0.0
        for j in range(begin[r], begin[r + 1]):
            k = order[j]
            w, degree = which[k], degrees[k]
            start = starts[w]
            for p in range(width):
                v = values[w, p]
                v = min(degree, v) if implication == 0 else degree * v
                if aggregation == 0:
                    acc[start + p] = max(acc[start + p], v)
                else:
                    acc[start + p] += v
        for p in range(points):
            moment[p] = acc[p] * grid[p]
        den = pairwise_sum(acc, points, frames, sums)
        out[r] = pairwise_sum(moment, points, frames, sums) / den if den != 0.0 else np.nan
    return out
