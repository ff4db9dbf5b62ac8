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

import numpy as np

from ..arrays import Array
from ..compiler.tables import BehaviourTables
from ..fuzzy.defuzzifiers import DEFUZZIFIERS
from ..fuzzy.norms import TNORMS, aggregate
from .aggregation import rule_rows

__all__ = ["inside_universes", "single_firing", "single_outputs"]



def inside_universes(tables: BehaviourTables, x: Array) -> list[float] | None:
    """The inputs as floats if all are inside their universes (else None: the batch policy
    code handles the rest)."""
    values: list[float] = x.tolist()
    for v, (low, high) in zip(values, tables.one_sample.universe_list, strict=True):
        if not low <= v <= high:
            return None
    return values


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
    rules = rule[hit]
    strength = degree[hit] if tables.premises.unit_weights else degree[hit] * tables.premises.weights[rules]
    if tables.premises.threshold > 0:
        keep = strength >= tables.premises.threshold
        return rules[keep], strength[keep]
    return rules, strength


def single_outputs(tables: BehaviourTables, rules: Array, strength: Array,
                    centres: Array | None) -> Array:
    """Raw outputs (O,) of the fast path: every output's grid aggregated at once."""
    sets = tables.consequents.rule_grid[rules]
    if centres is not None:
        for o in range(len(tables.outputs)):
            sets[:, tables.consequents.grid_offsets[o]:tables.consequents.grid_offsets[o + 1]] = \
                rule_rows(tables, o, rules, np.asarray(centres, dtype=float))
    implied = TNORMS[tables.consequents.implication].binary(strength[:, None], sets)
    aggregated = aggregate(tables.consequents.aggregation, implied)
    moment = aggregated * tables.consequents.grids
    bounds = tables.consequents.grid_offsets.tolist()
    values = []
    for o, out in enumerate(tables.outputs):
        mu = aggregated[bounds[o]:bounds[o + 1]]
        if out.method in ("centroid", "centroid_midpoint"):
            area = float(mu.sum())  # the arithmetic of defuzzifiers.centroid, for equal results
            values.append(float(moment[bounds[o]:bounds[o + 1]].sum()) / area if area else math.nan)
        else:
            kernel = DEFUZZIFIERS[out.method].kernel
            assert kernel is not None
            values.append(float(kernel(out.grid, mu)))
    return np.array(values)
