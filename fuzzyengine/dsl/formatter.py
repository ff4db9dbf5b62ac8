"""Rule DSL text from model nodes: the inverse of :func:`fuzzyengine.dsl.parser.parse_rules`.

:func:`format_rule` and :func:`format_statement` write nodes back as DSL text that parses to an
equal node (centres and weights are written with ``repr``, which round-trips floats exactly),
with just the parentheses needed; a node the DSL cannot say (a reserved word as a name, an
infinite centre, a weight outside [0, 1]) is a ValueError.
"""

from __future__ import annotations

import math

from .statements import (
    HEDGES,
    And,
    Atom,
    Consequent,
    GridAxis,
    Not,
    Or,
    Premise,
    Rule,
    Statement,
    hedge_power,
    power_hedge,
)
from .words import is_name

__all__ = ["format_rule", "format_statement"]


def format_statement(statement: Statement) -> str:
    """A statement written as DSL text, on one line (the inverse of :func:`parse_rules`)."""
    if isinstance(statement, Rule):
        return format_rule(statement)
    axes = ", ".join(_format_axis(axis) for axis in statement.axes)
    return _with_weight(f"grid {axes} then {_format_consequents(statement.consequents)}",
                        statement.weight)


def format_rule(rule: Rule) -> str:
    """A rule written as DSL text: ``parse_rules(format_rule(r), tag=r.tag)[0] == r``."""
    text = f"if {_format_premise(rule.premise)} then {_format_consequents(rule.consequents)}"
    return _with_weight(text, rule.weight)


def _with_weight(text: str, weight: float) -> str:
    if not 0.0 <= weight <= 1.0:
        raise ValueError(f"a rule weight must be between 0 and 1; found {weight!r}")
    return text if weight == 1.0 else f"{text} with {_format_number(weight)}"


def _format_premise(premise: Premise) -> str:
    """A premise with just the parentheses needed to parse back to the same tree."""
    if isinstance(premise, Atom):
        return f"{_name(premise.variable)} is {_hedged(premise.hedges, premise.term)}"
    if isinstance(premise, Not):
        return f"not ({_format_premise(premise.operand)})"
    if len(premise.operands) < 2:
        raise ValueError(f"an {type(premise).__name__} needs 2 or more operands; found "
                         f"{len(premise.operands)}")
    # A nested node of the same kind, or an `or` under `and`, keeps its parentheses.
    bracketed = (And, Or) if isinstance(premise, And) else (Or,)
    parts = [f"({_format_premise(p)})" if isinstance(p, bracketed) else _format_premise(p)
             for p in premise.operands]
    return (" and " if isinstance(premise, And) else " or ").join(parts)


def _format_consequents(consequents: tuple[Consequent, ...]) -> str:
    return ", ".join(f"{_name(c.variable)} is {_format_value(c)}" for c in consequents)


def _format_value(consequent: Consequent) -> str:
    if consequent.learned and consequent.term is None and consequent.centre is None:
        return "?"
    if consequent.term is not None and consequent.centre is None and not consequent.learned:
        return _hedged(consequent.hedges, consequent.term)
    if consequent.centre is not None and not (consequent.hedges or consequent.learned):
        return _format_number(consequent.centre)
    raise ValueError(f"consequent {consequent!r} must have exactly one of a term, a centre "
                     "or learned (and hedges only with a term)")


def _format_axis(axis: GridAxis) -> str:
    terms = f" in [{', '.join(map(_name, axis.terms))}]" if axis.terms else ""
    return _name(axis.variable) + terms


def _hedged(hedges: tuple[str, ...], term: str) -> str:
    bad = [h for h in hedges if h not in HEDGES and not _is_power(h)]
    if bad:
        raise ValueError(f"'{bad[0]}' is not a hedge; expected one of {', '.join(HEDGES)} or "
                         "^h (h > 0, finite, as power_hedge writes it)")
    return " ".join((*hedges, _name(term)))


def _is_power(hedge: str) -> bool:
    """Whether ``hedge`` is a power hedge the DSL reads back as itself."""
    try:
        exponent = hedge_power(hedge)
    except ValueError:
        return False
    return exponent is not None and 0.0 < exponent < math.inf and power_hedge(exponent) == hedge


def _format_number(value: float) -> str:
    if not math.isfinite(value):
        raise ValueError(f"the DSL can only write finite numbers; found {value!r}")
    return repr(float(value))


def _name(name: str) -> str:
    """``name`` itself, if the DSL can read it back as a name."""
    if not is_name(name):
        raise ValueError(f"'{name}' cannot be written as a DSL name: names match "
                         "[A-Za-z_][A-Za-z0-9_]* and are not reserved words")
    return name
