"""Compile a behaviour of the frozen model into read-only tables.

:func:`compile_behaviour` turns a :class:`~fuzzyengine.model.declarations.Behaviour` into
:class:`~fuzzyengine.compiler.tables.BehaviourTables` (the :class:`~fuzzyengine.inference.engine.Engine`
holds one per behaviour).  The compiler assumes a validated model; what it still cannot compile
(a shape a defuzzifier cannot handle...) is a ``ConfigError`` at the source.  The premise side
(membership columns, premise matrix and programs, the cell table) is
:mod:`fuzzyengine.compiler.premises`; this module adds the output tables.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ..arrays import Array
from ..dsl.statements import And, Atom, Consequent, Not, Premise, Rule
from ..fuzzy.defuzzifiers import DEFUZZIFIERS, check_method, grid_points
from ..fuzzy.norms import SNORMS, TNORMS
from ..fuzzy.shapes import SHAPES, check_params, padded, rule_set_params
from ..model.declarations import Behaviour, OutputVariable
from .premises import (
    MAX_COMBOS,
    Columns,
    CompiledRules,
    combo_select,
    compile_rules,
    fail,
    input_slots,
    rule_codes,
    rule_reads,
    scalar_terms,
)
from .tables import (
    NOT_SET,
    RULE_SET,
    BehaviourTables,
    CellIndex,
    ConsequentTables,
    InputTables,
    OneSampleTables,
    OutputTables,
    PremiseTables,
    ShapeGroup,
    frozen_array,
)

__all__ = ["compile_behaviour", "rule_label"]




def _premise_text(p: Premise, parent: str = "") -> str:
    if isinstance(p, Atom):
        return " ".join((p.variable, "is", *p.hedges, p.term))
    if isinstance(p, Not):
        return f"not ({_premise_text(p.operand)})"
    word = "and" if isinstance(p, And) else "or"
    text = f" {word} ".join(_premise_text(q, word) for q in p.operands)
    return f"({text})" if parent and parent != word else text


def _consequent_text(c: Consequent) -> str:
    what = "?" if c.learned else (f"{c.centre:g}" if c.term is None else " ".join((*c.hedges, c.term)))
    return f"{c.variable} is {what}"


def rule_label(rule: Rule) -> str:
    """The rule in DSL form: ``if d1 is VN and d2 is NR then v is 0.1 [with 0.5]``."""
    text = f"if {_premise_text(rule.premise)} then " + ", ".join(map(_consequent_text, rule.consequents))
    return text if rule.weight == 1.0 else f"{text} with {rule.weight:g}"


def _groups(behaviour: Behaviour, offsets: list[int]) -> tuple[ShapeGroup, ...]:
    found: dict[str, list[tuple[int, int, tuple[float, ...], float]]] = {}
    for i, variable in enumerate(behaviour.inputs):
        for t, term in enumerate(variable.terms):
            problem = check_params(term.shape, term.params)
            if problem or SHAPES[term.shape].value:
                raise fail(term.loc, "E301", f"input term '{variable.name}.{term.name}': "
                            f"{problem or 'Takagi-Sugeno values are for outputs only'}")
            found.setdefault(term.shape, []).append((offsets[i] + t, i, term.params, term.height))
    return tuple(ShapeGroup(shape, frozen_array([m[0] for m in members], np.int64),
                            frozen_array([m[1] for m in members], np.int64),
                            frozen_array(padded([m[2] for m in members])),
                            frozen_array([m[3] for m in members]))
                 for shape, members in found.items())


def _term_values(variable: OutputVariable, input_names: tuple[str, ...]) -> Array:
    rows = []
    for term in variable.terms:
        coefficients = dict(term.coefficients)
        constant = term.params[0] if term.params else 0.0
        rows.append([*(coefficients.get(n, 0.0) for n in input_names), constant])
    return np.array(rows, dtype=float).reshape(len(variable.terms), len(input_names) + 1)


def _rule_terms(behaviour: Behaviour, o: int) -> tuple[Array, Array, tuple[tuple[int, tuple[str, ...]], ...]]:
    variable = behaviour.outputs[o]
    names = [t.name for t in variable.terms]
    rule_term = np.full(len(behaviour.rules), NOT_SET, dtype=np.int64)
    centres = np.full(len(behaviour.rules), np.nan)
    hedges = []
    for r, rule in enumerate(behaviour.rules):
        for c in rule.consequents:
            if c.variable != variable.name:
                continue
            if c.term is not None:
                if c.term not in names:
                    raise fail(c.loc, "E202", f"output '{variable.name}' has no term '{c.term}'")
                rule_term[r] = names.index(c.term)
            else:
                if variable.rule_sets is None and behaviour.kind != "takagi_sugeno":
                    raise fail(c.loc, "E203", f"'{_consequent_text(c)}' needs "
                                f"'outputs.{variable.name}.rule_sets' to place per-rule sets")
                rule_term[r] = RULE_SET
                centres[r] = variable.rule_sets.initial_centre if c.learned and variable.rule_sets else \
                    (c.centre if c.centre is not None else np.nan)
            if c.hedges:
                hedges.append((r, c.hedges))
    return rule_term, centres, tuple(hedges)


def _set_grid(variable: OutputVariable, grid: Array, rule_term: Array,
              centres: Array) -> Array:
    """Each rule's output set on ``grid`` (R, P); zero rows for rules not setting the output."""
    rows = np.zeros((len(rule_term), len(grid)))
    for t, term in enumerate(variable.terms):
        mu = SHAPES[term.shape].kernel(grid[:, None], np.array([term.params], dtype=float),
                                       np.array([term.height]))[:, 0]
        rows[rule_term == t] = mu
    own = rule_term == RULE_SET
    if own.any() and variable.rule_sets is not None:
        shape = variable.rule_sets.shape
        params = rule_set_params(shape, centres[own], variable.rule_sets.half_width)
        rows[own] = SHAPES[shape].kernel(grid[:, None], params, np.ones(len(params))).T
    return rows


