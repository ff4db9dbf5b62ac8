"""Plan an export: our model's behaviours as fuzzylite's engine, rule blocks, terms and rules.

Shared by the FLL and FCL writers (:mod:`fuzzyengine.interop.export`).  The plan is exact
(fuzzylite computes the same outputs), or it refuses with a diagnostic at the YAML location of
what cannot be written (E084).  What needs translating:

- per-rule output sets (``v is 0.213``, learned centres) become ordinary terms of the
  variable's ``rule_sets`` shape: one per distinct centre, or one per rule when a weighted
  output would otherwise merge two rules' weights (fuzzylite 8 merges a term's activations);
- ``centroid`` on ``points`` P (the paper's ``linspace(low, high, P)``) becomes fuzzylite's
  midpoint Centroid at resolution P over the range widened by half a step each side, whose
  midpoints are exactly those P points (likewise the other sampling defuzzifiers);
- shoulders become Ramps; ``not (A and B)`` becomes ``not A or not B`` when the block's norms
  are De Morgan duals; consequent hedges are regrouped for fuzzylite's cascade (a hedge also
  applies to the conclusions after it, see :mod:`fuzzyengine.interop.rules`), splitting a rule
  when its hedges cannot be chained; a power hedge ``^h`` is refused (fuzzylite has none);
- several behaviours become one engine with a rule block each when they share their inputs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..dsl.statements import And, Atom, Not, Premise, Rule, hedge_power
from ..errors import ConfigError, Diagnostic, Location
from ..fuzzy.shapes import SHAPES, rule_set_params
from ..model.declarations import Behaviour, OutputVariable, Ruleset, RuleSetShape, Term
from .convert import INTEGRAL, SNORMS, TNORMS, WEIGHTED
from .terms import FLL_SHAPES

CANNOT = "E084"
"""A ruleset feature the target format cannot express."""

FUZZYLITE_WORDS = frozenset((
    "if", "then", "is", "and", "or", "with", "not", "very", "somewhat", "extremely", "any",
    "seldom", "abs", "acos", "acosh", "asin", "asinh", "atan", "atan2", "atanh", "ceil", "cos",
    "cosh", "eq", "exp", "fabs", "floor", "fmod", "ge", "gt", "le", "log", "log10", "log1p",
    "lt", "max", "min", "neq", "pi", "pow", "round", "sin", "sinh", "sqrt", "tan", "tanh"))
"""Words fuzzylite's rule parser reads as keywords, hedges or functions: never names."""

FLL_TNORMS = {ours: theirs for theirs, ours in TNORMS.items()}
FLL_SNORMS = {ours: theirs for theirs, ours in SNORMS.items()}
FLL_METHODS = {"centroid": "Centroid", "tsukamoto": "WeightedAverage",
               **{ours: theirs for theirs, ours in (*INTEGRAL.items(), *WEIGHTED.items())}}
_CLASSES = {**{shape: fll for fll, (shape, _) in FLL_SHAPES.items()}, "discrete": "Discrete"}
_DUALS = {"min": "max", "product": "probabilistic_sum", "bounded_difference": "bounded_sum",
          "drastic_product": "drastic_sum", "einstein_product": "einstein_sum",
          "hamacher_product": "hamacher_sum", "nilpotent_minimum": "nilpotent_maximum"}


@dataclass
class TermOut:
    """A term as fuzzylite writes it: class name, parameters, height; ``shape`` is ours
    (FCL writes shoulders, triangles and trapezoids as IEC points)."""

    name: str
    kind: str
    params: list[float]
    height: float = 1.0
    shape: str = ""


@dataclass
class OutputOut:
    """An output variable ready to write: terms (per-rule sets made terms), range, method."""

    variable: OutputVariable
    universe: tuple[float, float]
    terms: list[TermOut]
    method: str
    resolution: int | None
    aggregation: str | None
    notes: list[str] = field(default_factory=list)
    rule_terms: dict[tuple[int, int], str] = field(default_factory=dict)
    """(rule index, consequent index) → the term standing for that per-rule set."""


