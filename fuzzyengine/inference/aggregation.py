"""Aggregation and defuzzification: firings → crisp outputs, NaN where no rule fired.

Mamdani outputs aggregate each firing rule's implicated output set with the aggregation S-norm
on the output's grid and defuzzify it (eqs. 12-13); each firing touches only the grid points
of its set's support.  Weighted methods (Takagi-Sugeno, singletons, per-rule sets, Tsukamoto)
take weighted means of the fired values; ``centroid_exact`` integrates the clipped segments.
Per-rule set centres may be replaced by the caller's (a learner, eq. 26) without recompiling.
The policies (``no_rule_fired``) are applied by :mod:`fuzzyengine.inference.evaluation`.
"""

from __future__ import annotations

import numpy as np

from ..arrays import Array
from ..compiler.tables import RULE_SET, BehaviourTables, OutputTables
from ..errors import InputError
from ..fuzzy.defuzzifiers import DEFUZZIFIERS, centroid_exact, implicate, set_segments
from ..fuzzy.norms import SNORMS, TNORMS, apply_hedges
from ..fuzzy.shapes import SHAPES, rule_set_params, rule_set_rows, support
from .compiled import centroid_outputs, covers
from .firing import Firing

__all__ = ["aggregate_grid", "dense_weighted", "fired_entries", "move_rule_sets", "raw_outputs",
           "rule_rows"]



def _own_sets(tables: BehaviourTables, o: int, rules: Array, centres: Array) -> Array:
    out = tables.outputs[o]
    return rule_set_params(str(out.set_shape), centres[rules, o], out.half_width)


def _compiled_windows(out: OutputTables, rules: Array) -> tuple[Array, Array]:
    """The listed rules' compiled windows, the columns no compiled set reaches left out."""
    return out.window_start[rules], out.window[:, :out.window_used].take(rules, axis=0)


def _windows(tables: BehaviourTables, o: int, rules: Array, centres: Array | None
             ) -> tuple[Array, Array]:
    """Start (F,) and values (F, W) of each firing rule's set on the grid of output ``o``
    (recomputed for per-rule sets when the caller gives its own ``centres``; the compiled
    ones without their columns of zeros); fresh arrays, which the caller may write into.
    (Rows are gathered by ``take``: 3x faster than indexing with an array.)"""
    out = tables.outputs[o]
    if centres is None or out.set_shape is None:
        return _compiled_windows(out, rules)
    own = out.rule_term[rules] == RULE_SET
    if not own.any():
        return _compiled_windows(out, rules)
    starts, window = out.window_start[rules], out.window.take(rules, axis=0)
    params = _own_sets(tables, o, rules[own], centres)
    grid, width = out.grid, window.shape[1]
    dx = grid[1] - grid[0] if len(grid) > 1 else 1.0
    low = support(out.set_shape, params)[0]
    first = np.clip(np.floor((low - grid[0]) / dx), 0, len(grid) - 1)
    first = np.where(np.isfinite(first), first, 0).astype(np.int64)
    index = first[:, None] + np.arange(width)
    xs = np.append(grid, np.full(width, grid[-1]))[index]
    values = SHAPES[out.set_shape].kernel(xs.T, params, np.ones(len(params))).T
    values[index >= len(grid)] = 0.0
    starts[own], window[own] = first, values  # (gathered: copies of the tables' rows)
    return starts, window


def rule_rows(tables: BehaviourTables, o: int, rules: Array, centres: Array | None) -> Array:
    """Each listed rule's set on the grid of output ``o``, (len(rules), P)."""
    lo, hi = tables.consequents.grid_offsets[o], tables.consequents.grid_offsets[o + 1]
    rows = tables.consequents.rule_grid[rules, lo:hi]
    if centres is not None:
        move_rule_sets(tables, o, rules, centres, rows)
    return rows


def move_rule_sets(tables: BehaviourTables, o: int, rules: Array, centres: Array, rows: Array
                   ) -> None:
    """Write into ``rows`` (len(rules), P) the per-rule sets of output ``o`` at ``centres``
    (R, O), for the listed rules that have one; the others' rows are left as they are."""
    out = tables.outputs[o]
    if out.set_shape is None:
        return
    own = out.rule_term[rules] == RULE_SET
    if own.all():  # a learner's rule base: every rule its own set, no mask to apply
        rows[:] = rule_set_rows(out.set_shape, out.grid, centres[rules, o], out.half_width)
    elif own.any():
        rows[own] = rule_set_rows(out.set_shape, out.grid, centres[rules[own], o], out.half_width)


