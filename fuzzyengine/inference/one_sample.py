"""The single-sample fast path under :func:`fuzzyengine.inference.evaluation.infer_one`.

A simulator calls inference once a step on one input vector, where numpy's per-call cost
dominates: memberships are computed in plain Python with each shape's scalar kernel, only the
combinations of each input's few non-zero terms are looked up in the cell table, and every
output's grid is aggregated at once.  Each function returns None where the batch path must
take over (an input outside its universe, more active terms than the compiled slots); the
results equal ``evaluate`` on one row.
"""

from __future__ import annotations

import math
from operator import le

import numpy as np

from ..arrays import Array
from ..compiler.tables import AND, NOT, PUSH, RULE_SET, BehaviourTables
from ..fuzzy.defuzzifiers import DEFUZZIFIERS
from ..fuzzy.norms import SNORMS, TNORMS, aggregate
from ..fuzzy.shapes.basic import linear_value
from .aggregation import move_rule_sets
from .compiled import (
    cell_firing,
    covers,
    fires_cells,
    per_tables,
    single_cells,
    single_centroids,
    single_reads,
)
from .firing import python_memberships

__all__ = ["compiled_cell_firing", "compiled_reads", "compiled_single", "fuses", "inside_universes",
           "python_firing", "python_weighted", "single_firing", "single_outputs", "single_values"]



def inside_universes(tables: BehaviourTables, x: Array | list[float]) -> list[float] | None:
    """The inputs as floats if all are inside their universes (else None: the batch policy
    code handles the rest)."""
    values: list[float] = x.tolist() if isinstance(x, np.ndarray) else x
    one = tables.one_sample  # maps of operator.le: a NaN is inside no universe
    inside = all(map(le, one.universe_lows, values)) and all(map(le, values, one.universe_highs))
    return values if inside else None


def _run(code: tuple[tuple[int, int], ...], m: list[float]) -> float:
    """One rule's degree: its postfix program on the memberships (min for AND, max for OR, as
    the batch path's min/max reductions: exact, so order does not matter)."""
    stack: list[float] = []
    for op, arg in code:
        if op == PUSH:
            stack.append(m[arg])
        elif op == NOT:
            stack.append(1.0 - stack.pop())
        else:
            top = stack[-arg:]
            del stack[-arg:]
            stack.append(min(top) if op == AND else max(top))
    return stack.pop()


def python_firing(tables: BehaviourTables, x: list[float]
                  ) -> tuple[list[int], list[float]] | None:
    """(rules, strengths) of one sample, fired in plain Python (``python_single`` rule bases):
    each rule's columns read at once where its program allows (``rule_reads``), with the batch
    path's weight and threshold, in its order (``fire_order``); None where
    :func:`python_memberships` is."""
    m = python_memberships(tables, x)
    if m is None:
        return None
    one = tables.one_sample
    threshold = tables.premises.threshold
    rules, strengths = [], []
    for r, op, read in one.rule_reads:
        if read is None:
            degree = _run(one.rule_codes[r], m)
        else:
            degree = read(m) if op == PUSH else min(read(m)) if op == AND else max(read(m))
        if degree > 0.0:
            degree = degree * one.weight_list[r]
            if degree > 0.0 and degree >= threshold:
                rules.append(r)
                strengths.append(degree)
    return rules, strengths


def single_firing(tables: BehaviourTables, x: list[float]) -> tuple[Array, Array] | None:
    """(rules, strengths) firing on one sample by the cell table, in plain Python where numpy
    would cost more than it saves; None if a term count exceeds the compiled slots."""
    width = tables.cells.slot_width
    keys: list[int] = []
    mus: list[float] = []
    for value, terms in zip(x, tables.one_sample.scalar_terms, strict=True):
        before = len(keys)
        for key, scalar, params, height in terms:
            mu = scalar(value, params, height)
            if mu > 0.0:
                keys.append(key)
                mus.append(mu)
        pad = width - (len(keys) - before)
        if pad < 0:
            return None
        keys += [0] * pad
        mus += [0.0] * pad
    cells = np.array(keys)[tables.cells.combos].sum(axis=0)
    degree = TNORMS[tables.premises.conjunction].reduce(np.array(mus)[tables.cells.combos], axis=0)
    rule = tables.cells.lookup[cells]
    hit = ((rule >= 0) & (degree > 0)).nonzero()[0]
    return _weighed(tables, rule[hit], degree[hit])


def compiled_cell_firing(tables: BehaviourTables, x: list[float]) -> tuple[Array, Array] | None:
    """:func:`single_firing` by the numba backend's cell loop (:func:`~.compiled.cell_firing`)
    on the plain-Python memberships; None where those are (the batch path takes over)."""
    if not fires_cells(tables.premises.conjunction):
        return single_firing(tables, x)
    m = python_memberships(tables, x)
    if m is None:
        return None
    cells = tables.cells
    _, rules, degrees = cell_firing(np.array([m]), tables.inputs.term_offsets,
                                    (cells.strides, cells.lookup, cells.keys, cells.rules),
                                    tables.premises.conjunction)
    return _weighed(tables, rules, degrees)


