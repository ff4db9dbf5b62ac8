"""Semantic checks of coverage, computed exactly from the shapes' supports by
:mod:`fuzzyengine.semantics.partitions`: term supports outside their universe, parts of an input universe
no term covers, rules that can never fire, and input regions where no rule can fire.

Part of the semantic pass (:func:`fuzzyengine.semantics.checks.check_ruleset`), run only on a
behaviour whose universes and shapes are valid.
"""

from __future__ import annotations

from ..errors import Diagnostic
from ..fuzzy.shapes import SHAPES
from ..model.declarations import Behaviour
from .partitions import Clause, Literals, NoFireSearch, Partition, Region, support_and_core
from .rules import capped

__all__ = ["coverage_problems"]


def coverage_problems(behaviour: Behaviour) -> list[Diagnostic]:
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
        problems += capped(found, f"input regions where {subject} can fire")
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