def selected(ruleset: Ruleset, behaviour: str | None) -> tuple[Behaviour, ...]:
    """The behaviours to write: ``behaviour``, or all when they share their inputs."""
    if behaviour is not None:
        found = ruleset.behaviour(behaviour)
        if found is None:
            raise cannot(ruleset.loc, f"no behaviour '{behaviour}'; expected one of "
                          f"{', '.join(b.name for b in ruleset.behaviours)}")
        return (found,)
    first = ruleset.behaviours[0]
    outputs = {v.name for v in first.outputs}
    for other in ruleset.behaviours[1:]:
        shared = outputs & {v.name for v in other.outputs}
        outputs |= {v.name for v in other.outputs}
        if other.inputs != first.inputs or other.out_of_range != first.out_of_range or shared:
            raise cannot(other.loc, f"behaviours '{first.name}' and '{other.name}' do not share "
                         "the same inputs (and range policy) with distinct outputs, so they "
                         "cannot be one engine; export one with --behaviour NAME "
                         "(behaviour=NAME in Python)")
    return ruleset.behaviours


def output_plan(behaviour: Behaviour, variable: OutputVariable) -> OutputOut:
    """How ``variable`` is written: its terms, sampling, and the per-rule sets as terms."""
    method, points = variable.defuzzifier.method, variable.defuzzifier.points
    low, high = variable.universe
    notes: list[str] = []
    resolution = variable.defuzzifier.resolution
    if method not in FLL_METHODS:   # centroid_exact, centroid_trapezoidal
        raise cannot(variable.defuzzifier.loc, f"{method} has no fuzzylite equivalent; "
                     "use centroid_midpoint with a resolution")
    if method in ("centroid", *INTEGRAL.values()) and resolution is None:
        count = points or 101
        step = (high - low) / (count - 1)
        low, high, resolution = low - step / 2, high + step / 2, count
        notes.append(f"range widened by half a step: the midpoints at resolution {count} are "
                     f"exactly fuzzyengine's {count} points from {number(variable.universe[0])} "
                     f"to {number(variable.universe[1])}")
    weighted = method in (*WEIGHTED.values(), "tsukamoto")
    terms = [term_out(t, behaviour, weighted and method != "tsukamoto") for t in variable.terms]
    aggregation = behaviour.operators.aggregation
    plan = OutputOut(variable, (low, high), terms, method, resolution,
                     None if weighted and aggregation == "unbounded_sum" else aggregation, notes)
    rule_set_terms(behaviour, plan, weighted)
    return plan


def term_out(term: Term, behaviour: Behaviour, weighted: bool = False) -> TermOut:
    """One of our terms as a fuzzylite term (a Constant at its centre under weights)."""
    p = list(term.params)
    if term.shape == "linear":
        coefficients = dict(term.coefficients)
        return TermOut(term.name, "Linear", [coefficients.get(v.name, 0.0)
                                             for v in behaviour.inputs] + p, shape="linear")
    if term.shape == "constant" or (weighted and behaviour.kind == "mamdani"):
        centre = SHAPES[term.shape].centre
        if centre is None:
            raise cannot(term.loc, f"a {term.shape} term has no centre for a weighted "
                         "defuzzifier to use")
        return TermOut(term.name, "Constant", [centre(p)], shape="constant")
    if term.shape in ("left_shoulder", "right_shoulder"):
        ramp = [p[1], p[0]] if term.shape == "left_shoulder" else p
        return TermOut(term.name, "Ramp", ramp, term.height, term.shape)
    if term.shape not in _CLASSES:
        raise cannot(term.loc, f"a {term.shape} term can only be an output of a weighted "
                     "defuzzifier in fuzzylite")
    return TermOut(term.name, _CLASSES[term.shape], p, term.height, term.shape)


def rule_set_terms(behaviour: Behaviour, plan: OutputOut, weighted: bool) -> None:
    """Per-rule sets → terms: one per distinct centre (one per rule if weights would merge)."""
    variable = plan.variable
    shape = variable.rule_sets
    taken = {t.name for t in plan.terms}
    by_key: dict[object, str] = {}
    for r, rule in enumerate(behaviour.rules):
        for c, consequent in enumerate(rule.consequents):
            if consequent.variable != variable.name or consequent.term is not None:
                continue
            assert shape is not None
            centre = shape.initial_centre if consequent.centre is None else consequent.centre
            per_rule = weighted and plan.aggregation is not None
            key: object = (centre, r) if per_rule else centre
            if key not in by_key:
                base = f"at_{number(centre)}".replace("-", "m").replace(".", "_").replace("+", "")
                name = _fresh(f"{base}_r{r + 1}" if per_rule else base, taken)
                by_key[key] = name
                plan.terms.append(_set_term(name, shape, centre,
                                            weighted or behaviour.kind != "mamdani"))
            plan.rule_terms[(r, c)] = by_key[key]


