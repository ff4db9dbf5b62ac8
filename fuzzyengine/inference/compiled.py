"""The optional numba backend: inference's hottest stages, each in one compiled loop.

For a batch, a Mamdani output's grid stage (clip or scale each fired rule's set, fold the sets
by max or sum, then the centroid) is where small systems spend their time, in passes over
(rows x grid points) arrays.  :func:`centroid_outputs` does the same arithmetic row by row in
one compiled loop that keeps a row's grid in cache and touches only each fired set's window.
Grid rule bases find their fired rules by enumerating each input's non-zero terms
(:func:`cell_firing`), which numpy does with arrays of every combination; the loop walks them.
One sample's grids (:func:`single_centroids`) cost numpy about ten calls; the loop is one, and
a grid rule base's sample is fired and defuzzified in a single call (:func:`single_cells`).
Batches of weighted outputs from conjunctive rules are fired and weighed row by row in one loop
(:func:`dense_weighted_outputs`), where numpy makes some thirty passes over (rows x rules).

Both give the numpy path's numbers bit for bit, and the firings in its order: max folds are
exact in any order, sums fold in the firing order as ``np.add.at`` does, the centroid's two
sums follow numpy's pairwise summation of a contiguous row (:func:`.numba_loops.pairwise_sum`),
and a conjunction folds input by input as numpy broadcasts it (tests/test_numba_backend.py).

Off by default (``backend="numpy"``); ``backend="numba"`` needs the ``numba`` extra.  What it
does not cover (other defuzzifiers, norms, rules outside the cell table) takes the numpy path.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from functools import cache, wraps
from typing import Any

import numpy as np

from ..arrays import Array
from ..compiler.tables import NOT, BehaviourTables, ConsequentTables
from ..fuzzy.shapes import SHAPES

__all__ = ["BACKENDS", "BackendUnavailableError", "cell_firing", "centroid_outputs", "covers",
           "dense_fuses", "dense_weighted_outputs", "fires_cells", "per_tables", "reads_fuse",
           "require", "single_cells", "single_centroids", "single_reads"]

BACKENDS = ("numpy", "numba")
"""What runs inference: numpy (the default), or numba for the stages it covers."""
IMPLICATIONS = CONJUNCTIONS = {"min": 0, "product": 1}
AGGREGATIONS = {"max": 0, "unbounded_sum": 1}
"""The norms the compiled loops implement, by the code they take."""


class BackendUnavailableError(ImportError):
    """``backend="numba"`` was asked for where numba is not installed."""


def require(backend: str) -> None:
    """Check that ``backend`` is known and importable (ValueError, BackendUnavailableError)."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend '{backend}'; expected one of {', '.join(BACKENDS)}")
    if backend == "numba":
        _compiled()


CENTROIDS = ("centroid", "centroid_midpoint")
"""The defuzzifiers that take the centroid of the aggregated grid (on their own grids)."""


def covers(method: str, implication: str, aggregation: str) -> bool:
    """Whether the compiled loop computes an output defuzzified by ``method``."""
    return method in CENTROIDS and implication in IMPLICATIONS and aggregation in AGGREGATIONS


def fires_cells(conjunction: str) -> bool:
    """Whether the compiled loop finds the cell-table firings under ``conjunction``."""
    return conjunction in CONJUNCTIONS


def centroid_outputs(fired: tuple[Array, Array, Array], n_rows: int, windows: tuple[Array, Array],
                     grid: Array, norms: tuple[str, str]) -> Array:
    """The centroid (N,) of each row's aggregated set, NaN where no rule fired.

    ``fired``: the rows (F,), window numbers (F,) and degrees (F,) of the firings, in the
    batch's order; ``windows``: the start (K,) and values (K, W) of each window on ``grid``;
    ``norms``: the implication and aggregation (:func:`covers`).
    """
    rows, which, degrees = fired
    starts, values = windows
    implication, aggregation = norms
    out: Array = _compiled()[0](np.ascontiguousarray(rows, dtype=np.int64),
                                np.ascontiguousarray(which, dtype=np.int64),
                                np.ascontiguousarray(degrees, dtype=np.float64), n_rows,
                                np.ascontiguousarray(starts, dtype=np.int64),
                                np.ascontiguousarray(values, dtype=np.float64),
                                np.ascontiguousarray(grid, dtype=np.float64),
                                IMPLICATIONS[implication], AGGREGATIONS[aggregation])
    return out


