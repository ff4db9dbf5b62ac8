"""Firing: the membership columns of a batch and each rule's firing strength, kept sparse.

A rule's firing strength is its premise under the block's conjunction/disjunction (eqs. 8-11,
15, 16: min over the premises in the paper) times its weight, kept only if it reaches the
activation threshold.  Three paths find the strengths, with identical results: conjunctive
rules read the premise matrix densely (few rows), or, for grid rule bases, the combinations of
each input's few non-zero terms are looked up in the cell table (many rows); rules with ``or``
or ``not`` run their compiled premise program.  Used by :mod:`fuzzyengine.inference.evaluation`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..arrays import Array
from ..compiler.tables import AND, NOT, PUSH, BehaviourTables
from ..fuzzy.norms import SNORMS, TNORMS, apply_hedges, apply_scalar_hedges
from ..fuzzy.shapes import SHAPES
from .compiled import cell_firing, fires_cells

__all__ = ["DENSE_ITEMS", "Firing", "cells_apply", "dense_firing", "firing", "memberships",
           "python_memberships"]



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


def memberships(tables: BehaviourTables, x: Array) -> Array:
    """Membership columns (N, C): base terms, derived (hedged) atoms, then a column of ones."""
    m = np.empty((len(x), tables.inputs.ones_column + 1))
    for g in tables.inputs.groups:
        m[:, g.columns] = SHAPES[g.shape].kernel(x[:, g.inputs], g.params, g.heights)
    first = int(tables.inputs.term_offsets[-1])
    derived = zip(tables.inputs.derived_base, tables.inputs.derived_hedges, strict=True)
    for j, (base, hedges) in enumerate(derived):
        m[:, first + j] = apply_hedges(hedges, m[:, base])
    m[:, -1] = 1.0
    return m


def python_memberships(tables: BehaviourTables, x: list[float]) -> list[float] | None:
    """The membership columns of one sample in plain Python (base terms, derived atoms, the
    ones column), or None where one is NaN or negative or a formula raises (the batch path
    then gives numpy's numbers)."""
    try:
        m = [scalar(v, params, height) for v, terms in zip(x, tables.one_sample.scalar_terms, strict=True)
             for _, scalar, params, height in terms]
        derived = tables.one_sample.derived_list
        if derived:
            m += [apply_scalar_hedges(hedges, m[base]) for base, hedges in derived]
        total = sum(m)  # NaN if one is (min() may step over a NaN); in C, as min()
        if not (min(m) >= 0.0 and total == total):
            return None
    except (ArithmeticError, ValueError):
        return None
    m.append(1.0)
    return m


def _program_degrees(tables: BehaviourTables, m: Array) -> Array:
    """Degrees (N, Rp) of the rules compiled to premise programs (stack machine)."""
    out = np.empty((len(m), len(tables.premises.program_rules)))
    conj, disj = TNORMS[tables.premises.conjunction], SNORMS[tables.premises.disjunction]
    for j in range(len(tables.premises.program_rules)):
        stack: list[Array] = []
        starts = tables.premises.program_starts
        for op, arg in tables.premises.program[starts[j]:starts[j + 1]]:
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
    """Degrees (N, len(rules)) of conjunctive rules read straight from the premise matrix.

    An input a rule does not mention reads the ones column.  1 is the identity of every
    t-norm, exactly so for min and product (numpy's reductions), but not in floating point for
    all: bounded_difference's max(0, 1 + 1e-18 - 1) is 0.  So the fold leaves those slots out
    (``Norm.reduce``'s ``where``), as fuzzylite's rules do."""
    columns = tables.premises.premise[rules]
    return TNORMS[tables.premises.conjunction].reduce(
        m[:, columns], axis=2, where=columns != tables.inputs.ones_column)


DENSE_ITEMS = 8192
"""Below this many (row, rule) pairs, reading the premise matrix densely costs fewer numpy calls
than enumerating active cells (a learner stepping a few agents); the results are identical."""


def cells_apply(tables: BehaviourTables) -> bool:
    """Whether the rules have a cell table worth enumerating (few combinations per rule)."""
    return len(tables.cells.rules) > 0 and math.prod(tables.cells.slots) <= 4 * len(tables.cells.rules)


def _use_cells(tables: BehaviourTables, rows: int) -> bool:
    return rows * tables.n_rules > DENSE_ITEMS and cells_apply(tables)


def _cell_firing(tables: BehaviourTables, m: Array) -> tuple[Array, Array, Array]:
    """(rows, rules, degrees) of the cell-table rules: the combinations of each input's
    non-zero terms, looked up among the rules' keys (nothing else is touched).

    The combinations grow one input at a time from those whose degree so far is non-zero: a
    t-norm of 0 (or NaN) and a membership in [0, 1] is never > 0, so a combination dropped
    early would not have fired (tests/test_norms.py checks this of every t-norm).  Each row's
    combinations come in C order (the last input's term varying fastest), rows ascending, and
    each degree folds the inputs in order: the same firings, in the same order, as the whole
    product of active terms would give."""
    offsets, strides = tables.inputs.term_offsets, tables.cells.strides
    conj = TNORMS[tables.premises.conjunction].binary
    blocks = [np.ascontiguousarray(m[:, offsets[i]:offsets[i + 1]]) for i in range(len(strides))]
    rows, term = np.nonzero(blocks[0] > 0)
    cells: Array = term * strides[0]
    degree: Array = blocks[0][rows, term]
    for block, stride in zip(blocks[1:], strides[1:], strict=True):
        grown = conj(degree[:, None], block.take(rows, axis=0))  # (rows by take: 4x faster)
        kept = np.flatnonzero(grown > 0)
        parent, term = np.divmod(kept, block.shape[1])
        cells = cells[parent] + term * stride
        rows, degree = rows[parent], grown.ravel()[kept]
    if len(tables.cells.lookup):
        rule = tables.cells.lookup[cells]
        hit = rule >= 0
        if hit.all():  # a whole grid of rules: no copies
            return rows, rule, degree
        return rows[hit], rule[hit], degree[hit]
    pos = np.minimum(np.searchsorted(tables.cells.keys, cells), len(tables.cells.keys) - 1)
    hit = tables.cells.keys[pos] == cells
    return rows[hit], tables.cells.rules[pos[hit]], degree[hit]


def firing(tables: BehaviourTables, x: Array, backend: str = "numpy") -> Firing:
    """Sparse firing strengths of every rule on the (policy-applied) inputs (N, I);
    ``backend="numba"``: the cell-table rules found by the compiled loop (:mod:`.compiled`)."""
    m = memberships(tables, x)
    parts = []
    dense = tables.cells.other_rules
    if _use_cells(tables, len(x)):
        cells = tables.cells
        parts.append(cell_firing(m, tables.inputs.term_offsets,
                                 (cells.strides, cells.lookup, cells.keys, cells.rules),
                                 tables.premises.conjunction)
                     if backend == "numba" and fires_cells(tables.premises.conjunction)
                     else _cell_firing(tables, m))
    else:
        dense = np.flatnonzero(tables.premises.conjunctive)
    programs = tables.premises.program_rules
    for rules, degrees in ((dense, _dense_degrees(tables, m, dense) if len(dense) else None),
                           (programs, _program_degrees(tables, m) if len(programs) else None)):
        if degrees is not None:  # None: no rules of this kind (a grid rule base's common case)
            rows, cols = np.nonzero(degrees > 0)
            parts.append((rows, rules[cols], degrees[rows, cols]))
    if not parts:
        return Firing(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0), len(x),
                      tables.n_rules)
    rows, rules, degrees = (np.concatenate(p) if len(parts) > 1 else p[0]
                            for p in zip(*parts, strict=True))
    if tables.premises.unit_weights and tables.premises.threshold <= 0:
        return Firing(rows, rules, degrees, len(x), tables.n_rules)  # d·1 = d, d > 0 ≥ threshold
    degrees = degrees * tables.premises.weights[rules]
    keep = (degrees > 0) & (degrees >= tables.premises.threshold)
    return Firing(rows[keep], rules[keep], degrees[keep], len(x), tables.n_rules)