def fired_entries(tables: BehaviourTables, o: int, f: Firing) -> tuple[Array, Array, Array]:
    """The firings of rules that set output ``o``, consequent hedges applied to the degree;
    ``f``'s own arrays (to be read, not written) where every rule sets it, unhedged."""
    out = tables.outputs[o]
    if not out.rule_hedges and bool((out.rule_term >= RULE_SET).all()):
        return f.rows, f.rules, f.degrees  # nothing to leave out: no copies of every firing
    mine = out.rule_term[f.rules] >= RULE_SET
    rows, rules, degrees = f.rows[mine], f.rules[mine], f.degrees[mine]
    for rule, hedges in out.rule_hedges:
        at = rules == rule
        degrees[at] = apply_hedges(hedges, degrees[at])
    return rows, rules, degrees


def _distinct_rules(rules: Array, n_rules: int) -> Array:
    """The rule numbers in ``rules``, once each, ascending (``np.unique``'s result, by counting:
    rule numbers are small, and the batch path asks for them per chunk)."""
    found: Array = np.flatnonzero(np.bincount(rules, minlength=n_rules))
    return found


SCATTER_COST = 15
"""Rough cost of one scattered grid point (index, implication, ``np.maximum.at``) in dense
passes: :func:`_dense_pays` weighs the two ways of aggregating by max."""


def _dense_pays(tables: BehaviourTables, o: int, f: Firing, rules: Array, centres: Array | None
                ) -> bool:
    """Whether max aggregation of output ``o`` is cheaper rule by rule over whole rows (few
    rules: two passes over (N, P) per rule) than scattering each firing's window; only for the
    compiled sets (no moved centres) and no consequent hedges."""
    out = tables.outputs[o]
    if (tables.consequents.aggregation != "max" or out.rule_hedges or not len(rules)
            or (centres is not None and out.set_shape is not None)):
        return False
    distinct = len(_distinct_rules(rules, tables.n_rules))
    return bool(2 * distinct * f.n_rows * len(out.grid) <= SCATTER_COST * len(rules) * out.window.shape[1])


def _dense_max(tables: BehaviourTables, o: int, n_rows: int, fired: tuple[Array, Array, Array]
               ) -> Array:
    """Max aggregation of output ``o``, (N, P), as the fold over fired rules of T(degree, set)
    on whole rows (degree 0 where a rule did not fire: T(0, set) = 0, the empty grid's value);
    max is exact in any order, so this equals the scattered windows bit for bit."""
    rows, rules, degrees = fired
    implication = TNORMS[tables.consequents.implication].binary
    lo, hi = tables.consequents.grid_offsets[o], tables.consequents.grid_offsets[o + 1]
    acc = np.zeros((n_rows, hi - lo))
    implied = np.empty_like(acc)  # min and product write here: no array allocated per rule
    column = np.zeros((n_rows, 1))
    for rule in _distinct_rules(rules, tables.n_rules):
        at = rules == rule
        column[:] = 0.0
        column[rows[at], 0] = degrees[at]
        sets = tables.consequents.rule_grid[rule, lo:hi]
        if isinstance(implication, np.ufunc):
            implication(column, sets, out=implied)
        else:
            implied = implication(column, sets)
        np.maximum(acc, implied, out=acc)
    return acc


def aggregate_grid(tables: BehaviourTables, o: int, f: Firing, centres: Array | None) -> Array:
    """The aggregated set of output ``o`` on its grid, (N, P): S-fold of T(degree, set)."""
    rows, rules, degrees = fired_entries(tables, o, f)
    implication = TNORMS[tables.consequents.implication].binary
    grid = tables.outputs[o].grid
    if _dense_pays(tables, o, f, rules, centres):
        return _dense_max(tables, o, f.n_rows, (rows, rules, degrees))
    if tables.consequents.aggregation in ("max", "unbounded_sum"):
        starts, window = _windows(tables, o, rules, centres)
        width = len(grid) + window.shape[1]
        acc = np.zeros(f.n_rows * width)
        flat = (rows * width + starts)[:, None] + np.arange(window.shape[1])
        at = np.maximum.at if tables.consequents.aggregation == "max" else np.add.at
        if isinstance(implication, np.ufunc):  # into the windows (a fresh gather): no new array
            implied = implication(degrees[:, None], window, out=window)
        else:
            implied = implication(degrees[:, None], window)
        at(acc, flat.ravel(), implied.ravel())
        return acc.reshape(f.n_rows, width)[:, :len(grid)]
    snorm = SNORMS[tables.consequents.aggregation].binary
    acc = np.zeros((f.n_rows, len(grid)))
    for rule in _distinct_rules(rules, tables.n_rules):
        at = rules == rule
        sets = rule_rows(tables, o, np.array([rule]), centres)
        acc[rows[at]] = snorm(acc[rows[at]], implication(degrees[at, None], sets))
    return acc


