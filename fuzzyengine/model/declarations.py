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

from ..dsl.statements import Rule
from ..errors import Location, located

# Declared names, checked against the JSON Schema's enums in a test.
SHAPES = ("triangle", "trapezoid", "left_shoulder", "right_shoulder", "gaussian", "bell",
          "sigmoid", "ramp", "rectangle", "singleton", "constant", "linear", "s_shape",
          "z_shape", "pi_shape", "spike", "cosine", "concave", "semi_ellipse", "arc",
          "sigmoid_difference", "sigmoid_product", "gaussian_product", "binary", "discrete")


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
    loc: Location = located()
    label: str | None = None
    """The name as an imported file wrote it (a MATLAB 'Food-Quality'): export writes it back."""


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
    loc: Location = located()


@dataclass(frozen=True)
class Defuzzifier:
    """How an output's aggregated set becomes a crisp value.

    ``method`` is one of ``centroid`` (discrete universe of ``points`` equally spaced points,
    both ends included: the paper's eqs. 12-13), ``centroid_trapezoidal`` (the same points by
    the trapezoidal rule: Octave's fuzzy-logic-toolkit), ``centroid_midpoint`` (fuzzylite's midpoint
    rule at ``resolution``), ``centroid_exact`` (closed form for piecewise-linear sets),
    ``bisector``, ``mean_of_maximum``, ``smallest_of_maximum``, ``largest_of_maximum`` (these
    evaluate on ``points``/``resolution`` like the centroids), ``weighted_average`` and
    ``weighted_sum`` (Takagi-Sugeno and singletons).
    """

    method: str
    points: int | None = None
    resolution: int | None = None
    loc: Location = located()


@dataclass(frozen=True)
class NoFirePolicy:
    """What an output gives when no rule fires for it: ``error``, or ``default`` with ``value``
    (which may be NaN); ``warn`` also emits a warning.  Never a silent 0."""

    action: str
    value: float | None = None
    warn: bool = False
    loc: Location = located()


@dataclass(frozen=True)
class RangePolicy:
    """What happens to an input outside its universe: ``error``, ``clamp`` (to the universe) or
    ``evaluate`` (membership functions as written, fuzzylite's behaviour); NaN inputs are always
    an error unless ``evaluate`` (which propagates NaN memberships, as fuzzylite does)."""

    action: str
    warn: bool = False
    loc: Location = located()


@dataclass(frozen=True)
class Variable:
    """A linguistic variable: a universe ``[low, high]`` and its terms in declaration order."""

    name: str
    universe: tuple[float, float]
    terms: tuple[Term, ...]
    description: str = ""
    loc: Location = located()
    label: str | None = None
    """The name as an imported file wrote it (a MATLAB 'Food-Quality'): export writes it back."""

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
    loc: Location = located()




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
    loc: Location = located()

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
    loc: Location = located()

    def behaviour(self, name: str) -> Behaviour | None:
        """The behaviour called ``name``, or None."""
        return next((b for b in self.behaviours if b.name == name), None)
