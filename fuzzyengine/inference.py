"""Inference: pure functions of (tables, inputs) giving firing strengths and crisp outputs.

A rule's firing strength is its premise under the block's conjunction/disjunction (eqs. 8-11,
15, 16: min over the premises in the paper) times its weight, kept only if it reaches the
activation threshold.  Mamdani outputs aggregate each firing rule's implicated output set with
the aggregation S-norm and defuzzify it (eqs. 12-13); Takagi-Sugeno outputs take weighted means.

Only rules that fire cost anything: firings are kept sparse (row, rule, strength), found for
grid rule bases by looking up the combinations of each input's few non-zero terms, and each
firing touches only the grid points of its set's support.  :func:`infer_one` is the
single-sample fast path a simulator calls every step; it equals ``evaluate`` on one row.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .defuzzifiers import DEFUZZIFIERS, centroid_exact, implicate, set_segments
from .errors import InputError, NoRuleFiredError
from .norms import SNORMS, TNORMS, apply_hedges
from .shapes import SHAPES, rule_set_params, support
from .tables import AND, NOT, PUSH, RULE_SET, BehaviourTables, OutputTables

__all__ = ["Evaluation", "Firing", "aggregate_grid", "apply_no_fire_policy",
           "apply_range_policy", "as_batch", "defuzzify", "evaluate", "fired_entries", "firing",
           "infer_one", "inputs_from_mapping", "memberships"]

Array = npt.NDArray[Any]
ROW_BUDGET = 1 << 21
"""Rows are processed in chunks so that no intermediate array exceeds about this many items."""


@dataclass(frozen=True, eq=False)
class Firing:
    """Firing strengths in sparse form: ``degrees[k]`` of rule ``rules[k]`` on row ``rows[k]``
    (only strengths > 0; a row with a NaN input under ``evaluate`` fires nothing)."""

    rows: Array
    rules: Array
    degrees: Array
    n_rows: int
    n_rules: int

    def dense(self) -> Array:
        """The strengths as an (N, R) array."""
        out = np.zeros((self.n_rows, self.n_rules))
        out[self.rows, self.rules] = self.degrees
        return out


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Outputs (N, O) of a batch, and the firing that produced them."""

    outputs: Array
    firing: Firing

    @property
    def strengths(self) -> Array:
        """Rule firing degrees after weight and threshold, (N, R)."""
        return self.firing.dense()


def inputs_from_mapping(tables: BehaviourTables, values: Mapping[str, float]) -> Array:
    """The input vector (I,) from a {name: value} mapping; every input, nothing else."""
    missing = [n for n in tables.input_names if n not in values]
    unknown = [n for n in values if n not in tables.input_names]
    if missing or unknown:
        raise InputError(f"behaviour '{tables.name}' takes inputs {', '.join(tables.input_names)}; "
                         + (f"missing {', '.join(missing)}" if missing else "")
                         + ("; " if missing and unknown else "")
                         + (f"unknown {', '.join(unknown)}" if unknown else ""))
    return np.array([float(values[n]) for n in tables.input_names])


def as_batch(tables: BehaviourTables, inputs: Array) -> Array:
    """Inputs as a float batch (N, I); a single vector (I,) becomes one row."""
    x = np.asarray(inputs, dtype=float)
    if x.ndim == 1:
        x = x[None, :]
    if x.ndim != 2 or x.shape[1] != len(tables.input_names):
        raise InputError(f"behaviour '{tables.name}' takes arrays of shape (N, "
                         f"{len(tables.input_names)}) ({', '.join(tables.input_names)}); "
                         f"found shape {np.shape(inputs)}")
    return x


