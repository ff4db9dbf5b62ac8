"""Semantic checks of a rule base as a whole: repeated and contradictory rules, hand-written
grids that miss combinations, and variables nothing uses.

Part of the semantic pass (:func:`fuzzyengine.semantics.checks.check_ruleset`).  Long lists are cut at
:data:`MAX_LISTED` items per behaviour, followed by an "and N more" diagnostic (:func:`capped`,
also used by :mod:`fuzzyengine.semantics.coverage`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from ..dsl.statements import Atom, Consequent, Not, Premise, Rule
from ..errors import Diagnostic, Location
from ..model.build import CellKey, cell_key
from ..model.declarations import Behaviour, Variable

__all__ = ["MAX_LISTED", "atoms", "capped", "duplicates", "incomplete_grids", "unused"]

MAX_LISTED = 10
"""At most this many diagnostics of one kind per behaviour, then one "and N more"."""
MAX_COMBINATIONS = 100_000
"""Groups of hand-written rules over more term combinations than this are not enumerated."""


def atoms(premise: Premise) -> Iterator[Atom]:
    """Every atom of ``premise``, left to right."""
    if isinstance(premise, Atom):
        yield premise
    elif isinstance(premise, Not):
        yield from atoms(premise.operand)
    else:
        for operand in premise.operands:
            yield from atoms(operand)


def unused(behaviour: Behaviour) -> list[Diagnostic]:
    """Inputs nothing reads (no premise; for an input without terms, no linear term either),
    outputs no rule gives (warnings; an error for an output whose no_rule_fired is ``error``:
    every evaluation would raise)."""
    read = {a.variable for rule in behaviour.rules for a in atoms(rule.premise)}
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


def duplicates(behaviour: Behaviour) -> list[Diagnostic]:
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
    return (capped(contradictions, f"contradictory rules {where}")
            + capped(duplicates, f"repeated rules {where}"))


def capped(diagnostics: list[Diagnostic], what: str) -> list[Diagnostic]:
    """The first MAX_LISTED diagnostics, then one (placed at the first left out) saying how
    many more there are."""
    if len(diagnostics) <= MAX_LISTED:
        return diagnostics
    more = len(diagnostics) - MAX_LISTED
    summary = replace(diagnostics[MAX_LISTED], context=None,
                      message=f"... and {more} more {what}")
    return [*diagnostics[:MAX_LISTED], summary]


def incomplete_grids(behaviour: Behaviour) -> list[Diagnostic]:
    """Hand-written conjunctive rules over the same inputs that miss some of the terms'
    combinations (warning, up to 5 listed).  Rules expanded from a ``grid`` are complete; a
    combination is also covered by a rule over fewer of the inputs that it agrees with
    (``if psi is left`` covers ``psi is left`` with every term of ``z``)."""
    groups: dict[frozenset[str], list[tuple[Rule, dict[str, str]]]] = {}
    cells: dict[frozenset[str], set[CellKey]] = {}  # single-cell premises, by their inputs
    gridded: dict[Location, frozenset[str]] = {}  # the inputs of each grid statement
    for rule in behaviour.rules:
        key = cell_key(rule.premise)
        if key is not None:
            cells.setdefault(frozenset(v for v, _ in key), set()).add(key)
        if rule.tag == "grid":  # every rule of one grid sits at the grid statement
            if rule.loc not in gridded:
                gridded[rule.loc] = frozenset(a.variable for a in atoms(rule.premise))
            continue
        if key is not None and len(key) >= 2:
            groups.setdefault(frozenset(v for v, _ in key), []).append((rule, dict(key)))
    problems = []
    for names, members in groups.items():
        if names in gridded.values():
            continue
        order = [v for v in behaviour.inputs if v.name in names]
        total = math.prod(len(v.terms) for v in order)
        if total > MAX_COMBINATIONS or len({tuple(cell[v.name] for v in order)
                                            for _, cell in members}) < 2:
            continue
        uncovered = _uncovered(order, cells)
        if not uncovered:
            continue
        missing = uncovered[:5]
        listed = "; ".join(" and ".join(f"{v.name} is {t}"
                                        for v, t in zip(order, combination, strict=True))
                           for combination in missing)
        more = len(uncovered) - len(missing)
        problems.append(Diagnostic(
            members[0][0].loc, "W423", f"the rules over {', '.join(v.name for v in order)} "
            f"cover {total - len(uncovered)} of their {total} term combinations; missing: "
            f"{listed}" + (f" and {more} more" if more else ""), "warning"))
    return problems


def _uncovered(order: list[Variable], cells: dict[frozenset[str], set[CellKey]]
               ) -> list[tuple[str, ...]]:
    """The term combinations of ``order`` (in product order) that no single-cell premise over
    some of these inputs agrees with.  Marked on an array of every combination, one pass per
    set of inputs the premises name: linear in the combinations and the premises, where
    testing every premise against every combination cost their product."""
    axes = {v.name: axis for axis, v in enumerate(order)}
    index = [{t.name: i for i, t in enumerate(v.terms)} for v in order]
    covered = np.zeros([len(v.terms) for v in order], dtype=bool)
    for names, premises in cells.items():
        if not names <= axes.keys():
            continue
        kept = sorted(axes[n] for n in names)
        marked = np.zeros([covered.shape[a] for a in kept], dtype=bool)
        for premise in premises:
            terms = dict(premise)
            spot = tuple(index[a].get(terms[order[a].name], -1) for a in kept)
            if -1 not in spot:
                marked[spot] = True
        covered |= marked.reshape([covered.shape[a] if a in kept else 1
                                   for a in range(len(order))])
    return [tuple(order[a].terms[i].name for a, i in enumerate(combination))
            for combination in np.argwhere(~covered).tolist()]
