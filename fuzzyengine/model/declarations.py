"""The frozen model of a ruleset: what the user declared, resolved by name, with locations.

Built from a validated document by :mod:`fuzzyengine.model.build`; consumed by the compiler.  No
numpy, no randomness, no mutable state.  Every node keeps the source ``loc`` it came from;
locations are not part of equality, so two rules written in different places compare equal when
they say the same thing.

Rule premises are small expression trees (:class:`Atom`, :class:`Not`, :class:`And`,
:class:`Or`); a :class:`Grid` statement of the DSL stands for every combination of the terms of
its variables and is expanded into plain :class:`Rule` objects when the model is built.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from ..errors import UNKNOWN, Location

# Declared names, checked against the JSON Schema's enums in a test.
SHAPES = ("triangle", "trapezoid", "left_shoulder", "right_shoulder", "gaussian", "bell",
          "sigmoid", "ramp", "rectangle", "singleton", "constant", "linear", "s_shape",
          "z_shape", "pi_shape", "spike", "cosine", "concave", "semi_ellipse", "arc",
          "sigmoid_difference", "sigmoid_product", "gaussian_product", "binary", "discrete")
HEDGES = ("not", "very", "somewhat", "extremely", "seldom")


def _loc() -> Location:
    return field(default=UNKNOWN, compare=False, repr=False)  # type: ignore[return-value]


@dataclass(frozen=True)
class Term:
    """A linguistic term: a named membership shape with its parameters.

    ``params`` are positional, in the order of the shape's documentation (triangle a, b, c;
    gaussian mean, sigma; ...).  ``coefficients`` only exist for ``linear`` terms: one per
    behaviour input, by name, plus ``params == (constant,)``.
    """

    name: str
    shape: str
    params: tuple[float, ...]
    height: float = 1.0
    coefficients: tuple[tuple[str, float], ...] = ()
    loc: Location = _loc()


@dataclass(frozen=True)
class RuleSetShape:
    """The fixed shape of per-rule output sets, placed by a centre each rule gives.

    The paper's rule bases give every rule its own triangular output set whose *centre* is
    learned (eq. 26) and whose width is fixed: ``shape='triangle'`` with ``half_width``.
    ``initial_centre`` is the centre of a rule whose consequent is ``?`` (still to be learned).
    """

    shape: str
    half_width: float
    initial_centre: float
    loc: Location = _loc()


@dataclass(frozen=True)
class Defuzzifier:
    """How an output's aggregated set becomes a crisp value.

    ``method`` is one of ``centroid`` (discrete universe of ``points`` equally spaced points,
    both ends included: the paper's eqs. 12-13), ``centroid_midpoint`` (fuzzylite's midpoint
    rule at ``resolution``), ``centroid_exact`` (closed form for piecewise-linear sets),
    ``bisector``, ``mean_of_maximum``, ``smallest_of_maximum``, ``largest_of_maximum`` (these
    evaluate on ``points``/``resolution`` like the centroids), ``weighted_average`` and
    ``weighted_sum`` (Takagi-Sugeno and singletons).
    """

    method: str
    points: int | None = None
    resolution: int | None = None
    loc: Location = _loc()


@dataclass(frozen=True)
class NoFirePolicy:
    """What an output gives when no rule fires for it: ``error``, or ``default`` with ``value``
    (which may be NaN); ``warn`` also emits a warning.  Never a silent 0."""

    action: str
    value: float | None = None
    warn: bool = False
    loc: Location = _loc()


@dataclass(frozen=True)
class RangePolicy:
    """What happens to an input outside its universe: ``error``, ``clamp`` (to the universe) or
    ``evaluate`` (membership functions as written, fuzzylite's behaviour); NaN inputs are always
    an error unless ``evaluate`` (which propagates NaN memberships, as fuzzylite does)."""

    action: str
    warn: bool = False
    loc: Location = _loc()


@dataclass(frozen=True)
class Variable:
    """A linguistic variable: a universe ``[low, high]`` and its terms in declaration order."""

    name: str
    universe: tuple[float, float]
    terms: tuple[Term, ...]
    description: str = ""
    loc: Location = _loc()

    def term(self, name: str) -> Term | None:
        """The term called ``name``, or None."""
        return next((t for t in self.terms if t.name == name), None)


@dataclass(frozen=True)
class OutputVariable(Variable):
    """An output variable: also how it is defuzzified and what it gives when no rule fires."""

    defuzzifier: Defuzzifier = Defuzzifier("centroid", points=101)
    no_rule_fired: NoFirePolicy = NoFirePolicy("error")
    rule_sets: RuleSetShape | None = None


@dataclass(frozen=True)
class Operators:
    """The norms of a behaviour's rule block (names from :mod:`fuzzyengine.fuzzy.norms`)."""

    conjunction: str = "min"
    disjunction: str = "max"
    implication: str = "min"
    aggregation: str = "max"
    activation_threshold: float = 0.0
    """A rule fires only when its degree is >= this (fuzzylite C++ uses 1e-6); 0 = always."""
    loc: Location = _loc()


@dataclass(frozen=True)
class Atom:
    """``VARIABLE is HEDGE... TERM``; hedges apply right to left (``very not x`` = very(not x))."""

    variable: str
    term: str
    hedges: tuple[str, ...] = ()
    loc: Location = _loc()


@dataclass(frozen=True)
class Not:
    """``not (EXPR)``: the complement 1 - x."""

    operand: Premise
    loc: Location = _loc()


@dataclass(frozen=True)
class And:
    """Conjunction of two or more premises (the block's conjunction T-norm)."""

    operands: tuple[Premise, ...]
    loc: Location = _loc()


@dataclass(frozen=True)
class Or:
    """Disjunction of two or more premises (the block's disjunction S-norm)."""

    operands: tuple[Premise, ...]
    loc: Location = _loc()


Premise = Union[Atom, Not, And, Or]


@dataclass(frozen=True)
class Consequent:
    """``VARIABLE is ...``: a named term (with hedges), a centre for a per-rule set, or ``?``.

    Exactly one of ``term`` and ``centre`` is set, unless ``learned``: then neither is, and the
    rule's set sits at the variable's ``rule_sets.initial_centre`` until learning moves it.
    """

    variable: str
    term: str | None = None
    centre: float | None = None
    learned: bool = False
    hedges: tuple[str, ...] = ()
    loc: Location = _loc()


@dataclass(frozen=True)
class Rule:
    """``if PREMISE then CONSEQUENT, ... [with WEIGHT]``.

    ``tag`` names where the rule came from (``grid``, or the tag of the rules item it was
    written in, e.g. ``seed``), so learning can treat expert seeds apart.
    """

    premise: Premise
    consequents: tuple[Consequent, ...]
    weight: float = 1.0
    tag: str = ""
    loc: Location = _loc()


@dataclass(frozen=True)
class GridAxis:
    """One variable of a grid statement and the terms it ranges over (empty = all terms)."""

    variable: str
    terms: tuple[str, ...] = ()
    loc: Location = _loc()


@dataclass(frozen=True)
class Grid:
    """``grid A, B in [x, y], ... then OUT is ?, ...``: one conjunctive rule per combination.

    Expanded at build time, first axis slowest (row-major), into rules tagged ``grid``.  An
    explicit rule whose premise is exactly one cell's conjunction replaces that cell's
    consequents for the outputs it names.
    """

    axes: tuple[GridAxis, ...]
    consequents: tuple[Consequent, ...]
    weight: float = 1.0
    loc: Location = _loc()


Statement = Union[Rule, Grid]


@dataclass(frozen=True)
class Behaviour:
    """A named rule block over its own input and output variables."""

    name: str
    inputs: tuple[Variable, ...]
    outputs: tuple[OutputVariable, ...]
    rules: tuple[Rule, ...]
    operators: Operators = Operators()
    out_of_range: RangePolicy = RangePolicy("clamp")
    kind: str = "mamdani"
    """``mamdani`` (fuzzy output sets) or ``takagi_sugeno`` (constant/linear consequents)."""
    description: str = ""
    loc: Location = _loc()

    def input(self, name: str) -> Variable | None:
        """The input variable called ``name``, or None."""
        return next((v for v in self.inputs if v.name == name), None)

    def output(self, name: str) -> OutputVariable | None:
        """The output variable called ``name``, or None."""
        return next((v for v in self.outputs if v.name == name), None)


@dataclass(frozen=True)
class Ruleset:
    """A whole ruleset file: named behaviours plus declared constants."""

    name: str
    behaviours: tuple[Behaviour, ...]
    constants: tuple[tuple[str, float], ...] = ()
    description: str = ""
    path: str = field(default="", compare=False)
    """The file it was loaded from (not part of equality: the same content is the same ruleset)."""
    extras: tuple[tuple[str, object], ...] = field(default=(), compare=False, repr=False)
    """Validated top-level sections the core does not interpret (``learning``, ``selector``...),
    as plain data for the layers that do."""
    loc: Location = _loc()

    def behaviour(self, name: str) -> Behaviour | None:
        """The behaviour called ``name``, or None."""
        return next((b for b in self.behaviours if b.name == name), None)