def apply_range_policy(tables: BehaviourTables, x: Array) -> Array:
    """Inputs (N, I) under the behaviour's ``out_of_range`` policy (InputError naming the input,
    value and universe for ``error``; clipped for ``clamp``; as given for ``evaluate``)."""
    low, high = tables.universes[:, 0], tables.universes[:, 1]
    action = tables.range_action
    if action != "evaluate" and np.isnan(x).any():
        row, col = np.argwhere(np.isnan(x))[0]
        raise InputError(f"behaviour '{tables.name}': input '{tables.input_names[col]}' is NaN "
                         f"(row {row}); NaN inputs are only allowed with out_of_range: evaluate")
    outside = (x < low) | (x > high)
    if not outside.any():
        return x
    row, col = np.argwhere(outside)[0]
    where = (f"input '{tables.input_names[col]}' = {x[row, col]:g} is outside its universe "
             f"[{low[col]:g}, {high[col]:g}]")
    if action == "error":
        raise InputError(f"behaviour '{tables.name}': {where} (row {row}; out_of_range: error)")
    if tables.range_warn:
        warnings.warn(f"behaviour '{tables.name}': {where} ({int(outside.sum())} value(s) out of "
                      f"range; out_of_range: {action})", stacklevel=3)
    return np.clip(x, low, high) if action == "clamp" else x


def memberships(tables: BehaviourTables, x: Array) -> Array:
    """Membership columns (N, C): base terms, derived (hedged) atoms, then a column of ones."""
    m = np.empty((len(x), tables.ones_column + 1))
    for g in tables.groups:
        m[:, g.columns] = SHAPES[g.shape].kernel(x[:, g.inputs], g.params, g.heights)
    first = int(tables.term_offsets[-1])
    for j, (base, hedges) in enumerate(zip(tables.derived_base, tables.derived_hedges)):
        m[:, first + j] = apply_hedges(hedges, m[:, base])
    m[:, -1] = 1.0
    return m


def _program_degrees(tables: BehaviourTables, m: Array) -> Array:
    """Degrees (N, Rp) of the rules compiled to premise programs (stack machine)."""
    out = np.empty((len(m), len(tables.program_rules)))
    conj, disj = TNORMS[tables.conjunction], SNORMS[tables.disjunction]
    for j in range(len(tables.program_rules)):
        stack: list[Array] = []
        for op, arg in tables.program[tables.program_starts[j]:tables.program_starts[j + 1]]:
            if op == PUSH:
                stack.append(m[:, arg])
            elif op == NOT:
                stack.append(1.0 - stack.pop())
            else:
                operands = np.stack(stack[-arg:])
                del stack[-arg:]
                stack.append((conj if op == AND else disj).reduce(operands, axis=0))
        out[:, j] = stack.pop()
    return out


def _dense_degrees(tables: BehaviourTables, m: Array, rules: Array) -> Array:
    """Degrees (N, len(rules)) of conjunctive rules read straight from the premise matrix."""
    cols = np.where(tables.premise[rules] < 0, tables.ones_column, tables.premise[rules])
    return TNORMS[tables.conjunction].reduce(m[:, cols], axis=2)


DENSE_ITEMS = 8192
"""Below this many (row, rule) pairs, reading the premise matrix densely costs fewer numpy calls
than enumerating active cells (a learner stepping a few agents); the results are identical."""


def _cells_apply(tables: BehaviourTables) -> bool:
    """Whether the rules have a cell table worth enumerating (few combinations per rule)."""
    return len(tables.cell_rules) > 0 and math.prod(tables.slots) <= 4 * len(tables.cell_rules)


def _use_cells(tables: BehaviourTables, rows: int) -> bool:
    return rows * tables.n_rules > DENSE_ITEMS and _cells_apply(tables)