def _windows(rows: Array, variable: OutputVariable, grid: Array) -> tuple[Array, Array, int]:
    """Start (R,) and values (R, W) of each rule's support on the grid, and how many of the W
    columns those supports reach; W also covers any placement of a per-rule set (so learned
    centres may move)."""
    nonzero = rows > 0
    any_nz = nonzero.any(axis=1)
    first = np.where(any_nz, nonzero.argmax(axis=1), 0)
    last = np.where(any_nz, len(grid) - 1 - nonzero[:, ::-1].argmax(axis=1), 0)
    width = used = int((last - first + 1).max(initial=1))
    sets = variable.rule_sets
    if sets is not None and len(grid) > 1:
        dx = grid[1] - grid[0]
        span = len(grid) if sets.shape == "gaussian" else int(2 * sets.half_width / dx) + 3
        width = max(width, min(span, len(grid)))
    extended = np.concatenate([rows, np.zeros((len(rows), width))], axis=1)
    index = first[:, None] + np.arange(width)
    return first, np.take_along_axis(extended, index, axis=1), used


def _compile_output(behaviour: Behaviour, o: int, input_names: tuple[str, ...]
                    ) -> tuple[OutputTables, Array, Array]:
    variable = behaviour.outputs[o]
    d = variable.defuzzifier
    rule_set_shape = (variable.rule_sets.shape,) if variable.rule_sets else ()
    shapes = (*(t.shape for t in variable.terms), *rule_set_shape)
    problem = check_method(d.method, behaviour.operators.implication, behaviour.operators.aggregation, shapes)
    if problem:
        raise fail(d.loc, "E302", f"output '{variable.name}': {problem}")
    for term in variable.terms:
        message = None if term.shape == "linear" else check_params(term.shape, term.params)
        if message:
            raise fail(term.loc, "E301", f"output term '{variable.name}.{term.name}': {message}")
    low, high = variable.universe
    kind = DEFUZZIFIERS[d.method].kind
    grid = grid_points(d.method, low, high, d.points, d.resolution) if kind == "grid" else np.zeros(0)
    rule_term, centres, hedges = _rule_terms(behaviour, o)
    rows = _set_grid(variable, grid, rule_term, centres) if kind == "grid" else \
        np.zeros((len(rule_term), 0))
    start, window, used = _windows(rows, variable, grid) if kind == "grid" else \
        (np.zeros(len(rule_term), np.int64), np.zeros((len(rule_term), 0)), 0)
    centre_of = [SHAPES[t.shape].centre for t in variable.terms]
    policy = variable.no_rule_fired
    table = OutputTables(
        name=variable.name, universe=(float(low), float(high)), method=d.method,
        grid=frozen_array(grid), term_names=tuple(t.name for t in variable.terms),
        term_shapes=tuple(t.shape for t in variable.terms),
        term_params=tuple(tuple(t.params) for t in variable.terms),
        term_heights=frozen_array([t.height for t in variable.terms]),
        term_values=frozen_array(_term_values(variable, input_names)),
        term_centres=frozen_array([f(t.params) if f else np.nan
                                   for f, t in zip(centre_of, variable.terms, strict=True)]),
        rule_term=frozen_array(rule_term, np.int64), rule_hedges=hedges,
        set_shape=variable.rule_sets.shape if variable.rule_sets else None,
        half_width=float(variable.rule_sets.half_width) if variable.rule_sets else 0.0,
        window_start=frozen_array(start, np.int64), window=frozen_array(window),
        window_used=used, no_fire_action=policy.action,
        no_fire_value=float(policy.value) if policy.value is not None else math.nan,
        no_fire_warn=policy.warn)
    return table, centres, rows


