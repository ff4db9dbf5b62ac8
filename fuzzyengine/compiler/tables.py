"""Compiled tables of a behaviour: read-only numpy arrays with documented shapes.

Produced only by :func:`fuzzyengine.compiler.behaviour.compile_behaviour`; consumed by the pure functions
of :mod:`fuzzyengine.inference.evaluation`.  Shapes use I = inputs, O = outputs, R = rules, C = membership
columns, P = grid points of an output, T = terms of an output.

Membership columns: the base terms of every input in declaration order (input 0's terms, then
input 1's...), then one *derived* column per distinct hedged atom (``x is very low``), then a
final column of ones that an unused premise slot points at (T(a, 1) = a for every T-norm).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..arrays import Array

# Opcodes of the premise program (postfix): PUSH column, NOT, AND n operands, OR n operands.
PUSH, NOT, AND, OR = 0, 1, 2, 3

NOT_SET = -2
"""``OutputTables.rule_term`` of a rule that does not set the output."""
RULE_SET = -1
"""``OutputTables.rule_term`` of a rule with its own per-rule set (or TS per-rule constant)."""


def frozen_array(values: object, dtype: type = float) -> Array:
    """A read-only copy of ``values`` as an array of ``dtype``."""
    array: Array = np.array(values, dtype=dtype)
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class ShapeGroup:
    """Every input term of one shape, evaluated by one kernel call.

    ``columns`` (k,) membership column of each term; ``inputs`` (k,) its input index;
    ``params`` (k, arity); ``heights`` (k,).
    """

    shape: str
    columns: Array
    inputs: Array
    params: Array
    heights: Array


@dataclass(frozen=True, eq=False)
class OutputTables:
    """One output variable: its sets, how it is defuzzified, what happens when nothing fires.

    ``grid`` (P,) the points the aggregated set is sampled at (empty for ``centroid_exact`` and
    the weighted methods).  ``term_shapes``/``term_params``/``term_heights`` (T,) describe the
    named output terms; Takagi-Sugeno value terms have ``term_values`` (T, I + 1): coefficients
    then constant.  ``term_centres`` (T,) the centre a weighted method uses (NaN if none).
    ``rule_term`` (R,) index of each rule's named term, :data:`RULE_SET` for a per-rule set
    centred at ``BehaviourTables.consequents.centres[:, o]``, :data:`NOT_SET` when the rule says nothing
    about this output.  ``rule_hedges`` ((rule, hedges), ...) hedges on consequents (applied to
    the rule's degree, as fuzzylite).  ``window_start`` (R,) and ``window`` (R, W): each rule's
    set on the grid restricted to W points from its start (its support), for the compiled
    centres; zero rows for rules not setting this output.  ``window_used``: how many of the W
    columns some compiled set reaches (W leaves room for a per-rule set moved anywhere).
    """

    name: str
    universe: tuple[float, float]
    method: str
    grid: Array
    term_names: tuple[str, ...]
    term_shapes: tuple[str, ...]
    term_params: tuple[tuple[float, ...], ...]
    term_heights: Array
    term_values: Array
    term_centres: Array
    rule_term: Array
    rule_hedges: tuple[tuple[int, tuple[str, ...]], ...]
    set_shape: str | None
    half_width: float
    window_start: Array
    window: Array
    window_used: int = field(compare=False)  # derived from ``window``: not in fingerprints
    no_fire_action: str
    no_fire_value: float
    no_fire_warn: bool


@dataclass(frozen=True, eq=False)
class InputTables:
    """The inputs and their membership columns.

    ``universes`` (I, 2) and the out-of-range policy (``range_action``, ``range_warn``);
    ``groups`` shape groups of the base terms; ``term_offsets`` (I + 1,) first base column of
    each input; ``derived_base`` (D,) and ``derived_hedges`` the derived columns (base column,
    hedges); ``ones_column`` = C - 1.
    """

    universes: Array
    range_action: str
    range_warn: bool
    groups: tuple[ShapeGroup, ...]
    term_offsets: Array
    derived_base: Array
    derived_hedges: tuple[tuple[str, ...], ...]
    ones_column: int


@dataclass(frozen=True, eq=False)
class PremiseTables:
    """How every rule's degree is computed from the membership columns.

    ``premise`` (R, I) the membership column each conjunctive rule reads per input
    (``ones_column`` where the input is not used, and throughout for program rules);
    ``conjunctive`` (R,) bool; ``program`` (L, 2) postfix (opcode, argument) for the other
    rules, ``program_rules`` (Rp,) and ``program_starts`` (Rp + 1,) their slices.
    ``weights`` (R,) (``unit_weights`` if all are 1), the activation ``threshold``, and the
    ``conjunction`` and ``disjunction`` norms.
    """

    premise: Array
    conjunctive: Array
    program: Array
    program_rules: Array
    program_starts: Array
    weights: Array
    unit_weights: bool
    threshold: float
    conjunction: str
    disjunction: str


@dataclass(frozen=True, eq=False)
class CellIndex:
    """The rules that conjoin one plain atom of *every* input (the common grid case), found by
    key instead of evaluated one by one, and the slots of the sparse path.

    ``keys`` (Rc,) sorted int64 keys sum_i term_i * strides[i], ``rules`` (Rc,) their rule
    indices, ``lookup`` (prod T_i,) the rule of every key or -1 (empty when there are too many
    keys), ``strides`` (I,); ``other_rules`` the remaining conjunctive rules.  ``slots`` (I,)
    the most terms of each input that can be non-zero at once (from supports); ``combos``
    (I, C) flat indices into an (I, max slot) array for each of the C combinations of slots
    (empty when C is too large), ``slot_width`` = max slot.
    """

    keys: Array
    rules: Array
    lookup: Array
    strides: Array
    other_rules: Array
    slots: Array
    combos: Array
    slot_width: int


ScalarTerm = tuple[int, Callable[[float, Sequence[float], float], float], tuple[float, ...], float]
"""One input term on the single-sample path: (cell key part, plain-Python membership function,
params, height)."""


RuleCode = tuple[tuple[int, int], ...]
"""One rule's premise as a postfix program over the membership columns, in plain Python:
(PUSH, column), (NOT, 0), (AND, n) or (OR, n); a conjunctive rule is its premise row pushed
(the ones column included) and one AND."""

RuleRead = tuple[int, int, Callable[[Sequence[float]], Any] | None]
"""One rule as the single-sample path fires it: (rule, op, getter).  A program that pushes
columns and folds them once reads them with one ``operator.itemgetter``: op PUSH (one column:
the degree is what the getter reads), AND (the least of what it reads) or OR (the greatest);
any other program has op NOT and no getter (its :data:`RuleCode` runs)."""


@dataclass(frozen=True, eq=False)
class OneSampleTables:
    """The single-sample path: ``scalar_terms`` per input, per term; ``universe_lows`` and
    ``universe_highs`` the universes' ends as floats; ``fast_single`` whether the path applies
    (Mamdani grid outputs, max or sum aggregation, every rule in the cell index's lookup
    table).

    ``python_single``: whether any other rule base is fired in plain Python instead
    (Mamdani grid outputs aggregated by max or weighted outputs, min/max connectives, input
    shapes whose scalar
    twin is the kernel's arithmetic exactly): ``derived_list`` the derived columns as (base
    column, hedges), ``rule_codes`` (R,) every rule's :data:`RuleCode`, ``weight_list`` (R,)
    the weights as floats; ``grid_bounds`` (O + 1,) the grid offsets as ints.

    ``fire_order`` (R,): the rules in the order the batch path lists one row's firings
    (conjunctive rules, then premise programs), which the sums of the weighted methods follow;
    ``rule_reads`` (R,) every rule's :data:`RuleRead`, in ``fire_order``, and ``read_table``
    the same as an array for compiled loops, one row per rule in that order: (rule, op,
    columns..., -1 padding), op NOT where the rule is not a single fold (no columns);
    ``weighted_single``: whether the outputs are weighted averages or sums, defuzzified by
    :func:`~fuzzyengine.inference.one_sample.python_weighted`; ``rule_terms`` (O, R) and
    ``centre_list`` (R, O) ``OutputTables.rule_term`` and the compiled centres as lists;
    ``exact_scalars``: whether every input term's scalar twin gives its kernel's numbers bit
    for bit (so a few rows' memberships may be computed in plain Python); ``dense_weighted``:
    whether batches of weighted outputs of named terms only are defuzzified from dense
    strengths (:func:`~fuzzyengine.inference.aggregation.dense_weighted`)."""

    scalar_terms: tuple[tuple[ScalarTerm, ...], ...]
    universe_lows: tuple[float, ...]
    universe_highs: tuple[float, ...]
    fast_single: bool
    python_single: bool = False
    derived_list: tuple[tuple[int, tuple[str, ...]], ...] = ()
    rule_codes: tuple[RuleCode, ...] = ()
    weight_list: tuple[float, ...] = ()
    grid_bounds: tuple[int, ...] = ()
    fire_order: tuple[int, ...] = ()
    rule_reads: tuple[RuleRead, ...] = ()
    read_table: Array = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    weighted_single: bool = False
    rule_terms: tuple[tuple[int, ...], ...] = ()
    centre_list: tuple[tuple[float, ...], ...] = ()
    exact_scalars: bool = False
    dense_weighted: bool = False


@dataclass(frozen=True, eq=False)
class ConsequentTables:
    """The rules' output sets, across outputs.

    ``centres`` (R, O) per-rule set centres (NaN where a rule does not set a per-rule set of
    that output); ``rule_grid`` (R, sum P) every rule's output set on each output's grid
    (compiled centres), concatenated at ``grid_offsets`` (O + 1,), as are the grids themselves
    in ``grids`` (sum P,); the ``implication`` and ``aggregation`` norms.  ``window_starts``
    (R, O) and ``window_widths`` (O,): each output's ``OutputTables.window_start`` and window
    width side by side, so that a compiled loop folds only the windows of every output at once.
    """

    centres: Array
    rule_grid: Array
    grid_offsets: Array
    grids: Array
    implication: str
    aggregation: str
    window_starts: Array
    window_widths: Array


@dataclass(frozen=True, eq=False)
class BehaviourTables:
    """Everything inference needs about one behaviour, as read-only arrays, in named parts:
    :class:`InputTables`, :class:`PremiseTables`, :class:`CellIndex`,
    :class:`OneSampleTables`, :class:`ConsequentTables` and one :class:`OutputTables` per
    output (O,); names for reports."""

    name: str
    kind: str
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    term_names: tuple[tuple[str, ...], ...]
    rule_labels: tuple[str, ...]
    inputs: InputTables
    premises: PremiseTables
    cells: CellIndex
    one_sample: OneSampleTables
    consequents: ConsequentTables
    outputs: tuple[OutputTables, ...]

    @property
    def n_rules(self) -> int:
        """Number of rules R."""
        return len(self.rule_labels)