def _active_terms(block: Array) -> tuple[Array, Array] | None:
    """Per row, the indices (N, k) and memberships (N, k) of the k non-zero terms of one input
    (k = the most in any row; rows with fewer are padded with membership 0)."""
    active = block > 0
    k = int(active.sum(axis=1).max(initial=0))
    if k == 0:
        return None
    if k <= 2:
        first = active.argmax(axis=1)
        last = block.shape[1] - 1 - active[:, ::-1].argmax(axis=1)
        order = np.stack([first, last], axis=1)[:, :k]
        taken = np.take_along_axis(block, order, axis=1)
        if k == 2:
            taken[first == last, 1] = 0.0
        return order, taken
    order = np.argsort(~active, axis=1, kind="stable")[:, :k]
    return order, np.where(np.take_along_axis(active, order, axis=1),
                           np.take_along_axis(block, order, axis=1), 0.0)


def _cell_firing(tables: BehaviourTables, m: Array) -> tuple[Array, Array, Array]:
    """(rows, rules, degrees) of the cell-table rules: the combinations of each input's
    non-zero terms, looked up among the rules' keys (nothing else is touched)."""
    found = [_active_terms(m[:, tables.term_offsets[i]:tables.term_offsets[i + 1]])
             for i in range(len(tables.strides))]
    if any(f is None for f in found):
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    n_in = len(found)
    cells: Array = np.zeros((len(m),) + (1,) * n_in, np.int64)
    degree: Array | None = None
    conj = TNORMS[tables.conjunction].binary
    for i, (order, values) in enumerate(f for f in found if f):
        shape = (len(m),) + (1,) * i + (order.shape[1],) + (1,) * (n_in - 1 - i)
        cells = cells + (order * tables.strides[i]).reshape(shape)
        degree = values.reshape(shape) if degree is None else conj(degree, values.reshape(shape))
    assert degree is not None
    cells, degree = cells.reshape(len(m), -1), degree.reshape(len(m), -1)
    if len(tables.cell_lookup):
        rule = tables.cell_lookup[cells]
        hit = (rule >= 0) & (degree > 0)
        return np.nonzero(hit)[0], rule[hit], degree[hit]
    pos = np.minimum(np.searchsorted(tables.cell_keys, cells), len(tables.cell_keys) - 1)
    hit = (tables.cell_keys[pos] == cells) & (degree > 0)
    return np.nonzero(hit)[0], tables.cell_rules[pos[hit]], degree[hit]


def firing(tables: BehaviourTables, x: Array) -> Firing:
    """Sparse firing strengths of every rule on the (policy-applied) inputs (N, I)."""
    m = memberships(tables, x)
    parts = []
    dense = tables.other_rules
    if _use_cells(tables, len(x)):
        parts.append(_cell_firing(tables, m))
    else:
        dense = np.flatnonzero(tables.conjunctive)
    for rules, degrees in ((dense, _dense_degrees(tables, m, dense)),
                           (tables.program_rules, _program_degrees(tables, m))):
        rows, cols = np.nonzero(degrees > 0)
        parts.append((rows, rules[cols], degrees[rows, cols]))
    rows, rules, degrees = (np.concatenate(p) for p in zip(*parts))
    degrees = degrees * tables.weights[rules]
    keep = (degrees > 0) & (degrees >= tables.threshold)
    return Firing(rows[keep], rules[keep], degrees[keep], len(x), tables.n_rules)


def _own_sets(tables: BehaviourTables, o: int, rules: Array, centres: Array) -> Array:
    out = tables.outputs[o]
    return rule_set_params(str(out.set_shape), centres[rules, o], out.half_width)


def _windows(tables: BehaviourTables, o: int, rules: Array, centres: Array | None
             ) -> tuple[Array, Array]:
    """Start (F,) and values (F, W) of each firing rule's set on the grid of output ``o``
    (recomputed for per-rule sets when the caller gives its own ``centres``)."""
    out = tables.outputs[o]
    starts, window = out.window_start[rules], out.window[rules]
    own = out.rule_term[rules] == RULE_SET
    if centres is None or out.set_shape is None or not own.any():
        return starts, window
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
    starts, window = starts.copy(), window.copy()
    starts[own], window[own] = first, values
    return starts, window


