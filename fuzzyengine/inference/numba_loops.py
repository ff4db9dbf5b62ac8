"""The loops of :mod:`.compiled`, jitted by numba (imported only when ``kernel="numba"``)."""

from __future__ import annotations

import numba  # type: ignore[import-untyped,import-not-found,unused-ignore]
import numpy as np

from ..arrays import Array

__all__ = ["cell_firing_loop", "centroid_loop", "dense_weighted_loop", "pairwise_sum",
           "single_cells_loop", "single_centroids_loop", "single_reads_loop"]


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
def _buckets(rows: Array, n_rows: int) -> tuple[Array, Array]:  # pragma: no cover (compiled)
    """Where each row's firings begin (N + 1,) in ``order``, the firings bucketed by row
    (stable); ``order`` is the identity where the rows ascend already (cell firings do), and no
    pass scatters them."""
    begin = np.zeros(n_rows + 1, dtype=np.int64)
    ascending = True
    for k in range(len(rows)):
        begin[rows[k] + 1] += 1
        ascending &= k == 0 or rows[k - 1] <= rows[k]
    for r in range(n_rows):
        begin[r + 1] += begin[r]
    if ascending:
        return begin, np.arange(len(rows))
    order = np.empty(len(rows), dtype=np.int64)
    filled = begin[:-1].copy()
    for k in range(len(rows)):
        order[filled[rows[k]]] = k
        filled[rows[k]] += 1
    return begin, order


@numba.njit(cache=True, nogil=True)
def centroid_loop(rows: Array, which: Array, degrees: Array, n_rows: int, starts: Array,
                  values: Array, grid: Array, implication: int, aggregation: int
                  ) -> Array:  # pragma: no cover (compiled)
    """:func:`.compiled.centroid_outputs`' loop: the firings bucketed by row (stable), then per
    row the fold of its firings' windows and the centroid of the first ``len(grid)`` points."""
    points, width = len(grid), values.shape[1]
    begin, order = _buckets(rows, n_rows)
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


@numba.njit(cache=True, nogil=True)
def _combinations(m: Array, term_offsets: Array) -> int:  # pragma: no cover (compiled)
    """How many combinations of non-zero terms the rows of ``m`` have, in all."""
    total = 0
    for r in range(m.shape[0]):
        combos = 1
        for i in range(len(term_offsets) - 1):
            found = 0
            for c in range(term_offsets[i], term_offsets[i + 1]):
                found += m[r, c] > 0
            combos *= found
        total += combos
    return total


@numba.njit(cache=True, nogil=True)
def _active_terms(m: Array, r: int, term_offsets: Array, active: Array,
                  counts: Array) -> bool:  # pragma: no cover (compiled)
    """Each input's non-zero terms in row ``r`` into ``active`` (ascending) and ``counts``;
    whether every input has one."""
    for i in range(len(counts)):
        counts[i] = 0
        for c in range(term_offsets[i], term_offsets[i + 1]):
            if m[r, c] > 0:
                active[i, counts[i]] = c - term_offsets[i]
                counts[i] += 1
        if counts[i] == 0:
            return False
    return True


@numba.njit(cache=True, nogil=True)
def _rule_of(key: int, lookup: Array, keys: Array, key_rules: Array) -> int:  # pragma: no cover
    """The rule of a cell key, or -1: from ``lookup``, or by searching ``keys`` without one."""
    if len(lookup):
        return int(lookup[key])
    pos = min(int(np.searchsorted(keys, key)), len(keys) - 1)
    return int(key_rules[pos]) if keys[pos] == key else -1


@numba.njit(cache=True, nogil=True)
def _advance(slot: Array, counts: Array) -> bool:  # pragma: no cover (compiled)
    """The next combination, an odometer with the last input fastest; False after the last."""
    i = len(slot) - 1
    while i >= 0:
        slot[i] += 1
        if slot[i] < counts[i]:
            return True
        slot[i] = 0
        i -= 1
    return False


@numba.njit(cache=True, nogil=True)
def _combination(m: Array, r: int, term_offsets: Array, strides: Array, active: Array,
                 slot: Array, conjunction: int) -> tuple[int, float]:  # pragma: no cover
    """The cell key and degree of row ``r``'s combination ``slot`` of active terms, the
    degree folded input by input (as numpy broadcasts the conjunction)."""
    key, degree = 0, 0.0
    for i in range(len(strides)):
        term = active[i, slot[i]]
        key += term * strides[i]
        value = m[r, term_offsets[i] + term]
        degree = value if i == 0 else (min(degree, value) if conjunction == 0
                                       else degree * value)
    return key, degree


