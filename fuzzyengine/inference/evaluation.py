"""Inference: pure functions of (tables, inputs) giving firing strengths and crisp outputs.

The front door of the three stages behind it: :mod:`fuzzyengine.inference.firing` (memberships and
sparse firing strengths, eqs. 8-11, 15, 16), :mod:`fuzzyengine.inference.aggregation` (aggregation and
defuzzification, eqs. 12-13) and :mod:`fuzzyengine.inference.one_sample` (one sample).  This module
checks inputs, applies the ``out_of_range`` policy first and the ``no_rule_fired`` policy
last, and processes large batches in chunks.  :func:`infer_one` is the single-sample fast path
a simulator calls every step; it equals ``evaluate`` on one row.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..arrays import Array
from ..compiler.tables import BehaviourTables
from ..errors import InputError, NoRuleFiredError
from .aggregation import aggregate_grid, dense_weighted, fired_entries, raw_outputs
from .compiled import dense_fuses, dense_weighted_outputs, reads_fuse, require
from .firing import Firing, cells_apply, dense_firing, firing, memberships
from .one_sample import (
    compiled_cell_firing,
    compiled_reads,
    compiled_single,
    fuses,
    inside_universes,
    python_firing,
    python_weighted,
    single_firing,
    single_outputs,
    single_values,
)

__all__ = ["Evaluation", "Firing", "aggregate_grid", "apply_no_fire_policy",
           "apply_range_policy", "as_batch", "defuzzify", "dense_firing", "evaluate",
           "fired_entries", "firing", "infer_batch", "infer_fired", "infer_one", "infer_values",
           "inputs_from_mapping", "memberships"]

ROW_BUDGET = 1 << 21
"""Rows are processed in chunks so that no intermediate array exceeds about this many items."""
GRID_BUDGET = 1 << 17
"""... and so that one output's aggregated sets (rows, grid points) fit a core's cache (1 MiB):
measured on 100,000 rows, 1.2-1.9x the rows per second of 8,192-row chunks (the tipper, the
navigator's two behaviours, fuzzylite's 1,000-point tipper1); 2^16 and 2^18 did worse."""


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


def apply_range_policy(tables: BehaviourTables, x: Array, first_row: int = 0) -> Array:
    """Inputs (N, I) under the behaviour's ``out_of_range`` policy (InputError naming the input,
    value and universe for ``error``; clipped for ``clamp``; as given for ``evaluate``); rows
    are numbered from ``first_row`` in messages and the error's ``row``."""
    if _inside(tables, x):
        return x
    low, high = tables.inputs.universes[:, 0], tables.inputs.universes[:, 1]
    action = tables.inputs.range_action
    if action != "evaluate" and np.isnan(x).any():
        row, col = np.argwhere(np.isnan(x))[0]
        raise InputError(f"behaviour '{tables.name}': input '{tables.input_names[col]}' is NaN "
                         f"(row {first_row + row}); NaN inputs are only allowed with "
                         "out_of_range: evaluate", first_row + int(row))
    outside = (x < low) | (x > high)
    if not outside.any():
        return x
    row, col = np.argwhere(outside)[0]
    where = (f"input '{tables.input_names[col]}' = {x[row, col]:g} is outside its universe "
             f"[{low[col]:g}, {high[col]:g}]")
    if action == "error":
        raise InputError(f"behaviour '{tables.name}': {where} (row {first_row + row}; "
                         "out_of_range: error)", first_row + int(row))
    if tables.inputs.range_warn:
        warnings.warn(f"behaviour '{tables.name}': {where} ({int(outside.sum())} value(s) out of "
                      f"range; out_of_range: {action})", stacklevel=3)
    return np.clip(x, low, high) if action == "clamp" else x


FEW_ROWS = 16
"""Up to this many rows (a learner's agents), :func:`_inside` compares Python floats: numpy's
call per column would cost more than the comparisons."""


def _inside(tables: BehaviourTables, x: Array) -> bool:
    """Whether every input of ``x`` (N, I) is inside its universe (a NaN is not): by each
    column's min and max, one strided pass each, where masks of (N, I) against (I,) bounds
    loop I long, N times; for a few rows, in Python."""
    lows, highs = tables.one_sample.universe_lows, tables.one_sample.universe_highs
    if len(x) <= FEW_ROWS:
        return all(lo <= v <= hi for row in x.tolist()
                   for v, lo, hi in zip(row, lows, highs, strict=True))
    return all(c.min() >= lo and c.max() <= hi for c, lo, hi in zip(x.T, lows, highs, strict=True))


def _describe(tables: BehaviourTables, x: Array) -> str:
    return ", ".join(f"{n}={v:g}" for n, v in zip(tables.input_names, x, strict=True))