def _rule_rows(tables: BehaviourTables, o: int, rules: Array, centres: Array | None) -> Array:
    """Each listed rule's set on the grid of output ``o``, (len(rules), P)."""
    lo, hi = tables.grid_offsets[o], tables.grid_offsets[o + 1]
    rows = tables.rule_grid[rules, lo:hi]
    out = tables.outputs[o]
    own = out.rule_term[rules] == RULE_SET
    if centres is not None and out.set_shape is not None and own.any():
        params = _own_sets(tables, o, rules[own], centres)
        rows[own] = SHAPES[out.set_shape].kernel(out.grid[:, None], params, np.ones(len(params))).T
    return rows


def fired_entries(tables: BehaviourTables, o: int, f: Firing) -> tuple[Array, Array, Array]:
    """The firings of rules that set output ``o``, consequent hedges applied to the degree."""
    out = tables.outputs[o]
    mine = out.rule_term[f.rules] >= RULE_SET
    rows, rules, degrees = f.rows[mine], f.rules[mine], f.degrees[mine]
    for rule, hedges in out.rule_hedges:
        at = rules == rule
        degrees[at] = apply_hedges(hedges, degrees[at])
    return rows, rules, degrees


def aggregate_grid(tables: BehaviourTables, o: int, f: Firing, centres: Array | None) -> Array:
    """The aggregated set of output ``o`` on its grid, (N, P): S-fold of T(degree, set)."""
    rows, rules, degrees = fired_entries(tables, o, f)
    implication = TNORMS[tables.implication].binary
    grid = tables.outputs[o].grid
    if tables.aggregation in ("max", "unbounded_sum"):
        starts, window = _windows(tables, o, rules, centres)
        width = len(grid) + window.shape[1]
        acc = np.zeros(f.n_rows * width)
        flat = (rows * width + starts)[:, None] + np.arange(window.shape[1])
        at = np.maximum.at if tables.aggregation == "max" else np.add.at
        at(acc, flat.ravel(), implication(degrees[:, None], window).ravel())
        return acc.reshape(f.n_rows, width)[:, :len(grid)]
    snorm = SNORMS[tables.aggregation].binary
    acc = np.zeros((f.n_rows, len(grid)))
    for rule in np.unique(rules):
        at = rules == rule
        sets = _rule_rows(tables, o, np.array([rule]), centres)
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
    if tables.aggregation in ("max", "unbounded_sum"):
        at = np.maximum.at if tables.aggregation == "max" else np.add.at
        at(merged, (rows[named], term[named]), degrees[named])
    else:
        snorm = SNORMS[tables.aggregation].binary
        for rule in np.unique(rules[named]):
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


def _tsukamoto(out: OutputTables, terms: Array, degrees: Array) -> Array:
    """Tsukamoto's values (M,): where each fired term (``terms`` (M,)) reaches its degree."""
    z = np.empty(len(terms))
    for t in np.unique(terms):
        at = terms == t
        inverse = SHAPES[out.term_shapes[t]].inverse
        assert inverse is not None  # the compiler admits monotonic shapes only
        params = np.array([out.term_params[t]] * int(at.sum()), dtype=float).reshape(at.sum(), -1)
        z[at] = inverse(params, degrees[at], np.full(int(at.sum()), out.term_heights[t]))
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
        clipped, source = implicate(segments, degrees[at][owner], tables.implication)  # type: ignore[arg-type]
        result[row] = centroid_exact(clipped, owner[source], len(at), tables.aggregation)
    return result