def cell_firing(m: Array, term_offsets: Array, cells: tuple[Array, Array, Array, Array],
                conjunction: str) -> tuple[Array, Array, Array]:
    """(rows, rules, degrees) of the cell-table rules from the memberships ``m`` (N, C), as
    :func:`~.firing._cell_firing` lists them; ``cells``: the strides, lookup, keys and key
    rules of the :class:`~fuzzyengine.compiler.tables.CellIndex`."""
    strides, lookup, keys, key_rules = cells
    found: tuple[Array, Array, Array] = _compiled()[1](
        np.ascontiguousarray(m, dtype=np.float64),
        *(np.ascontiguousarray(a, dtype=np.int64)
          for a in (term_offsets, strides, lookup, keys, key_rules)),
        CONJUNCTIONS[conjunction])
    return found


def single_centroids(fired: tuple[Array, Array], consequents: ConsequentTables) -> list[float]:
    """One sample's centroids (O,) from its fired rules and strengths, as
    :func:`~.one_sample.single_values` computes them, folding only each set's window
    (``consequents``' window starts and widths; its norms :func:`covers`)."""
    rules, strengths = fired
    out: list[float] = _compiled()[2](
        np.asarray(rules, dtype=np.int64), np.asarray(strengths, dtype=np.float64),
        consequents.rule_grid, _grid_sets(consequents), consequents.grids,
        IMPLICATIONS[consequents.implication], AGGREGATIONS[consequents.aggregation]).tolist()
    return out


def single_cells(m: list[float], tables: BehaviourTables) -> list[float]:
    """One sample's centroids (O,) from its membership columns ``m`` in one compiled call:
    the cell firings of :func:`cell_firing`, weighed as the single-sample path weighs them,
    folded and defuzzified as :func:`single_centroids` does; for ``fast_single`` tables whose
    conjunction :func:`fires_cells` and whose outputs the loop :func:`covers` (no firing
    arrays and one call instead of two: a simulator's step)."""
    cells, premises, consequents = tables.cells, tables.premises, tables.consequents
    out: list[float] = _compiled()[3](
        np.array([m]), tables.inputs.term_offsets,
        (cells.strides, cells.lookup, cells.keys, cells.rules),
        (premises.weights, premises.threshold, CONJUNCTIONS[premises.conjunction]),
        consequents.rule_grid, _grid_sets(consequents), consequents.grids,
        (IMPLICATIONS[consequents.implication], AGGREGATIONS[consequents.aggregation])).tolist()
    return out


def single_reads(m: list[float], tables: BehaviourTables) -> list[float]:
    """One sample's centroids (O,) from its membership columns ``m`` in one compiled call:
    its rules fired by ``read_table`` as :func:`~.one_sample.python_firing` fires them, weighed
    and folded as :func:`single_centroids` folds them; for :func:`reads_fuse` tables (a
    simulator's or a service's step on a small rule base with ``or`` rules)."""
    premises, consequents = tables.premises, tables.consequents
    out: list[float] = _compiled()[4](
        np.array(m), tables.one_sample.read_table, (premises.weights, premises.threshold),
        consequents.rule_grid, _grid_sets(consequents), consequents.grids,
        (IMPLICATIONS[consequents.implication], AGGREGATIONS[consequents.aggregation])).tolist()
    return out