def _check_operators(behaviour: Behaviour) -> None:
    """E012 for an operator that names no norm: the schema refuses it in a file, but a model
    built in code reaches the compiler unchecked (and inference would fail on it)."""
    ops = behaviour.operators
    for name, value, norms in (("conjunction", ops.conjunction, TNORMS),
                               ("disjunction", ops.disjunction, SNORMS),
                               ("implication", ops.implication, TNORMS),
                               ("aggregation", ops.aggregation, SNORMS)):
        if value not in norms:
            raise fail(behaviour.loc, "E012", f"behaviour '{behaviour.name}': operators.{name} "
                       f"must be one of {', '.join(norms)}; found {value!r}")


def compile_behaviour(behaviour: Behaviour) -> BehaviourTables:
    """The read-only tables of ``behaviour`` (see :class:`~fuzzyengine.compiler.tables.BehaviourTables`)."""
    _check_operators(behaviour)
    cols = Columns(behaviour)
    rules = compile_rules(behaviour, cols)
    input_names = tuple(v.name for v in behaviour.inputs)
    compiled = [_compile_output(behaviour, o, input_names) for o in range(len(behaviour.outputs))]
    grids = [c[2] for c in compiled]
    ops = behaviour.operators
    derived = sorted(cols.derived.items(), key=lambda item: item[1])
    slots = input_slots(behaviour)
    combos = combo_select(np.array(slots)) if math.prod(slots) <= MAX_COMBOS else np.zeros((len(slots), 0))
    inputs = InputTables(
        universes=frozen_array([v.universe for v in behaviour.inputs]).reshape(-1, 2),
        range_action=behaviour.out_of_range.action, range_warn=behaviour.out_of_range.warn,
        groups=_groups(behaviour, cols.offsets), term_offsets=frozen_array(cols.offsets, np.int64),
        derived_base=frozen_array([key[0] for key, _ in derived], np.int64),
        derived_hedges=tuple(key[1] for key, _ in derived),
        ones_column=cols.offsets[-1] + len(derived))
    premises = PremiseTables(
        premise=rules.premise, conjunctive=rules.conjunctive, program=rules.program,
        program_rules=rules.program_rules, program_starts=rules.program_starts,
        weights=frozen_array([r.weight for r in behaviour.rules]),
        unit_weights=all(r.weight == 1.0 for r in behaviour.rules),
        threshold=float(ops.activation_threshold), conjunction=ops.conjunction,
        disjunction=ops.disjunction)
    cells = CellIndex(
        keys=rules.cell_keys, rules=rules.cell_rules, lookup=rules.cell_lookup,
        strides=rules.strides, other_rules=rules.other_rules,
        slots=frozen_array(slots, np.int64), combos=frozen_array(combos, np.int64),
        slot_width=max(slots, default=1))
    centres = np.stack([c[1] for c in compiled], axis=1).reshape(len(behaviour.rules), -1)
    one_sample = OneSampleTables(
        scalar_terms=scalar_terms(behaviour, rules.strides),
        universe_lows=tuple(float(v.universe[0]) for v in behaviour.inputs),
        universe_highs=tuple(float(v.universe[1]) for v in behaviour.inputs),
        fast_single=(fast := _fast_single(behaviour, rules, len(combos[0]) if combos.size else 0)),
        python_single=not fast and _python_single(behaviour),
        derived_list=tuple((key[0], key[1]) for key, _ in derived),
        rule_codes=(codes := rule_codes(rules)),
        weight_list=tuple(float(r.weight) for r in behaviour.rules),
        grid_bounds=tuple(int(b) for b in np.cumsum([0] + [c[2].shape[1] for c in compiled])),
        fire_order=(order := tuple(np.concatenate([np.flatnonzero(rules.conjunctive),
                                                   rules.program_rules]).tolist())),
        rule_reads=(reads := rule_reads(codes, order))[0], read_table=reads[1],
        weighted_single=_weighted_single(behaviour),
        rule_terms=tuple(tuple(c[0].rule_term.tolist()) for c in compiled),
        centre_list=tuple(tuple(row) for row in centres.tolist()),
        exact_scalars=all(t.shape in _exact_twins() for v in behaviour.inputs for t in v.terms),
        dense_weighted=_dense_weighted(behaviour, compiled))
    consequents = ConsequentTables(
        centres=frozen_array(centres),
        rule_grid=frozen_array(np.concatenate(grids, axis=1) if grids
                               else np.zeros((len(behaviour.rules), 0))),
        grid_offsets=frozen_array(np.cumsum([0] + [g.shape[1] for g in grids]), np.int64),
        grids=frozen_array(np.concatenate([c[0].grid for c in compiled]) if compiled else []),
        implication=ops.implication, aggregation=ops.aggregation,
        window_starts=frozen_array(np.stack([c[0].window_start for c in compiled], axis=1)
                                   .reshape(len(behaviour.rules), -1), np.int64),
        window_widths=frozen_array([c[0].window.shape[1] for c in compiled], np.int64))
    return BehaviourTables(
        name=behaviour.name, kind=behaviour.kind, input_names=input_names,
        output_names=tuple(v.name for v in behaviour.outputs),
        term_names=tuple(tuple(t.name for t in v.terms) for v in behaviour.inputs),
        rule_labels=tuple(rule_label(r) for r in behaviour.rules),
        inputs=inputs, premises=premises, cells=cells, one_sample=one_sample,
        consequents=consequents, outputs=tuple(c[0] for c in compiled))