def _defuzzify(tables: BehaviourTables, f: Firing, centres: Array | None, x: Array | None) -> Array:
    """Raw outputs (N, O): NaN where no rule fired (policies are applied by the caller)."""
    result = np.empty((f.n_rows, len(tables.outputs)))
    used = tables.centres if centres is None else np.asarray(centres, dtype=float)
    for o, out in enumerate(tables.outputs):
        kind = DEFUZZIFIERS[out.method].kind
        if kind == "grid":
            kernel = DEFUZZIFIERS[out.method].kernel
            assert kernel is not None
            result[:, o] = kernel(out.grid, aggregate_grid(tables, o, f, centres))
        elif kind == "weighted":
            if x is None and tables.kind == "takagi_sugeno":
                raise InputError(f"behaviour '{tables.name}': Takagi-Sugeno outputs need the inputs")
            result[:, o] = _weighted(tables, o, f, used, x if x is not None else np.zeros((f.n_rows, 0)))
        else:
            result[:, o] = _exact(tables, o, f, used)
    return result


def _describe(tables: BehaviourTables, x: Array) -> str:
    return ", ".join(f"{n}={v:g}" for n, v in zip(tables.input_names, x))


def apply_no_fire_policy(tables: BehaviourTables, outputs: Array, x: Array) -> Array:
    """Outputs with each NaN (no rule fired) replaced under the output's ``no_rule_fired``
    policy: NoRuleFiredError for ``error``, else the declared default (warning if asked)."""
    for o, out in enumerate(tables.outputs):
        missing = np.isnan(outputs[:, o])
        if not missing.any():
            continue
        row = int(np.flatnonzero(missing)[0])
        where = (f"behaviour '{tables.name}': no rule fired for output '{out.name}' at inputs "
                 f"{_describe(tables, x[row])}")
        count = f"{int(missing.sum())} of {len(outputs)} evaluation(s)"
        if out.no_fire_action == "error":
            raise NoRuleFiredError(f"{where} ({count}; no_rule_fired: error)")
        outputs[missing, o] = out.no_fire_value
        if out.no_fire_warn:
            warnings.warn(f"{where} ({count}); using its declared default {out.no_fire_value:g}",
                          stacklevel=3)
    return outputs


def defuzzify(tables: BehaviourTables, strengths: Array, centres: Array | None = None,
              inputs: Array | None = None) -> Array:
    """Outputs (N, O) from rule strengths (N, R), with the no-fire policy applied.

    ``centres`` (R, O) replaces the per-rule set centres (entries of named-term consequents are
    ignored): how a learner moves the output sets (eq. 26) without recompiling.  ``inputs``
    (N, I) are needed by Takagi-Sugeno linear outputs.
    """
    s = np.atleast_2d(np.asarray(strengths, dtype=float))
    rows, rules = np.nonzero(s > 0)
    f = Firing(rows, rules, s[rows, rules], len(s), tables.n_rules)
    x = None if inputs is None else as_batch(tables, inputs)
    raw = _defuzzify(tables, f, centres, x)
    return apply_no_fire_policy(tables, raw, x if x is not None else np.full((len(s), 0), np.nan))