def apply_no_fire_policy(tables: BehaviourTables, outputs: Array, x: Array, first_row: int = 0
                         ) -> Array:
    """Outputs with each NaN (no rule fired) replaced under the output's ``no_rule_fired``
    policy: NoRuleFiredError for ``error`` (its ``row`` numbered from ``first_row``), else the
    declared default (warning if asked)."""
    for o, out in enumerate(tables.outputs):
        missing = np.isnan(outputs[:, o])
        if not missing.any():
            continue
        row = int(np.flatnonzero(missing)[0])
        where = (f"behaviour '{tables.name}': no rule fired for output '{out.name}' at inputs "
                 f"{_describe(tables, x[row])}")
        count = f"{int(missing.sum())} of {len(outputs)} evaluation(s)"
        if out.no_fire_action == "error":
            raise NoRuleFiredError(f"{where} ({count}; no_rule_fired: error)", first_row + row)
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
    raw = raw_outputs(tables, f, centres, x)
    return apply_no_fire_policy(tables, raw, x if x is not None else np.full((len(s), 0), np.nan))


def _chunk_rows(tables: BehaviourTables) -> int:
    """Rows per chunk, so that combinations, dense degrees, windows and grids stay within budget."""
    cells = cells_apply(tables)
    combos = math.prod(tables.cells.slots) if cells else 0
    dense = len(tables.cells.other_rules) if cells else int(tables.premises.conjunctive.sum())
    window = max((out.window.shape[1] for out in tables.outputs), default=1)
    fired = combos + dense + len(tables.premises.program_rules)
    width = max(combos * len(tables.cells.slots), dense * len(tables.input_names), fired * window, 1)
    grid = max((len(out.grid) for out in tables.outputs), default=1)
    return max(1, min(8192, ROW_BUDGET // width, GRID_BUDGET // max(grid, 1)))


def _evaluate_raw(tables: BehaviourTables, x: Array, centres: Array | None, backend: str,
                  keep_firing: bool = True) -> tuple[Array, Firing | None]:
    """Raw outputs of one chunk, and its firing where ``keep_firing`` (or it is made anyway)."""
    f: Firing | None
    if backend == "numba" and not keep_firing and dense_fuses(tables):
        f, raw = None, dense_weighted_outputs(tables, memberships(tables, x), x)
    elif tables.one_sample.dense_weighted:  # few rules, weighted outputs: no scatter
        mu = dense_firing(tables, x)
        f = None
        if keep_firing:
            rows, rules = np.nonzero(mu > 0)
            f = Firing(rows, rules, mu[rows, rules], len(x), tables.n_rules)
        raw = dense_weighted(tables, mu, x)
    else:
        f = firing(tables, x, backend)
        raw = raw_outputs(tables, f, centres, x, backend)
    raw[np.isnan(x).any(axis=1)] = np.nan
    return raw, f


def _chunks(tables: BehaviourTables, inputs: Array, how: tuple[Array | None, int, str],
            keep_firing: bool) -> tuple[Array, list[tuple[Array, Firing | None]]]:
    """The batch under the range policy, and each chunk's raw outputs and firing;
    ``how``: the centres, the first row's number and the backend."""
    centres, first_row, backend = how
    if backend != "numpy":
        require(backend)
    x = apply_range_policy(tables, as_batch(tables, inputs), first_row)
    step = _chunk_rows(tables)
    return x, ([_evaluate_raw(tables, x[i:i + step], centres, backend, keep_firing)
                for i in range(0, len(x), step)]
               or [_evaluate_raw(tables, x, centres, backend, keep_firing)])


def evaluate(tables: BehaviourTables, inputs: Array, centres: Array | None = None,
             first_row: int = 0, backend: str = "numpy") -> Evaluation:
    """Outputs and firing strengths for a batch of inputs (N, I) (or one row (I,)).

    Applies the ``out_of_range`` policy first and the ``no_rule_fired`` policy last.  A row
    with a NaN input (only under ``evaluate``) gives NaN outputs before that policy, as
    fuzzylite.  ``centres`` (R, O) as in :func:`defuzzify`.  ``first_row``: the number of the
    first row in the policies' messages and errors (a chunk of a larger table).  ``backend``:
    ``"numba"`` for the compiled loop where it applies (:mod:`.compiled`; the same numbers).
    :func:`infer_batch` when only the outputs are wanted.
    """
    x, parts = _chunks(tables, inputs, (centres, first_row, backend), keep_firing=True)
    firings = [f for _, f in parts if f is not None]
    raw = np.concatenate([p[0] for p in parts])
    offsets = np.cumsum([0] + [f.n_rows for f in firings])
    f = Firing(np.concatenate([f.rows + off for f, off in zip(firings, offsets[:-1], strict=True)]),
               np.concatenate([f.rules for f in firings]),
               np.concatenate([f.degrees for f in firings]), len(x), tables.n_rules)
    return Evaluation(apply_no_fire_policy(tables, raw, x, first_row), f)


def infer_batch(tables: BehaviourTables, inputs: Array, centres: Array | None = None,
                first_row: int = 0, backend: str = "numpy") -> Array:
    """:func:`evaluate`'s outputs (N, O) alone: the firing is not gathered, and where weighted
    outputs are defuzzified from dense strengths it is never listed (the listing cost
    Takagi-Sugeno batches of a few rules more than their inference)."""
    x, parts = _chunks(tables, inputs, (centres, first_row, backend), keep_firing=False)
    return apply_no_fire_policy(tables, np.concatenate([p[0] for p in parts]), x, first_row)


def infer_one(tables: BehaviourTables, x: Array, centres: Array | None = None,
              backend: str = "numpy") -> Array:
    """Outputs (O,) for one input vector (I,): the single-sample fast path.

    Finds the few non-zero terms of each input, touches only rules whose premises are all
    active, and aggregates only their sets.  Equals ``evaluate(tables, x[None]).outputs[0]``,
    by either ``backend`` (:func:`evaluate`).
    """
    if backend != "numpy":
        require(backend)
    row = as_batch(tables, x)
    return np.array(_infer_row(tables, row[0].tolist(), (centres, backend), row))


def infer_values(tables: BehaviourTables, values: list[float], backend: str = "numpy"
                 ) -> list[float]:
    """:func:`infer_one` of the input vector given as a list of I floats (``Engine.infer`` on a
    dict), as a list, without making an array unless the batch path takes over."""
    if len(values) != len(tables.input_names):
        out: list[float] = infer_one(tables, np.array(values, dtype=float), None, backend).tolist()
        return out
    if backend != "numpy":
        require(backend)
    return _infer_row(tables, values, (None, backend), None)


def _fast_raw(tables: BehaviourTables, values: list[float], centres: Array | None, backend: str
              ) -> list[float] | None:
    """Raw outputs (O,) of one sample inside the universes by a single-sample path (the cell
    table, or plain-Python firing), or None where the batch path must take over."""
    one = tables.one_sample
    if one.fast_single:
        if backend == "numba" and centres is None and fuses(tables):
            return compiled_single(tables, values)
        cells = single_firing(tables, values) if backend == "numpy" or one.weighted_single \
            else compiled_cell_firing(tables, values)
        if cells is None:
            return None
        if one.weighted_single:  # every rule is in the cell table: the batch lists them in order
            order = np.argsort(cells[0], kind="stable")
            return python_weighted(tables, cells[0][order].tolist(), cells[1][order].tolist(),
                                   values, centres)
        return single_values(tables, cells[0], cells[1], centres, backend)
    if not one.python_single or (centres is not None and not one.weighted_single):
        return None
    if backend == "numba" and centres is None and reads_fuse(tables):
        return compiled_reads(tables, values)
    fired = python_firing(tables, values)
    if fired is None:
        return None
    if one.weighted_single:
        return python_weighted(tables, fired[0], fired[1], values, centres)
    return single_values(tables, np.array(fired[0], dtype=np.int64), np.array(fired[1]), centres,
                         backend)


def _infer_row(tables: BehaviourTables, values: list[float], how: tuple[Array | None, str],
               row: Array | None) -> list[float]:
    """Outputs (O,) of one sample ``values`` (``row`` the same as a (1, I) array, if made);
    ``how``: the caller's centres and the backend."""
    centres, backend = how
    inside = inside_universes(tables, values)
    raw = _fast_raw(tables, inside, centres, backend) if inside is not None else None
    if raw is not None and all(v == v for v in raw):  # no NaN: some rule fired for every output
        return raw
    x = np.array([values], dtype=float) if row is None else row
    if raw is None:
        out: list[float] = infer_batch(tables, x, centres, backend=backend)[0].tolist()
        return out
    fixed: list[float] = apply_no_fire_policy(tables, np.array([raw]), x)[0].tolist()
    return fixed


def infer_fired(tables: BehaviourTables, x: Array, strengths: Array,
                centres: Array | None = None) -> Array:
    """:func:`infer_one` of the input vector ``x`` (I,) whose rule strengths (R,) the caller
    already has (:func:`dense_firing` of ``x`` under the range policy), without firing again.

    Where the fast path applies and the aggregation does not depend on the rules' order
    (``max``), the fired rules' sets are aggregated (or their values weighted) straight from
    ``strengths``; otherwise this is :func:`infer_one` itself.
    """
    if (tables.consequents.aggregation != "max" or not tables.one_sample.fast_single
            or inside_universes(tables, x) is None):
        return infer_one(tables, x, centres)
    rules = np.flatnonzero(strengths)
    if tables.one_sample.weighted_single:
        raw = np.array(python_weighted(tables, rules.tolist(), strengths[rules].tolist(),
                                       x.tolist(), centres))
    else:
        raw = single_outputs(tables, rules, strengths[rules], centres)
    return raw if not np.isnan(raw).any() else apply_no_fire_policy(tables, raw[None, :],
                                                                    x[None, :])[0]