DENSE_WIDTH = 64
"""Rules x inputs up to which :func:`dense_firing` reads the premise matrix for any number of
rows: a few columns per row cost less than enumerating the active cells and scattering them."""

SCALAR_ROWS = 4
"""Up to this many rows (a learner's few agents) :func:`dense_firing` computes memberships in
plain Python, where numpy's per-call cost is most of the time (5 inputs: 8 us against 105)."""


def _few_memberships(tables: BehaviourTables, x: Array) -> Array:
    """:func:`memberships` of ``x``, by :func:`python_memberships` for a few rows when every
    scalar twin is exact (the same numbers), else by the kernels."""
    if 0 < len(x) <= SCALAR_ROWS and tables.one_sample.exact_scalars:  # (no rows: (0, C))
        rows = [python_memberships(tables, row) for row in x.tolist()]
        if all(row is not None for row in rows):
            return np.array(rows)
    return memberships(tables, x)


def dense_firing(tables: BehaviourTables, x: Array) -> Array:
    """The strengths (N, R) of :func:`firing` as a dense array, without building the sparse
    form where the premise matrix is read densely (a learner's few agents): the same degrees,
    weights and threshold, so the same numbers as ``firing(tables, x).dense()``."""
    if _use_cells(tables, len(x)) and tables.n_rules * len(tables.input_names) > DENSE_WIDTH:
        return firing(tables, x).dense()
    m = _few_memberships(tables, x)
    premises = tables.premises
    dense = np.flatnonzero(premises.conjunctive)
    if len(dense) == tables.n_rules:  # every rule conjunctive: no scatter
        degrees = _dense_degrees(tables, m, dense)
    else:
        degrees = np.zeros((len(x), tables.n_rules))
        degrees[:, dense] = _dense_degrees(tables, m, dense)
        degrees[:, premises.program_rules] = _program_degrees(tables, m)
    if premises.unit_weights and premises.threshold <= 0:  # d·1 = d, and d > 0 ⇒ d ≥ threshold
        kept: Array = np.where(degrees > 0, degrees, 0.0)  # (a select: masked writes cost more)
        return kept
    weighted = degrees * premises.weights
    kept = np.where((degrees > 0) & (weighted > 0) & (weighted >= premises.threshold), weighted, 0.0)
    return kept