@numba.njit(cache=True, nogil=True)
def cell_firing_loop(m: Array, term_offsets: Array, strides: Array, lookup: Array, keys: Array,
                     key_rules: Array, conjunction: int
                     ) -> tuple[Array, Array, Array]:  # pragma: no cover (compiled)
    """:func:`.compiled.cell_firing`'s loop: per row, every combination of each input's
    non-zero terms (ascending terms, the last input fastest), its key looked up and its degree
    folded input by input; kept where a rule has the key and the degree is > 0."""
    n_inputs = len(strides)
    widest = np.max(term_offsets[1:] - term_offsets[:-1])
    active = np.empty((n_inputs, widest), dtype=np.int64)
    counts, slot = np.empty(n_inputs, dtype=np.int64), np.empty(n_inputs, dtype=np.int64)
    total = _combinations(m, term_offsets)
    rows, rules, degrees = (np.empty(total, dtype=np.int64), np.empty(total, dtype=np.int64),
                            np.empty(total))
    hits = 0
    for r in range(m.shape[0]):
        if not _active_terms(m, r, term_offsets, active, counts):
            continue
        slot[:] = 0
        more = True
        while more:
            key, degree = _combination(m, r, term_offsets, strides, active, slot, conjunction)
            rule = _rule_of(key, lookup, keys, key_rules)
            if rule >= 0 and degree > 0:
                rows[hits], rules[hits], degrees[hits] = r, rule, degree
                hits += 1
            more = _advance(slot, counts)
    return rows[:hits], rules[:hits], degrees[:hits]


@numba.njit(cache=True, nogil=True)
def _fold_windows(acc: Array, rule: int, degree: float, rule_grid: Array,
                  grid_sets: tuple[Array, Array, Array], norms: tuple[int, int]
                  ) -> None:  # pragma: no cover (compiled)
    """One fired rule's sets folded into ``acc`` (every output's grid side by side): only each
    set's window (``grid_sets``: the grid bounds (O + 1,), window starts (R, O) and widths
    (O,)); the points outside it are 0, which neither max nor a sum changes."""
    bounds, starts, widths = grid_sets
    implication, aggregation = norms
    for o in range(len(widths)):
        first = bounds[o] + starts[rule, o]
        for p in range(first, min(first + widths[o], bounds[o + 1])):
            v = rule_grid[rule, p]
            v = min(degree, v) if implication == 0 else degree * v
            if aggregation == 0:
                acc[p] = max(acc[p], v)
            else:
                acc[p] += v


@numba.njit(cache=True, nogil=True)
def _grid_centroids(acc: Array, bounds: Array, grids: Array) -> Array:  # pragma: no cover
    """Each output's centroid (O,) of its part of ``acc`` by numpy's two pairwise sums; NaN
    where its area is 0."""
    moment = acc * grids
    frames, sums = np.empty((3, DEPTH), dtype=np.int64), np.empty(DEPTH)
    out = np.empty(len(bounds) - 1)
    for o in range(len(out)):
        lo, hi = bounds[o], bounds[o + 1]
        den = pairwise_sum(acc[lo:hi], hi - lo, frames, sums)
        out[o] = pairwise_sum(moment[lo:hi], hi - lo, frames, sums) / den if den != 0.0 else np.nan
    return out


@numba.njit(cache=True, nogil=True)
def single_centroids_loop(rules: Array, strengths: Array, rule_grid: Array,
                          grid_sets: tuple[Array, Array, Array], grids: Array, implication: int,
                          aggregation: int) -> Array:  # pragma: no cover (compiled)
    """:func:`.compiled.single_centroids`' loop: the fired rules' windows on every output's
    grid implicated and folded in firing order from 0 (as the batch loop folds a row), then
    each output's centroid."""
    acc = np.zeros(rule_grid.shape[1])
    for k in range(len(rules)):
        _fold_windows(acc, rules[k], strengths[k], rule_grid, grid_sets, (implication, aggregation))
    return _grid_centroids(acc, grid_sets[0], grids)


@numba.njit(cache=True, nogil=True)
def single_cells_loop(m: Array, term_offsets: Array, cells: tuple[Array, Array, Array, Array],
                      strengths: tuple[Array, float, int], rule_grid: Array,
                      grid_sets: tuple[Array, Array, Array], grids: Array,
                      norms: tuple[int, int]) -> Array:  # pragma: no cover (compiled)
    """:func:`.compiled.single_cells`' loop: one sample's cell firings (``m`` (1, C); ``cells``
    the strides, lookup, keys and key rules), as :func:`cell_firing_loop` finds them, weighed
    (``strengths``: the weights, the threshold, the conjunction) and folded as they are found,
    then each output's centroid: one call, no arrays of firings."""
    strides, lookup, keys, key_rules = cells
    weights, threshold, conjunction = strengths
    n_inputs = len(strides)
    widest = np.max(term_offsets[1:] - term_offsets[:-1])
    active = np.empty((n_inputs, widest), dtype=np.int64)
    counts, slot = np.empty(n_inputs, dtype=np.int64), np.zeros(n_inputs, dtype=np.int64)
    acc = np.zeros(rule_grid.shape[1])
    more = _active_terms(m, 0, term_offsets, active, counts)
    while more:
        key, degree = _combination(m, 0, term_offsets, strides, active, slot, conjunction)
        rule = _rule_of(key, lookup, keys, key_rules)
        more = _advance(slot, counts)
        if rule >= 0 and degree > 0:
            strength = degree * weights[rule]
            if threshold <= 0 or strength >= threshold:
                _fold_windows(acc, rule, strength, rule_grid, grid_sets, norms)
    return _grid_centroids(acc, grid_sets[0], grids)