def dense_weighted_outputs(tables: BehaviourTables, m: Array, x: Array) -> Array:
    """Raw outputs (N, O) of :func:`dense_fuses` tables from the memberships ``m`` (N, C) and
    the inputs ``x`` (N, I), in one compiled loop over the rows: what
    :func:`~.firing.dense_firing` and :func:`~.aggregation.dense_weighted` compute in some
    thirty passes over (N, rules) and (N, terms) arrays, the same numbers."""
    premises, outputs = tables.premises, tables.outputs
    if tables.kind == "takagi_sugeno":  # each term's value on each row, as the numpy path's:
        per_output = [SHAPES["linear"].kernel(x, out.term_values, out.term_heights).T
                      for out in outputs]  # (T, N), as the kernel builds it
    else:
        per_output = [out.term_centres[:, None] for out in outputs]
    if len(per_output) == 1:
        values = np.ascontiguousarray(per_output[0])[None]  # a view, not a copy
    else:
        values = np.zeros((len(outputs), max(len(v) for v in per_output), per_output[0].shape[1]))
        for o, v in enumerate(per_output):
            values[o, :len(v)] = v
    out: Array = _compiled()[5](
        m, premises.premise, (premises.weights, premises.threshold,
                              CONJUNCTIONS[premises.conjunction]),
        np.stack([o.rule_term for o in outputs]), values,
        (tables.consequents.aggregation == "unbounded_sum",
         np.array([o.method == "weighted_average" for o in outputs])))
    return out


def per_tables(check: Callable[[BehaviourTables], bool]) -> Callable[[BehaviourTables], bool]:
    """``check`` computed once per compiled tables (which never change), held as long as they
    are: a single sample asks which compiled path applies at every call."""
    memo: weakref.WeakKeyDictionary[BehaviourTables, bool] = weakref.WeakKeyDictionary()

    @wraps(check)
    def memoized(tables: BehaviourTables) -> bool:
        found = memo.get(tables)
        if found is None:
            found = memo[tables] = check(tables)
        return found
    return memoized


@per_tables
def dense_fuses(tables: BehaviourTables) -> bool:
    """Whether :func:`dense_weighted_outputs` computes these ``dense_weighted`` tables'
    batches: every rule conjunctive, by min or product, weighted averages or sums (not
    Tsukamoto's) without consequent hedges."""
    return (tables.one_sample.dense_weighted and bool(tables.premises.conjunctive.all())
            and tables.premises.conjunction in CONJUNCTIONS
            and all(out.method != "tsukamoto" and not out.rule_hedges for out in tables.outputs))


@per_tables
def reads_fuse(tables: BehaviourTables) -> bool:
    """Whether :func:`single_reads` computes one sample of these tables: rules fired in plain
    Python (``python_single``), each a single fold of columns, into centroids the loop
    :func:`covers`."""
    one, consequents = tables.one_sample, tables.consequents
    return (one.python_single and not one.weighted_single
            and all(op != NOT for _, op, _ in one.rule_reads)
            and all(covers(out.method, consequents.implication, consequents.aggregation)
                    for out in tables.outputs))


def _grid_sets(consequents: ConsequentTables) -> tuple[Array, Array, Array]:
    """The grid bounds, window starts and window widths the single-sample loops fold by."""
    return consequents.grid_offsets, consequents.window_starts, consequents.window_widths


@cache
def _compiled() -> tuple[Callable[..., Any], ...]:
    """The jitted loops: batch centroids, cell firing, one sample's centroids, one sample's
    cell firing and centroids, one sample's read firing and centroids, dense weighted batches
    (compiled on first use; numba caches them on disk)."""
    try:
        from .numba_loops import (
            cell_firing_loop,
            centroid_loop,
            dense_weighted_loop,
            single_cells_loop,
            single_centroids_loop,
            single_reads_loop,
        )
    except ImportError as error:
        raise BackendUnavailableError("backend 'numba' needs numba: pip install "
                                      "'fuzzyengine[numba]'") from error
    return (centroid_loop, cell_firing_loop, single_centroids_loop, single_cells_loop,
            single_reads_loop, dense_weighted_loop)
