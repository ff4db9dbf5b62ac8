"""Compile rule premises into the tables inference reads them from (the premise side of
:func:`fuzzyengine.compiler.behaviour.compile_behaviour`).

Membership columns are laid out as every input's terms, then one derived column per hedged
atom.  A conjunctive rule (at most one atom per input) is a row of the premise matrix; a rule
with ``or`` or ``not`` becomes a premise program for a small stack machine (PUSH a column, NOT,
AND/OR of the top n).  Rules naming one term of every input, without hedges, also go in the
cell table (key = the terms' mixed-radix index), with per-input slot counts (the most terms
that can be non-zero at one point) for the sparse and single-sample paths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import product
from operator import itemgetter

import numpy as np

from ..arrays import Array
from ..dsl.statements import And, Atom, Not, Premise
from ..errors import ConfigError, Diagnostic, Location
from ..fuzzy.shapes import SHAPES, zones
from ..model.declarations import Behaviour
from .tables import AND, NOT, OR, PUSH, RuleCode, RuleRead, ScalarTerm, frozen_array

__all__ = ["MAX_COMBOS", "Columns", "combo_select", "compile_rules", "fail", "input_slots",
           "rule_codes", "rule_reads", "scalar_terms"]


MAX_COMBOS = 4096
"""Above this many slot combinations per sample the single-sample fast path is not used."""
MAX_LOOKUP = 1 << 22
"""Grid rule bases with at most this many cells get a direct cell -> rule lookup table."""


def fail(loc: Location, code: str, message: str) -> ConfigError:
    """The ConfigError of one problem the compiler still finds at ``loc``."""
    return ConfigError([Diagnostic(loc, code, message)])


class Columns:
    """Membership column layout: base terms, then derived (hedged) atoms."""

    def __init__(self, behaviour: Behaviour) -> None:
        self.behaviour = behaviour
        self.index = {v.name: i for i, v in enumerate(behaviour.inputs)}
        offsets = np.cumsum([0] + [len(v.terms) for v in behaviour.inputs])
        self.offsets = [int(o) for o in offsets]
        self.derived: dict[tuple[int, tuple[str, ...]], int] = {}

    def term(self, atom: Atom) -> tuple[int, int]:
        """(input index, local term index) of an atom."""
        variable = self.behaviour.input(atom.variable)
        if variable is None or variable.term(atom.term) is None:
            raise fail(atom.loc, "E201", f"'{atom.variable} is {atom.term}' names no input term "
                        f"of behaviour '{self.behaviour.name}'")
        return self.index[atom.variable], [t.name for t in variable.terms].index(atom.term)

    def column(self, atom: Atom) -> int:
        """The membership column of an atom (a derived column if it carries hedges)."""
        i, t = self.term(atom)
        base = self.offsets[i] + t
        if not atom.hedges:
            return base
        key = (base, atom.hedges)
        return self.derived.setdefault(key, self.offsets[-1] + len(self.derived))


def _conjuncts(p: Premise) -> list[Atom] | None:
    """The atoms of a pure conjunction (nested ands flattened), or None."""
    if isinstance(p, Atom):
        return [p]
    if isinstance(p, And):
        parts = [_conjuncts(q) for q in p.operands]
        return None if any(q is None for q in parts) else [a for q in parts for a in q or []]
    return None


def _emit(p: Premise, cols: Columns, code: list[tuple[int, int]]) -> None:
    if isinstance(p, Atom):
        code.append((PUSH, cols.column(p)))
    elif isinstance(p, Not):
        _emit(p.operand, cols, code)
        code.append((NOT, 0))
    else:
        for q in p.operands:
            _emit(q, cols, code)
        code.append((AND if isinstance(p, And) else OR, len(p.operands)))


def input_slots(behaviour: Behaviour) -> list[int]:
    """Per input, the most terms that can be non-zero at one point (from their supports; 1
    for an input without terms, whose unused slot holds a 0)."""
    counts = []
    for variable in behaviour.inputs:
        supports = [zones(t.shape, t.params)[0] or (0.0, 0.0, False, False)
                    for t in variable.terms]
        lows, highs, closed_lo, closed_hi = (np.array([s[j] for s in supports]).reshape(-1, 1)
                                             for j in range(4))
        ends = np.unique([v for v in (*lows.ravel(), *highs.ravel()) if math.isfinite(v)]
                         or [0.0])
        probes = np.concatenate([ends, (ends[:-1] + ends[1:]) / 2, [ends[0] - 1, ends[-1] + 1]])
        inside = ((probes > lows) | (closed_lo.astype(bool) & (probes == lows))) & \
                 ((probes < highs) | (closed_hi.astype(bool) & (probes == highs)))
        counts.append(max(int(inside.sum(axis=0).max(initial=0)), 1))
    return counts


@dataclass(frozen=True, eq=False)
class CompiledRules:
    """What :func:`compile_rules` finds: the premise matrix and program
    (:class:`~.tables.PremiseTables`) and the cell keys (:class:`~.tables.CellIndex`), with
    the meanings documented there."""

    premise: Array
    conjunctive: Array
    program: Array
    program_rules: Array
    program_starts: Array
    cell_keys: Array
    cell_lookup: Array
    cell_rules: Array
    strides: Array
    other_rules: Array


def compile_rules(behaviour: Behaviour, cols: Columns) -> CompiledRules:
    """The premise side of ``behaviour``'s rules: conjunctive rules as premise rows (and, when
    they conjoin a plain atom of every input, as cell keys), the others as postfix programs."""
    n_in = len(behaviour.inputs)
    premise = np.full((len(behaviour.rules), n_in), -1, dtype=np.int64)
    conjunctive = np.zeros(len(behaviour.rules), dtype=bool)
    code: list[tuple[int, int]] = []
    program_rules, starts = [], [0]
    counts = [len(v.terms) for v in behaviour.inputs]
    strides = [math.prod(counts[i + 1:]) for i in range(n_in)]
    keyed = math.prod(counts) < 2**62  # cell keys fit in int64
    cells: dict[int, int] = {}
    for r, rule in enumerate(behaviour.rules):
        atoms = _conjuncts(rule.premise)
        used = [cols.term(a)[0] for a in atoms] if atoms else []
        if atoms and len(set(used)) == len(used):
            conjunctive[r] = True
            for a, i in zip(atoms, used, strict=True):
                premise[r, i] = cols.column(a)
            if len(used) == n_in and not any(a.hedges for a in atoms) and keyed:
                key = sum(cols.term(a)[1] * strides[i] for a, i in zip(atoms, used, strict=True))
                cells.setdefault(key, r)
            continue
        _emit(rule.premise, cols, code)
        program_rules.append(r)
        starts.append(len(code))
    premise[premise < 0] = cols.offsets[-1] + len(cols.derived)  # the ones column
    in_cells = set(cells.values())
    keys = sorted(cells)
    return CompiledRules(
        premise=frozen_array(premise, np.int64), conjunctive=frozen_array(conjunctive, bool),
        program=frozen_array(np.array(code, dtype=np.int64).reshape(-1, 2), np.int64),
        program_rules=frozen_array(program_rules, np.int64),
        program_starts=frozen_array(starts, np.int64),
        cell_keys=frozen_array(keys, np.int64),
        cell_lookup=frozen_array(_lookup(keys, [cells[k] for k in keys], math.prod(counts)),
                                 np.int64),
        cell_rules=frozen_array([cells[k] for k in keys], np.int64),
        strides=frozen_array(strides if keyed else [0] * n_in, np.int64),
        other_rules=frozen_array([r for r in range(len(behaviour.rules))
                                  if conjunctive[r] and r not in in_cells], np.int64),
    )


def _lookup(keys: list[int], rules: list[int], size: int) -> Array:
    """The rule of every cell key, -1 where none (empty if more than MAX_LOOKUP keys)."""
    if size > MAX_LOOKUP or not keys:
        return np.zeros(0, np.int64)
    table = np.full(size, -1, dtype=np.int64)
    table[keys] = rules
    return table


def scalar_terms(behaviour: Behaviour, strides: Array) -> tuple[tuple[ScalarTerm, ...], ...]:
    """Per input, per term: (its part of a cell key, plain-Python membership, params, height)."""
    out = []
    for v, stride in zip(behaviour.inputs, strides.tolist(), strict=True):
        terms = []
        for k, t in enumerate(v.terms):
            scalar = SHAPES[t.shape].scalar
            assert scalar is not None  # inputs never have Takagi-Sugeno value terms
            terms.append((k * stride, scalar, tuple(t.params), t.height))
        out.append(tuple(terms))
    return tuple(out)


def rule_codes(rules: CompiledRules) -> tuple[RuleCode, ...]:
    """Every rule's premise as a plain-Python postfix program (:data:`~.tables.RuleCode`): a
    conjunctive rule reads its whole premise row, as the batch path does, then one AND."""
    program = [(int(op), int(arg)) for op, arg in rules.program.tolist()]
    starts = rules.program_starts.tolist()
    codes: list[RuleCode] = [(*((PUSH, int(c)) for c in row), (AND, len(row)))
                             for row in rules.premise.tolist()]
    for j, r in enumerate(rules.program_rules.tolist()):
        codes[r] = tuple(program[starts[j]:starts[j + 1]])
    return tuple(codes)


def rule_reads(codes: tuple[RuleCode, ...], order: tuple[int, ...]
               ) -> tuple[tuple[RuleRead, ...], Array]:
    """Each rule of ``order`` as the single-sample path reads it (:data:`~.tables.RuleRead`),
    and the same as a ``read_table`` (:class:`~.tables.OneSampleTables`): a program of
    pushes and one fold reads its columns by one ``itemgetter`` (in C), where the stack
    machine would cost a Python step per opcode."""
    reads: list[RuleRead] = []
    rows: list[list[int]] = []
    for r in order:
        *pushes, (op, arg) = codes[r]
        flat = all(o == PUSH for o, _ in pushes) and op in (AND, OR) and arg == len(pushes)
        columns = [c for _, c in pushes] if flat else []
        kind = (PUSH if len(columns) == 1 else op) if columns else NOT
        reads.append((r, kind, itemgetter(*columns) if columns else None))
        rows.append([r, kind, *columns])
    width = max(map(len, rows), default=2)
    table = frozen_array([row + [-1] * (width - len(row)) for row in rows], np.int64)
    return tuple(reads), table.reshape(len(rows), width)


def combo_select(slots: Array) -> Array:
    """Flat indices (I, C) into an (I, max slot) array for every combination of slots."""
    width = int(slots.max(initial=1))
    combos = np.array(list(product(*(range(int(k)) for k in slots))), dtype=np.int64)
    return combos.T + (np.arange(len(slots)) * width)[:, None]
