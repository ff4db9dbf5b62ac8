"""The semantic pass over a built ruleset: every problem of meaning, all reported at once.

Numbers (universes, shape parameters, heights, policies), what each defuzzifier can do with
each output's sets, duplicated and contradictory rules, incomplete hand-written grids, unused
variables, and coverage: term supports outside their universe, parts of an input universe no
term covers, rules that can never fire and input combinations where no rule can fire
(computed exactly from the shapes' supports by :mod:`fuzzyengine.coverage`).  Long lists are
cut at :data:`MAX_LISTED` items per behaviour, followed by an "and N more" diagnostic.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from .build import cell_key
from .compiler import MAX_TABLE_ENTRIES
from .coverage import (
    Clause,
    Literals,
    NoFireSearch,
    Partition,
    Region,
    support_and_core,
)
from .defuzzifiers import DEFUZZIFIERS, MAX_POINTS, check_method, grid_points, grid_size
from .errors import Diagnostic, Location
from .model import (
    Atom,
    Behaviour,
    Consequent,
    Not,
    Or,
    OutputVariable,
    Premise,
    Rule,
    Ruleset,
    Variable,
)
from .shapes import (
    MAX_MAGNITUDE,
    SHAPES,
    check_params,
    check_rule_sets,
    membership,
    too_large,
)

MAX_LISTED = 10
"""At most this many diagnostics of one kind per behaviour, then one "and N more"."""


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
    diagnostics += _unused(behaviour)
    diagnostics += _duplicates(behaviour)
    diagnostics += _incomplete_grids(behaviour)
    if sound:
        diagnostics += _coverage(behaviour)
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


def _atoms(premise: Premise) -> Iterator[Atom]:
    if isinstance(premise, Atom):
        yield premise
    elif isinstance(premise, Not):
        yield from _atoms(premise.operand)
    else:
        for operand in premise.operands:
            yield from _atoms(operand)


def _unused(behaviour: Behaviour) -> list[Diagnostic]:
    """Inputs nothing reads (no premise; for an input without terms, no linear term either),
    outputs no rule gives (warnings; an error for an output whose no_rule_fired is ``error``:
    every evaluation would raise)."""
    read = {a.variable for rule in behaviour.rules for a in _atoms(rule.premise)}
    linear = {name for o in behaviour.outputs for t in o.terms for name, c in t.coefficients
              if c != 0.0}
    given = {c.variable for rule in behaviour.rules for c in rule.consequents}
    where = f"behaviour '{behaviour.name}'"
    return [Diagnostic(v.loc, "W201", f"input '{v.name}' of {where} is used by no rule",
                       "warning") for v in behaviour.inputs if v.name not in read and v.terms
            ] + [Diagnostic(v.loc, "W201", f"input '{v.name}' of {where} has no terms and no "
                            "linear term reads it (all its coefficients are 0 or absent): "
                            "nothing uses it", "warning")
                 for v in behaviour.inputs if not v.terms and v.name not in linear] + [
        Diagnostic(v.loc, "W202", f"no rule of {where} gives output '{v.name}': it always "
                   "takes its no_rule_fired value", "warning")
        if v.no_rule_fired.action == "default" else
        Diagnostic(v.loc, "E420", f"no rule of {where} gives output '{v.name}', whose "
                   "no_rule_fired is error: every evaluation would fail")
        for v in behaviour.outputs if v.name not in given]


def _premise_key(premise: Premise) -> object:
    """A hashable form of ``premise`` in which the order of and/or operands does not matter."""
    if isinstance(premise, Atom):
        return premise.variable, premise.term, premise.hedges
    if isinstance(premise, Not):
        return "not", _premise_key(premise.operand)
    return type(premise).__name__, frozenset(_premise_key(p) for p in premise.operands)


def _said(consequent: Consequent) -> str:
    if consequent.learned:
        return "'?'"
    if consequent.centre is not None:
        return f"{consequent.centre:g}"
    return "'" + " ".join((*consequent.hedges, consequent.term or "")) + "'"


def _duplicates(behaviour: Behaviour) -> list[Diagnostic]:
    """Rules with the premise of an earlier rule: contradictory (error) if they give a common
    output differently, else duplicates (warning)."""
    first: dict[object, Rule] = {}
    contradictions, duplicates = [], []
    for rule in behaviour.rules:
        earlier = first.setdefault(_premise_key(rule.premise), rule)
        if earlier is rule:
            continue
        there = {c.variable: c for c in earlier.consequents}
        common = [(there[c.variable], c) for c in rule.consequents if c.variable in there]
        at = (f"line {earlier.loc.line}" if earlier.loc.file == rule.loc.file
              else str(earlier.loc))
        clash = next(((a, b) for a, b in common if a != b), None)
        if clash:
            contradictions.append(Diagnostic(
                rule.loc, "E421", f"this rule contradicts the rule at {at}: same premise, but "
                f"'{clash[1].variable}' is {_said(clash[0])} there and {_said(clash[1])} here"))
        elif common:
            duplicates.append(Diagnostic(rule.loc, "W422", f"this rule repeats the rule at {at}",
                                         "warning"))
    where = f"in behaviour '{behaviour.name}'"
    return (_capped(contradictions, f"contradictory rules {where}")
            + _capped(duplicates, f"repeated rules {where}"))


def _capped(diagnostics: list[Diagnostic], what: str) -> list[Diagnostic]:
    """The first MAX_LISTED diagnostics, then one (placed at the first left out) saying how
    many more there are."""
    if len(diagnostics) <= MAX_LISTED:
        return diagnostics
    more = len(diagnostics) - MAX_LISTED
    summary = replace(diagnostics[MAX_LISTED], context=None,
                      message=f"... and {more} more {what}")
    return [*diagnostics[:MAX_LISTED], summary]


def _incomplete_grids(behaviour: Behaviour) -> list[Diagnostic]:
    """Hand-written conjunctive rules over the same inputs that miss some of the terms'
    combinations (warning, up to 5 listed).  Rules expanded from a ``grid`` are complete."""
    groups: dict[frozenset[str], list[tuple[Rule, dict[str, str]]]] = {}
    gridded: dict[Location, frozenset[str]] = {}  # the inputs of each grid statement
    for rule in behaviour.rules:
        if rule.tag == "grid":  # every rule of one grid sits at the grid statement
            if rule.loc not in gridded:
                gridded[rule.loc] = frozenset(a.variable for a in _atoms(rule.premise))
            continue
        key = cell_key(rule.premise)
        if key is not None and len(key) >= 2:
            groups.setdefault(frozenset(v for v, _ in key), []).append((rule, dict(key)))
    problems = []
    for names, members in groups.items():
        if names in gridded.values():
            continue
        order = [v for v in behaviour.inputs if v.name in names]
        present = {tuple(cell[v.name] for v in order) for _, cell in members}
        total = math.prod(len(v.terms) for v in order)
        if not 2 <= len(present) < total:
            continue
        combinations = itertools.product(*([t.name for t in v.terms] for v in order))
        missing = list(itertools.islice((c for c in combinations if c not in present), 5))
        listed = "; ".join(" and ".join(f"{v.name} is {t}"
                                        for v, t in zip(order, combination, strict=True))
                           for combination in missing)
        more = total - len(present) - len(missing)
        problems.append(Diagnostic(
            members[0][0].loc, "W423", f"the rules over {', '.join(v.name for v in order)} "
            f"cover {len(present)} of their {total} term combinations; missing: {listed}"
            + (f" and {more} more" if more else ""), "warning"))
    return problems


def _coverage(behaviour: Behaviour) -> list[Diagnostic]:
    """Terms outside their universe, input gaps, dead rules and no-fire regions."""
    literals = Literals(behaviour.inputs)
    problems = []
    for variable in (*behaviour.inputs, *behaviour.outputs):
        partition = literals.partitions.get(variable.name) or Partition.of(variable)
        covered = 0
        for term in variable.terms:
            if SHAPES[term.shape].value:
                continue
            bits = partition.mask(support_and_core(term)[0])
            covered |= bits
            if not bits:
                low, high = variable.universe
                problems.append(Diagnostic(term.loc, "E303", f"term '{term.name}' of "
                                           f"'{variable.name}' is outside its universe "
                                           f"[{low:g}, {high:g}]: it is 0 everywhere on it"))
        if variable.name in literals.partitions and covered:
            problems += [Diagnostic(variable.loc, "W304", f"no term of '{variable.name}' covers "
                                    + _span(partition, first, last, "the point "), "warning")
                         for first, last in partition.runs(partition.full & ~covered)]
    threshold = behaviour.operators.activation_threshold
    clauses = [literals.clauses(r.premise) if r.weight > 0 and r.weight >= threshold else []
               for r in behaviour.rules]
    problems += [Diagnostic(rule.loc, "W424", "this rule can never fire: no input values make "
                            "its premise greater than 0", "warning")
                 for rule, live in zip(behaviour.rules, clauses, strict=True)
                 if not live and rule.weight > 0 and rule.weight >= threshold]
    return problems + _no_fire(behaviour, literals, clauses)


def _no_fire(behaviour: Behaviour, literals: Literals,
             clauses: list[list[Clause]]) -> list[Diagnostic]:
    """Input regions where no rule for an output can fire (error), per group of outputs
    given by the same rules."""
    groups: dict[tuple[int, ...], list[str]] = {}
    for output in behaviour.outputs:
        rules = tuple(i for i, r in enumerate(behaviour.rules)
                      if any(c.variable == output.name for c in r.consequents))
        if rules:
            groups.setdefault(rules, []).append(output.name)
    names = [v.name for v in behaviour.inputs]
    partitions = [literals.partitions[n] for n in names]
    problems = []
    for rules, outputs in groups.items():
        search = NoFireSearch(partitions, names, [c for i in rules for c in clauses[i]])
        regions = search.run()
        subject = (f"no rule of behaviour '{behaviour.name}'" if len(groups) == 1 else
                   f"no rule for {' or '.join(repr(o) for o in outputs)} of behaviour "
                   f"'{behaviour.name}'")
        # Declared defaults make such regions legitimate (fuzzylite engines rely on them):
        # still worth a warning, but not an error.
        defaulted = all(behaviour.output(o).no_rule_fired.action == "default"  # type: ignore[union-attr]
                        for o in outputs)
        code, severity, note = (("W420", "warning", "; the declared no_rule_fired default applies")
                                if defaulted else ("E420", "error", ""))
        found = [Diagnostic(behaviour.loc, code, f"{subject} can fire "
                            + _region_text(region, names, partitions) + note, severity)
                 for region in regions]
        problems += _capped(found, f"input regions where {subject} can fire")
        if not search.complete:
            problems.append(Diagnostic(behaviour.loc, "W425", f"the search for input regions "
                                       f"where {subject} can fire stopped early; there may be "
                                       "more than listed", "warning"))
    return problems


def _region_text(region: Region, names: list[str], partitions: list[Partition]) -> str:
    if not region:
        return "for any input"
    return "when " + " and ".join(
        names[level] + _span(partitions[level], first, last, " = ", " in ")
        for level, first, last in region)


def _span(partition: Partition, first: int, last: int, point: str, interval: str = "") -> str:
    """Pieces ``first..last`` as ``[a, b)``-style text after ``interval``, or a single point
    after ``point``."""
    return (point if first == last and first % 2 == 0 else interval) + partition.describe(
        first, last)