@per_tables
def fuses(tables: BehaviourTables) -> bool:
    """Whether the numba backend fires and defuzzifies one sample in one compiled call
    (:func:`compiled_single`): a ``fast_single`` grid rule base of centroids under norms the
    loops cover."""
    consequents = tables.consequents
    return (tables.one_sample.fast_single and not tables.one_sample.weighted_single
            and fires_cells(tables.premises.conjunction)
            and all(covers(out.method, consequents.implication, consequents.aggregation)
                    for out in tables.outputs))


def compiled_single(tables: BehaviourTables, x: list[float]) -> list[float] | None:
    """Raw outputs (O,) of one sample by :func:`~.compiled.single_cells` on the plain-Python
    memberships (:func:`fuses` tables); None where those are (the batch path takes over)."""
    m = python_memberships(tables, x)
    return None if m is None else single_cells(m, tables)


def compiled_reads(tables: BehaviourTables, x: list[float]) -> list[float] | None:
    """Raw outputs (O,) of one sample by :func:`~.compiled.single_reads` on the plain-Python
    memberships (:func:`~.compiled.reads_fuse` tables); None where those are."""
    m = python_memberships(tables, x)
    return None if m is None else single_reads(m, tables)


def _weighed(tables: BehaviourTables, rules: Array, degree: Array) -> tuple[Array, Array]:
    """The fired rules and their strengths: degrees times weights, at least the threshold."""
    strength = degree if tables.premises.unit_weights else degree * tables.premises.weights[rules]
    if tables.premises.threshold > 0:
        keep = strength >= tables.premises.threshold
        return rules[keep], strength[keep]
    return rules, strength


def single_outputs(tables: BehaviourTables, rules: Array, strength: Array,
                    centres: Array | None) -> Array:
    """Raw outputs (O,) of the fast path: every output's grid aggregated at once."""
    return np.array(single_values(tables, rules, strength, centres))


def single_values(tables: BehaviourTables, rules: Array, strength: Array,
                  centres: Array | None, backend: str = "numpy") -> list[float]:
    """:func:`single_outputs` as a list of floats; ``backend="numba"``: by the compiled loop
    (:func:`~.compiled.single_centroids`) where every output is a centroid it covers."""
    consequents = tables.consequents
    if backend == "numba" and centres is None and all(
            covers(out.method, consequents.implication, consequents.aggregation)
            for out in tables.outputs):
        return single_centroids((rules, strength), consequents)
    sets = consequents.rule_grid[rules]
    if centres is not None:
        moved = np.asarray(centres, dtype=float)
        for o in range(len(tables.outputs)):  # written into its columns of ``sets`` (a view)
            move_rule_sets(tables, o, rules, moved,
                           sets[:, consequents.grid_offsets[o]:consequents.grid_offsets[o + 1]])
    implied = TNORMS[consequents.implication].binary(strength[:, None], sets)
    aggregated = SNORMS[consequents.aggregation].reduce(implied, axis=0) if len(rules) \
        else aggregate(consequents.aggregation, implied)
    moment = aggregated * consequents.grids
    bounds = tables.one_sample.grid_bounds
    values = []
    for o, out in enumerate(tables.outputs):
        mu = aggregated[bounds[o]:bounds[o + 1]]
        if out.method in ("centroid", "centroid_midpoint"):
            # the arithmetic of defuzzifiers.centroid (ndarray.sum is np.add.reduce), for equal results
            area = float(np.add.reduce(mu))
            values.append(float(np.add.reduce(moment[bounds[o]:bounds[o + 1]])) / area
                          if area else math.nan)
        else:
            kernel = DEFUZZIFIERS[out.method].kernel
            assert kernel is not None
            values.append(float(kernel(out.grid, mu)))
    return values


def python_weighted(tables: BehaviourTables, rules: list[int], strengths: list[float],
                    x: list[float], centres: Array | None) -> list[float]:
    """Raw outputs (O,) of weighted outputs (``weighted_single``) in plain Python, with the
    arithmetic of :func:`~fuzzyengine.inference.aggregation._weighted`: firings of a named
    term merge by max or sum in firing order, the merged terms count in term order, then the
    per-rule sets in firing order; each sum runs from 0.0 in that order, as ``np.bincount``.
    NaN where nothing fired for an output."""
    one = tables.one_sample
    by_sum = tables.consequents.aggregation == "unbounded_sum"
    used = one.centre_list if centres is None else np.asarray(centres, dtype=float).tolist()
    values = []
    for o, out in enumerate(tables.outputs):
        terms = one.rule_terms[o]
        merged: dict[int, float] = {}
        own: list[tuple[float, float]] = []
        for r, degree in zip(rules, strengths, strict=True):
            t = terms[r]
            if t >= 0:
                before = merged.get(t, 0.0)
                merged[t] = before + degree if by_sum else max(before, degree)
            elif t == RULE_SET:
                own.append((degree, used[r][o]))
        if tables.kind == "takagi_sugeno":
            values_of = out.term_values.tolist()
            z = {t: linear_value(x, values_of[t]) for t in merged}
        else:
            z = dict(enumerate(out.term_centres.tolist()))
        entries = [(merged[t], z[t]) for t in sorted(merged) if merged[t] > 0.0] + own
        num = den = 0.0
        for w, v in entries:
            num += w * v
            den += w
        if den == 0.0:
            values.append(math.nan)
        else:
            values.append(num / den if out.method == "weighted_average" else num)
    return values