def _weighted(tables: BehaviourTables, o: int, f: Firing, centres: Array, x: Array) -> Array:
    """Weighted average/sum of output ``o``: firings of the same named term merge by the
    aggregation S-norm (fuzzylite 8); per-rule sets count one by one at their centres."""
    out = tables.outputs[o]
    rows, rules, degrees = fired_entries(tables, o, f)
    term = out.rule_term[rules]
    named = term >= 0
    merged = np.zeros((f.n_rows, len(out.term_names)))
    if tables.consequents.aggregation in ("max", "unbounded_sum"):
        at = np.maximum.at if tables.consequents.aggregation == "max" else np.add.at
        at(merged, (rows[named], term[named]), degrees[named])
    else:
        snorm = SNORMS[tables.consequents.aggregation].binary
        for rule in _distinct_rules(rules[named], tables.n_rules):
            k = np.flatnonzero(rules == rule)
            merged[rows[k], term[k]] = snorm(merged[rows[k], term[k]], degrees[k])
    g_rows, g_terms = np.nonzero(merged > 0)
    if out.method == "tsukamoto":
        z = _tsukamoto(out, g_terms, merged[g_rows, g_terms])
    elif tables.kind == "takagi_sugeno":
        z = SHAPES["linear"].kernel(x, out.term_values, out.term_heights)[g_rows, g_terms]
    else:
        z = out.term_centres[g_terms]
    own = ~named
    kernel = DEFUZZIFIERS[out.method].kernel
    assert kernel is not None
    return kernel(np.concatenate([g_rows, rows[own]]),
                  np.concatenate([merged[g_rows, g_terms], degrees[own]]),
                  np.concatenate([z, centres[rules[own], o]]), f.n_rows)


def dense_weighted(tables: BehaviourTables, mu: Array, x: Array) -> Array:
    """Raw outputs (N, O) of weighted outputs whose consequents are all named terms
    (``dense_weighted`` tables), from dense strengths ``mu`` (N, R) and the inputs ``x``.

    :func:`_weighted`'s arithmetic column by column, with no scatter: each term's firings,
    consequent hedges applied, merge by max, or by a sum in the rules' firing order
    (``fire_order``, as :func:`~.one_sample.python_weighted` sums them); a Tsukamoto term's
    value is where it reaches its merged degree (over a contiguous column, as the sparse
    path's); then the fired terms' w z and w add up in term order, from 0.0, as
    ``np.bincount`` adds the sparse entries."""
    one = tables.one_sample
    by_sum = tables.consequents.aggregation == "unbounded_sum"
    raw = np.empty((len(mu), len(tables.outputs)))
    for o, out in enumerate(tables.outputs):
        z = SHAPES["linear"].kernel(x, out.term_values, out.term_heights) \
            if tables.kind == "takagi_sugeno" else None
        num, den = np.zeros(len(mu)), np.zeros(len(mu))
        by_term: dict[int, list[int]] = {}  # each term's rules, in firing order
        for r in one.fire_order:
            if one.rule_terms[o][r] >= 0:
                by_term.setdefault(one.rule_terms[o][r], []).append(r)
        finite = out.method != "tsukamoto" and bool(np.isfinite(out.term_centres if z is None
                                                                else z).all())
        hedged = dict(out.rule_hedges)
        for t, rules in sorted(by_term.items()):
            w = _hedged_column(mu, rules[0], hedged)
            for r in rules[1:]:
                w = w + _hedged_column(mu, r, hedged) if by_sum \
                    else np.maximum(w, _hedged_column(mu, r, hedged))
            value = z[:, t] if z is not None else _term_inverse(out, t, np.ascontiguousarray(w)) \
                if out.method == "tsukamoto" else out.term_centres[t]
            if finite:  # an unfired term (w = 0) adds +-0.0 to both sums: they stay as they are
                num += w * value
                den += w
                continue
            fired = w > 0  # the sums grow in place where a term fired
            with np.errstate(invalid="ignore"):  # 0 w times an infinite z where not fired
                np.add(num, w * value, out=num, where=fired)
            np.add(den, w, out=den, where=fired)
        with np.errstate(divide="ignore", invalid="ignore"):
            total = num if out.method == "weighted_sum" else num / den
        raw[:, o] = np.where(den != 0.0, total, np.nan)
    return raw