@numba.njit(cache=True, nogil=True)
def single_reads_loop(m: Array, read_table: Array, strengths: tuple[Array, float],
                      rule_grid: Array, grid_sets: tuple[Array, Array, Array], grids: Array,
                      norms: tuple[int, int]) -> Array:  # pragma: no cover (compiled)
    """:func:`.compiled.single_reads`' loop: one sample's rules fired from its membership
    columns ``m`` (C,) by ``read_table`` (rows of rule, op, columns, -1 padding; every op a
    single column (0), the least (2) or the greatest (3) of its columns), weighed as
    :func:`~.one_sample.python_firing` weighs them (``strengths``: the weights, the
    threshold), each folded as it fires, then each output's centroid: one call."""
    weights, threshold = strengths
    acc = np.zeros(rule_grid.shape[1])
    for k in range(read_table.shape[0]):
        rule, op = read_table[k, 0], read_table[k, 1]
        degree = m[read_table[k, 2]]
        for j in range(3, read_table.shape[1]):
            column = read_table[k, j]
            if column < 0:
                break
            degree = min(degree, m[column]) if op == 2 else max(degree, m[column])
        if degree > 0.0:
            strength = degree * weights[rule]
            if strength > 0.0 and strength >= threshold:
                _fold_windows(acc, rule, strength, rule_grid, grid_sets, norms)
    return _grid_centroids(acc, grid_sets[0], grids)


@numba.njit(cache=True, nogil=True)
def _row_strengths(m: Array, i: int, premise: Array, strengths: tuple[Array, float, int],
                   mu: Array) -> None:  # pragma: no cover (compiled)
    """Row ``i``'s rule strengths into ``mu`` (R,): each conjunctive rule's degree folded over
    its ``premise`` columns (R, W) as numpy's min or product reduction folds them, left to
    right (a NaN kept, as numpy's min keeps it), weighed (``strengths``: the weights, the
    threshold, the conjunction) and kept where positive and at least the threshold."""
    weights, threshold, conjunction = strengths
    for r in range(premise.shape[0]):
        d = m[i, premise[r, 0]]
        for j in range(1, premise.shape[1]):
            v = m[i, premise[r, j]]
            if conjunction == 1:
                d *= v
            elif v < d or v != v:
                d = v
        s = d * weights[r]
        mu[r] = 0.0
        if d > 0.0 and s > 0.0 and s >= threshold:
            mu[r] = s


@numba.njit(cache=True, nogil=True)
def _weighed_terms(mu: Array, terms: Array, values: Array, by_sum: bool, w: Array
                   ) -> tuple[float, float]:  # pragma: no cover (compiled)
    """One output's sums (sum w z, sum w) on one row: the strengths ``mu`` merged per term
    (``terms`` (R,), -1 where a rule does not set it) in rule order by max or by a sum, then
    the fired terms' values ``values`` (T,) weighed in term order from 0.0."""
    w[:] = 0.0
    for r in range(len(mu)):
        t = terms[r]
        if t >= 0:  # as numpy's w + mu, max(w, mu): mu is never NaN here
            if by_sum:
                w[t] += mu[r]
            elif mu[r] > w[t]:
                w[t] = mu[r]
    num, den = 0.0, 0.0
    for t in range(len(w)):
        if w[t] > 0.0:
            num += w[t] * values[t]
            den += w[t]
    return num, den


@numba.njit(cache=True, nogil=True)
def dense_weighted_loop(m: Array, premise: Array, strengths: tuple[Array, float, int],
                        rule_terms: Array, values: Array, merge: tuple[bool, Array]
                        ) -> Array:  # pragma: no cover (compiled)
    """:func:`.compiled.dense_weighted_outputs`' loop: per row of memberships ``m`` (N, C),
    the rules' strengths (:func:`_row_strengths`), then each output's weighted average or sum
    of its terms (:func:`_weighed_terms`; ``rule_terms`` (O, R), ``values`` (O, T, N or 1),
    ``merge``: whether the aggregation sums, and per output whether it averages), as
    :func:`~.aggregation.dense_weighted` adds its columns: raw outputs (N, O), NaN where no
    rule fired."""
    by_sum, averages = merge
    out = np.empty((m.shape[0], rule_terms.shape[0]))
    mu, w = np.empty(premise.shape[0]), np.empty(values.shape[1])
    for i in range(m.shape[0]):
        _row_strengths(m, i, premise, strengths, mu)
        row = i if values.shape[2] > 1 else 0
        for o in range(rule_terms.shape[0]):
            num, den = _weighed_terms(mu, rule_terms[o], values[o, :, row], by_sum, w)
            if den == 0.0:  # statements, not a conditional expression: twice as fast here
                out[i, o] = np.nan
            elif averages[o]:
                out[i, o] = num / den
            else:
                out[i, o] = num
    return out