def _set_term(name: str, shape: RuleSetShape, centre: float, valued: bool) -> TermOut:
    """The term standing for a per-rule set of ``shape`` at ``centre``."""
    if valued:
        return TermOut(name, "Constant", [centre], shape="constant")
    if shape.shape == "singleton":
        raise cannot(shape.loc, "singleton per-rule sets need a weighted defuzzifier")
    params = rule_set_params(shape.shape, np.array([centre]), shape.half_width)[0]
    return TermOut(name, _CLASSES[shape.shape], [float(v) for v in params], shape=shape.shape)


def _fresh(base: str, taken: set[str]) -> str:
    name, k = base, 1
    while name in taken:
        k += 1
        name = f"{base}_{k}"
    taken.add(name)
    return name


def rule_lines(behaviour: Behaviour, plans: dict[str, OutputOut]) -> list[str]:
    """Every rule as fuzzylite rule text (``if ... then A is x and B is y [with w]``)."""
    dual = _DUALS.get(behaviour.operators.conjunction) == behaviour.operators.disjunction
    lines = []
    for r, rule in enumerate(behaviour.rules):
        premise = _premise(rule.premise, False, dual, rule)
        weight = "" if rule.weight == 1.0 else f" with {number(rule.weight)}"
        for group in _chained(rule, r, plans):
            lines.append(f"if {premise} then {' and '.join(group)}{weight}")
    return lines


def _premise(premise: Premise, negated: bool, dual: bool, rule: Rule, top: bool = True) -> str:
    """Fuzzylite premise text; ``negated`` pushes a ``not`` down to the atoms (De Morgan)."""
    if isinstance(premise, Atom):
        hedges = ("not", *_words(premise.hedges, premise.loc)) if negated else \
            _words(premise.hedges, premise.loc)
        return " ".join((_name(premise.variable, premise.loc), "is", *hedges,
                         _name(premise.term, premise.loc)))
    if isinstance(premise, Not):
        if not isinstance(premise.operand, Atom) and not dual:
            raise cannot(premise.loc, "fuzzylite has no 'not (...)' of a compound premise; it "
                          "can be rewritten only when the conjunction and disjunction are "
                          "De Morgan duals (min/max, product/probabilistic_sum...)")
        return _premise(premise.operand, not negated, dual, rule, top)
    word = "and" if isinstance(premise, And) != negated else "or"
    text = f" {word} ".join(_premise(p, negated, dual, rule, False) for p in premise.operands)
    return text if top else f"({text})"


def _chained(rule: Rule, r: int, plans: dict[str, OutputOut]) -> list[list[str]]:
    """Conclusions in groups whose hedges fuzzylite's cascade reproduces: within a group each
    conclusion's hedges end with the previous one's, and it writes only the difference."""
    groups: list[list[str]] = []
    carried: tuple[str, ...] | None = None
    for c, consequent in enumerate(rule.consequents):
        hedges = _words(consequent.hedges, consequent.loc)
        if carried is None or hedges[len(hedges) - len(carried):] != carried:
            groups.append([])
            carried = ()
        own = hedges[:len(hedges) - len(carried)]
        carried = hedges
        term = consequent.term or plans[consequent.variable].rule_terms[(r, c)]
        groups[-1].append(" ".join((_name(consequent.variable, consequent.loc), "is", *own,
                                    _name(term, consequent.loc))))
    return groups


def _words(hedges: tuple[str, ...], where: Location) -> tuple[str, ...]:
    """``hedges``, which must be fuzzylite's: it has no power hedge ``^h``."""
    powers = [h for h in hedges if hedge_power(h) is not None]
    if powers:
        raise cannot(where, f"the power hedge '{powers[0]}': fuzzylite has no power hedge")
    return hedges


def _name(name: str, where: Location) -> str:
    if name in FUZZYLITE_WORDS:
        raise cannot(where, f"'{name}' cannot be a name in fuzzylite: its rule parser reads it "
                      "as a keyword, hedge or function")
    return name


def number(value: float) -> str:
    """A number fuzzylite reads back exactly (``repr``; ``nan``, ``inf``, ``-inf``)."""
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    value = float(value)
    return str(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)


def cannot(where: Location, message: str) -> ConfigError:
    """The error for what the target format cannot express, at its YAML location."""
    return ConfigError([Diagnostic(where, CANNOT, f"cannot export: {message}")])