def _hedged_column(mu: Array, r: int, hedged: dict[int, tuple[str, ...]]) -> Array:
    """Rule ``r``'s strengths (N,) from ``mu`` (N, R), its consequent's ``hedged`` applied where
    it fired (as :func:`fired_entries` hedges the fired entries: ``not`` of 0 stays 0), on a
    contiguous copy as theirs (a ufunc's loop may differ for strided input)."""
    if r not in hedged:
        return mu[:, r]
    column = np.ascontiguousarray(mu[:, r])
    out: Array = np.where(column > 0, apply_hedges(hedged[r], column), 0.0)
    return out


def _tsukamoto(out: OutputTables, terms: Array, degrees: Array) -> Array:
    """Tsukamoto's values (M,): where each fired term (``terms`` (M,)) reaches its degree."""
    z = np.empty(len(terms))
    for t in np.unique(terms):
        at = terms == t
        z[at] = _term_inverse(out, int(t), degrees[at])
    return z


def _term_inverse(out: OutputTables, t: int, degrees: Array) -> Array:
    """Where output ``out``'s monotonic term ``t`` reaches each of ``degrees`` (M,) (any value
    where a degree is 0: the caller leaves those out)."""
    inverse = SHAPES[out.term_shapes[t]].inverse
    assert inverse is not None  # the compiler admits monotonic shapes only
    params = np.asarray(out.term_params[t], dtype=float)[None, :]  # broadcast over the degrees
    z: Array = inverse(params, degrees, out.term_heights[t:t + 1])
    return z


def _exact(tables: BehaviourTables, o: int, f: Firing, centres: Array) -> Array:
    """``centroid_exact`` of output ``o``, row by row."""
    out = tables.outputs[o]
    rows, rules, degrees = fired_entries(tables, o, f)
    result = np.full(f.n_rows, np.nan)
    low, high = out.universe
    for row in np.unique(rows):
        at = np.flatnonzero(rows == row)
        pieces = []
        for k, rule in enumerate(rules[at]):
            t = out.rule_term[rule]
            shape, params, height = (out.term_shapes[t], out.term_params[t], out.term_heights[t]) if t >= 0 \
                else (str(out.set_shape), tuple(_own_sets(tables, o, np.array([rule]), centres)[0]), 1.0)
            pieces.append((k, set_segments(shape, params, float(height), low, high)))
        owner = np.concatenate([np.full(len(s[0]), k) for k, s in pieces])
        segments = tuple(np.concatenate([s[j] for _, s in pieces]) for j in range(4))
        clipped, source = implicate(segments, degrees[at][owner], tables.consequents.implication)  # type: ignore[arg-type]
        result[row] = centroid_exact(clipped, owner[source], len(at), tables.consequents.aggregation)
    return result


def _compiled_centroid(tables: BehaviourTables, o: int, f: Firing, centres: Array | None) -> Array:
    """The centroid of output ``o`` by the compiled loop (:mod:`.compiled`), from each
    firing's window: the compiled ones, or those of the caller's ``centres``."""
    rows, rules, degrees = fired_entries(tables, o, f)
    out = tables.outputs[o]
    if centres is not None and out.set_shape is not None and (out.rule_term[rules] == RULE_SET).any():
        windows = _windows(tables, o, rules, centres)
        which = np.arange(len(rules))
    else:
        windows, which = (out.window_start, out.window), rules
    return centroid_outputs((rows, which, degrees), f.n_rows, windows, out.grid,
                            (tables.consequents.implication, tables.consequents.aggregation))


def raw_outputs(tables: BehaviourTables, f: Firing, centres: Array | None, x: Array | None,
                backend: str = "numpy") -> Array:
    """Raw outputs (N, O): NaN where no rule fired (policies are applied by the caller).
    ``backend="numba"``: the outputs :func:`~.compiled.covers` take the compiled loop."""
    result = np.empty((f.n_rows, len(tables.outputs)))
    used = tables.consequents.centres if centres is None else np.asarray(centres, dtype=float)
    for o, out in enumerate(tables.outputs):
        kind = DEFUZZIFIERS[out.method].kind
        if backend == "numba" and covers(out.method, tables.consequents.implication,
                                        tables.consequents.aggregation):
            result[:, o] = _compiled_centroid(tables, o, f, centres)
        elif kind == "grid":
            defuzzify = DEFUZZIFIERS[out.method].kernel
            assert defuzzify is not None
            result[:, o] = defuzzify(out.grid, aggregate_grid(tables, o, f, centres))
        elif kind == "weighted":
            if x is None and tables.kind == "takagi_sugeno":
                raise InputError(f"behaviour '{tables.name}': Takagi-Sugeno outputs need the inputs")
            result[:, o] = _weighted(tables, o, f, used, x if x is not None else np.zeros((f.n_rows, 0)))
        else:
            result[:, o] = _exact(tables, o, f, used)
    return result
