"""The semantic pass over a built ruleset: every problem of meaning, all reported at once.

Numbers (universes, shape parameters, heights, policies), what each defuzzifier can do with
each output's sets, duplicated and contradictory rules, incomplete hand-written grids, unused
variables, and coverage: term supports outside their universe, parts of an input universe no
term covers, rules that can never fire and input combinations where no rule can fire
(computed exactly from the shapes' supports by :mod:`fuzzyengine.semantics.partitions`).  This module checks
the numbers and the defuzzifiers; :mod:`~fuzzyengine.semantics.rules` the rule base as a whole
and :mod:`~fuzzyengine.semantics.coverage` coverage.  Long lists are cut at
:data:`~fuzzyengine.semantics.rules.MAX_LISTED` items per behaviour, then "and N more".
"""

from __future__ import annotations

import math

import numpy as np

from ..dsl.statements import Atom, Consequent, Not, Or, Premise
from ..errors import Diagnostic
from ..fuzzy.defuzzifiers import DEFUZZIFIERS, check_method, grid_points, grid_size
from ..fuzzy.shapes import SHAPES, check_params, check_rule_sets, membership, too_large
from ..limits import MAX_MAGNITUDE, MAX_POINTS, MAX_TABLE_ENTRIES
from ..model.declarations import Behaviour, OutputVariable, Ruleset, Variable
from .coverage import coverage_problems
from .partitions import Partition, support_and_core
from .rules import duplicates, incomplete_grids, unused

__all__ = ["check_ruleset"]


def check_ruleset(ruleset: Ruleset) -> list[Diagnostic]:
    """Every semantic problem of ``ruleset`` (errors and warnings), behaviour by behaviour."""
    return [d for behaviour in ruleset.behaviours for d in _check_behaviour(behaviour)]


def _check_behaviour(behaviour: Behaviour) -> list[Diagnostic]:
    diagnostics = [d for v in (*behaviour.inputs, *behaviour.outputs) for d in _check_variable(v)]
    sound = not diagnostics  # coverage and sampling need valid universes and shapes
    for output in behaviour.outputs:
        diagnostics += _check_output(behaviour, output)
        diagnostics += _check_sampling(output) if sound else []
    diagnostics += _check_rules(behaviour) + _check_tables(behaviour)
    diagnostics += unused(behaviour)
    diagnostics += duplicates(behaviour)
    diagnostics += incomplete_grids(behaviour)
    if sound:
        diagnostics += coverage_problems(behaviour)
    return diagnostics


def _check_variable(variable: Variable) -> list[Diagnostic]:
    """Universe low < high (finite) and every term's parameters, height and coefficients."""
    low, high = variable.universe
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        return [Diagnostic(variable.loc, "E301", f"the universe of '{variable.name}' must be "
                           f"[low, high] with finite low < high; found [{low:g}, {high:g}]")]
    if too_large([low, high]):
        return [Diagnostic(variable.loc, "E301", f"the universe of '{variable.name}' must lie "
                           f"within +-{MAX_MAGNITUDE:g}; found [{low:g}, {high:g}]")]
    problems = []
    for term in variable.terms:
        problem = check_params(term.shape, term.params)
        where = f"term '{term.name}' of '{variable.name}'"
        if problem:
            problems.append(Diagnostic(term.loc, "E302", f"{where}: {problem}"))
        elif not 0.0 < term.height <= 1.0:
            problems.append(Diagnostic(term.loc, "E308", f"the height of {where} must be in "
                                       f"(0, 1]; found {term.height:g}"))
        elif not all(math.isfinite(c) for _, c in term.coefficients) \
                or too_large([c for _, c in term.coefficients]):
            problems.append(Diagnostic(term.loc, "E308", f"the coefficients of {where} must "
                                       f"be finite numbers within +-{MAX_MAGNITUDE:g}"))
    return problems