def _consequent_hedges(behaviour: Behaviour) -> bool:
    """Whether a rule hedges a consequent (the single-sample and dense paths leave them out)."""
    return any(c.hedges for r in behaviour.rules for c in r.consequents)


def _fast_single(behaviour: Behaviour, rules: CompiledRules, n_combos: int) -> bool:
    """Whether :func:`~fuzzyengine.inference.evaluation.infer_one` may take its sparse path: Mamdani grid
    outputs or weighted ones (:func:`_weighted_single`) aggregated by max or sum, every rule in
    the cell table, few slot combinations."""
    grid_only = all(DEFUZZIFIERS[v.defuzzifier.method].kind == "grid" for v in behaviour.outputs)
    hedged = _consequent_hedges(behaviour)
    n_cells = len(rules.cell_rules)
    return (((behaviour.kind == "mamdani" and grid_only) or _weighted_single(behaviour))
            and not hedged and n_combos > 0
            and behaviour.operators.aggregation in ("max", "unbounded_sum")
            and n_cells == len(behaviour.rules) and len(rules.cell_lookup) > 0)


PIECEWISE_TWINS = frozenset({"triangle", "trapezoid", "left_shoulder", "right_shoulder", "ramp",
                             "rectangle", "singleton"})
"""Input shapes whose scalar twin does the kernel's arithmetic (+, -, *, /, comparisons) in the
same order, so it gives the kernel's numbers bit for bit."""