def _chunk_rows(tables: BehaviourTables) -> int:
    """Rows per chunk, so that combinations, dense degrees and windows stay within budget."""
    cells = _cells_apply(tables)
    combos = math.prod(tables.slots) if cells else 0
    dense = len(tables.other_rules) if cells else int(tables.conjunctive.sum())
    window = max((out.window.shape[1] for out in tables.outputs), default=1)
    fired = combos + dense + len(tables.program_rules)
    width = max(combos * len(tables.slots), dense * len(tables.input_names), fired * window, 1)
    return max(1, min(8192, ROW_BUDGET // width))


def _evaluate_raw(tables: BehaviourTables, x: Array, centres: Array | None) -> tuple[Array, Firing]:
    f = firing(tables, x)
    raw = _defuzzify(tables, f, centres, x)
    raw[np.isnan(x).any(axis=1)] = np.nan
    return raw, f


def evaluate(tables: BehaviourTables, inputs: Array, centres: Array | None = None) -> Evaluation:
    """Outputs and firing strengths for a batch of inputs (N, I) (or one row (I,)).

    Applies the ``out_of_range`` policy first and the ``no_rule_fired`` policy last.  A row
    with a NaN input (only under ``evaluate``) gives NaN outputs before that policy, as
    fuzzylite.  ``centres`` (R, O) as in :func:`defuzzify`.
    """
    x = apply_range_policy(tables, as_batch(tables, inputs))
    step = _chunk_rows(tables)
    parts = [_evaluate_raw(tables, x[i:i + step], centres) for i in range(0, len(x), step)] or \
        [_evaluate_raw(tables, x, centres)]
    raw = np.concatenate([p[0] for p in parts])
    offsets = np.cumsum([0] + [p[1].n_rows for p in parts])
    f = Firing(np.concatenate([p[1].rows + off for p, off in zip(parts, offsets)]),
               np.concatenate([p[1].rules for p in parts]),
               np.concatenate([p[1].degrees for p in parts]), len(x), tables.n_rules)
    return Evaluation(apply_no_fire_policy(tables, raw, x), f)


def _single_range(tables: BehaviourTables, x: Array) -> list[float] | None:
    """The inputs as floats if all are inside their universes (else None: the batch policy
    code handles the rest)."""
    values: list[float] = x.tolist()
    for v, (low, high) in zip(values, tables.universe_list):
        if not low <= v <= high:
            return None
    return values


def _single_firing(tables: BehaviourTables, x: list[float]) -> tuple[Array, Array] | None:
    """(rules, strengths) firing on one sample by the cell table, in plain Python where numpy
    would cost more than it saves; None if a term count exceeds the compiled slots."""
    width = tables.slot_width
    keys: list[int] = []
    mus: list[float] = []
    for value, terms in zip(x, tables.scalar_terms):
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
    cells = np.array(keys)[tables.combos].sum(axis=0)
    degree = TNORMS[tables.conjunction].reduce(np.array(mus)[tables.combos], axis=0)
    rule = tables.cell_lookup[cells]
    hit = ((rule >= 0) & (degree > 0)).nonzero()[0]
    rules = rule[hit]
    strength = degree[hit] if tables.unit_weights else degree[hit] * tables.weights[rules]
    if tables.threshold > 0:
        keep = strength >= tables.threshold
        return rules[keep], strength[keep]
    return rules, strength


def _single_outputs(tables: BehaviourTables, rules: Array, strength: Array,
                    centres: Array | None) -> Array:
    """Raw outputs (O,) of the fast path: every output's grid aggregated at once."""
    sets = tables.rule_grid[rules]
    if centres is not None:
        for o in range(len(tables.outputs)):
            sets[:, tables.grid_offsets[o]:tables.grid_offsets[o + 1]] = \
                _rule_rows(tables, o, rules, np.asarray(centres, dtype=float))
    implied = TNORMS[tables.implication].binary(strength[:, None], sets)
    aggregated = SNORMS[tables.aggregation].reduce(implied, axis=0) if len(rules) else \
        np.zeros(sets.shape[1])
    moment = aggregated * tables.grids
    bounds = tables.grid_offsets.tolist()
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


def infer_one(tables: BehaviourTables, x: Array, centres: Array | None = None) -> Array:
    """Outputs (O,) for one input vector (I,): the single-sample fast path.

    Finds the few non-zero terms of each input, touches only rules whose premises are all
    active, and aggregates only their sets.  Equals ``evaluate(tables, x[None]).outputs[0]``.
    """
    row = as_batch(tables, x)
    values = _single_range(tables, row[0]) if tables.fast_single else None
    fired = _single_firing(tables, values) if values is not None else None
    if fired is None:
        out: Array = evaluate(tables, row, centres).outputs[0]
        return out
    raw = _single_outputs(tables, fired[0], fired[1], centres)
    return raw if not np.isnan(raw).any() else apply_no_fire_policy(tables, raw[None, :], row)[0]