def _check_output(behaviour: Behaviour, output: OutputVariable) -> list[Diagnostic]:
    """Per-rule sets, the no-fire value, term kinds and the defuzzifier for this output."""
    problems = []
    sets = output.rule_sets
    if sets is not None:
        problem = check_rule_sets(sets.shape, sets.half_width)
        low, high = output.universe
        if problem:
            problems.append(Diagnostic(sets.loc, "E302", f"output '{output.name}': {problem}"))
        elif not low <= sets.initial_centre <= high:
            problems.append(Diagnostic(sets.loc, "E307", _outside(
                "initial_centre", sets.initial_centre, output)))
    value = output.no_rule_fired.value
    if value is not None and math.isinf(value):
        problems.append(Diagnostic(output.no_rule_fired.loc, "E308", f"the no_rule_fired value "
                                   f"of '{output.name}' must be a finite number or .nan; found "
                                   f"{value:g}"))
    takagi_sugeno = behaviour.kind == "takagi_sugeno"
    for term in output.terms:
        value_term = SHAPES[term.shape].value
        if takagi_sugeno and not (value_term or term.shape == "singleton"):
            problems.append(Diagnostic(term.loc, "E306", f"term '{term.name}' of '{output.name}' "
                                       f"is a {term.shape}; a takagi_sugeno output's terms must "
                                       "be constant, linear or singleton"))
        elif value_term and not takagi_sugeno:
            problems.append(Diagnostic(term.loc, "E306", f"term '{term.name}' of '{output.name}' "
                                       f"is a Takagi-Sugeno {term.shape} consequent, but behaviour "
                                       f"'{behaviour.name}' is {behaviour.kind}"))
    return problems + _check_defuzzifier(behaviour, output)


def _check_sampling(output: OutputVariable) -> list[Diagnostic]:
    """Whether the defuzzifier can see every set of the output (E311): a set between two grid
    points is 0 wherever a grid method samples it, and a zero-width set has no area for
    ``centroid_exact``; either way its rules would seem never to fire.  Also a grid's size."""
    d = output.defuzzifier
    kind = DEFUZZIFIERS[d.method].kind
    partition = Partition.of(output)  # terms 0 on the whole universe are E303 instead
    seen = [(t, interval) for t in output.terms if t.shape != "singleton"
            and not SHAPES[t.shape].value
            and partition.mask(interval := support_and_core(t)[0]) and interval is not None]
    if kind == "exact":
        return [Diagnostic(t.loc, "E311", f"term '{t.name}' of '{output.name}' has zero width, "
                           "so no area for centroid_exact: widen it or sample it on points")
                for t, interval in seen if interval[0] == interval[1]]
    if kind != "grid":
        return []
    size = grid_size(d.method, d.points, d.resolution)
    if size > MAX_POINTS:
        return [Diagnostic(d.loc, "E310", f"output '{output.name}': {d.method} would sample "
                           f"{size:,} points; at most {MAX_POINTS:,} are allowed")]
    grid = grid_points(d.method, *output.universe, d.points, d.resolution)
    spacing = float(np.diff(grid).max(initial=0.0))
    where = f"on the {size} points {d.method} samples (spacing {spacing:g})"
    problems = [Diagnostic(t.loc, "E311", f"term '{t.name}' of '{output.name}' is 0 {where}: "
                           "widen it or sample more points")
                for t, _ in seen if not membership(t.shape, grid, np.array([t.params]),
                                                   np.array([t.height])).any()]
    sets = output.rule_sets
    if sets is not None and sets.shape in ("triangle", "rectangle") and (
            2 * sets.half_width < spacing or (sets.shape == "triangle"
                                              and 2 * sets.half_width == spacing)):
        problems.append(Diagnostic(sets.loc, "E311", f"output '{output.name}': per-rule "
                                   f"{sets.shape}s of half width {sets.half_width:g} can fall "
                                   f"between the points {where}: widen them or sample more "
                                   "points"))
    return problems


def _check_tables(behaviour: Behaviour) -> list[Diagnostic]:
    """The compiled set tables (every rule's set on every grid point) must stay within
    MAX_TABLE_ENTRIES."""
    points = sum(grid_size(o.defuzzifier.method, o.defuzzifier.points, o.defuzzifier.resolution)
                 for o in behaviour.outputs
                 if DEFUZZIFIERS[o.defuzzifier.method].kind == "grid")
    entries = len(behaviour.rules) * points
    if entries <= MAX_TABLE_ENTRIES:
        return []
    return [Diagnostic(behaviour.loc, "E310", f"behaviour '{behaviour.name}' has "
                       f"{len(behaviour.rules):,} rules and samples {points:,} output points: "
                       f"its compiled sets would hold {entries:,} values, more than "
                       f"{MAX_TABLE_ENTRIES:,}; use fewer rules or points")]