@functools.cache
def _exact_twins() -> frozenset[str]:
    """:data:`PIECEWISE_TWINS`, and the gaussian when this machine's ``math.exp`` and
    ``np.exp`` agree bit for bit (numpy uses the C library's exp unless it has a SIMD one of its
    own, as with AVX-512)."""
    z = np.linspace(-40.0, 0.0, 4001) ** 2 * -0.5
    same = np.array_equal(np.exp(z), [math.exp(v) for v in z.tolist()])
    return PIECEWISE_TWINS | ({"gaussian"} if same else set())


def _python_single(behaviour: Behaviour) -> bool:
    """Whether :func:`~fuzzyengine.inference.evaluation.infer_one` may fire the rules in plain
    Python where the cell path does not apply: the batch path's numbers exactly (Mamdani grid
    outputs aggregated by max with implication min or product, or weighted outputs
    (:func:`_weighted_single`); min/max connectives, exact scalar twins, no consequent
    hedges)."""
    ops = behaviour.operators
    grid = (behaviour.kind == "mamdani" and ops.aggregation == "max"
            and ops.implication in ("min", "product")
            and all(DEFUZZIFIERS[v.defuzzifier.method].kind == "grid" for v in behaviour.outputs))
    return ((grid or _weighted_single(behaviour))
            and not _consequent_hedges(behaviour)
            and (ops.conjunction, ops.disjunction) == ("min", "max")
            and all(t.shape in _exact_twins() for v in behaviour.inputs for t in v.terms))


def _weighted_single(behaviour: Behaviour) -> bool:
    """Whether every output is a weighted average or sum (not Tsukamoto) whose firings of a
    term merge by max or by sum: what :func:`~fuzzyengine.inference.one_sample.python_weighted`
    computes with the batch path's arithmetic, in the batch path's order."""
    return _weighted_by(behaviour, ("weighted_average", "weighted_sum"))


def _weighted_by(behaviour: Behaviour, methods: tuple[str, ...]) -> bool:
    """Whether every output is defuzzified by one of ``methods`` and the firings of a term
    merge by max or by sum."""
    return (bool(behaviour.outputs) and behaviour.operators.aggregation in ("max", "unbounded_sum")
            and all(v.defuzzifier.method in methods for v in behaviour.outputs))


DENSE_WEIGHTED_RULES = 256
"""The most rules whose batches :func:`_dense_weighted` admits: strengths (rows, rules) dense."""


def _dense_weighted(behaviour: Behaviour, compiled: list[tuple[OutputTables, Array, Array]]
                    ) -> bool:
    """Whether batches may take :func:`~fuzzyengine.inference.aggregation.dense_weighted`:
    weighted outputs (:func:`_weighted_single`, or Tsukamoto's) whose consequents are all named
    terms (no per-rule sets), and few rules."""
    return (_weighted_by(behaviour, ("weighted_average", "weighted_sum", "tsukamoto"))
            and len(behaviour.rules) <= DENSE_WEIGHTED_RULES
            and not any((c[0].rule_term == RULE_SET).any() for c in compiled))