def _check_defuzzifier(behaviour: Behaviour, output: OutputVariable) -> list[Diagnostic]:
    method = output.defuzzifier.method
    fuzzy = [t for t in output.terms if t.shape != "singleton" and not SHAPES[t.shape].value]
    problem: str | None
    if method == "tsukamoto" and behaviour.kind != "mamdani":
        problem = (f"tsukamoto weighs the monotonic sets of a mamdani behaviour; behaviour "
                   f"'{behaviour.name}' is {behaviour.kind}: use weighted_average")
    elif behaviour.kind == "mamdani" and fuzzy and DEFUZZIFIERS[method].kind == "weighted" \
            and method != "tsukamoto":
        listed = ", ".join(f"{t.name} ({t.shape})" for t in fuzzy)
        problem = (f"{method} needs singleton terms or per-rule sets on a mamdani output; "
                   f"found fuzzy sets {listed}: use centroid or another sampling method")
    else:
        shapes = tuple(t.shape for t in output.terms)
        if output.rule_sets is not None:
            shapes += (output.rule_sets.shape,)
        problem = check_method(method, behaviour.operators.implication,
                               behaviour.operators.aggregation, shapes)
    if problem is None:
        return []
    return [Diagnostic(output.defuzzifier.loc, "E305", f"output '{output.name}': {problem}")]


def _check_rules(behaviour: Behaviour) -> list[Diagnostic]:
    """Weights, the activation threshold, hedged consequents and centres in the universe."""
    problems = []
    threshold = behaviour.operators.activation_threshold
    if not 0.0 <= threshold <= 1.0:
        problems.append(Diagnostic(behaviour.operators.loc, "E308", "activation_threshold "
                                   f"must be between 0 and 1; found {threshold:g}"))
    ors = [rule.loc for rule in behaviour.rules if _has_or(rule.premise)]
    where = behaviour.operators.loc
    if behaviour.operators.disjunction == "unbounded_sum" and ors:
        at = f"line {ors[0].line}" if ors[0].file == where.file else str(ors[0])
        problems.append(Diagnostic(where, "E428", "the disjunction unbounded_sum makes 'or' "
                                   f"degrees above 1 (as in the rule at {at}), where not, the "
                                   "conjunction and the implication are undefined: use max, "
                                   "probabilistic_sum or bounded_sum (unbounded_sum may "
                                   "aggregate)"))
    for rule in behaviour.rules:
        if not 0.0 <= rule.weight <= 1.0:
            problems.append(Diagnostic(rule.loc, "E426", "a rule weight must be between 0 and "
                                       f"1; found {rule.weight:g}"))
        elif 0.0 < rule.weight < threshold:  # its degree is at most its weight
            problems.append(Diagnostic(rule.loc, "W424", "this rule can never fire: its weight "
                                       f"{rule.weight:g} is below the activation threshold "
                                       f"{threshold:g}", "warning"))
        for consequent in rule.consequents:
            problem = _consequent_problem(behaviour, consequent)
            if problem:
                problems.append(Diagnostic(consequent.loc, problem[0], problem[1]))
    return problems


def _consequent_problem(behaviour: Behaviour, consequent: Consequent) -> tuple[str, str] | None:
    output = behaviour.output(consequent.variable)
    assert output is not None  # the build resolved every consequent
    # Consequent hedges modify the rule's degree, not the set (fuzzylite's convention), so
    # they suit Takagi-Sugeno outputs and keep output sets piecewise linear.
    if consequent.centre is not None and not (
            output.universe[0] <= consequent.centre <= output.universe[1]):
        return "E307", _outside("the centre", consequent.centre, output)
    return None


def _outside(what: str, value: float, output: Variable) -> str:
    low, high = output.universe
    return f"{what} {value:g} lies outside the universe [{low:g}, {high:g}] of '{output.name}'"


def _has_or(premise: Premise) -> bool:
    if isinstance(premise, Or):
        return True
    if isinstance(premise, Atom):
        return False
    return any(map(_has_or, (premise.operand,) if isinstance(premise, Not) else premise.operands))
