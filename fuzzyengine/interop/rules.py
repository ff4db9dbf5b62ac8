"""Rules of an imported engine: parsed by our DSL parser, placed in the source file, checked.

fuzzylite's rule language (``if A is very x and B is y then Z is w and W is v with 0.5``) is a
subset of our DSL apart from the hedge ``any``, so one parser serves both and
its diagnostics point into the FLL/FCL file.  The checks here are the ones fuzzylite makes when
it loads a rule: names exist, ``and``/``or`` have a norm, consequents name terms.
"""

from __future__ import annotations

import dataclasses
import re
from itertools import pairwise

from ..dsl.parser import parse_rules
from ..dsl.statements import And, Atom, Consequent, Not, Premise, Rule
from ..errors import ConfigError, Location, suggest
from .records import INVALID, REFERENCE, UNSUPPORTED, BlockDef, EngineDef, RuleDef, VariableDef

_HEDGE_WORDS = ("not", "very", "somewhat", "extremely", "any", "seldom")


def check_rule(engine: EngineDef, rule: RuleDef, block: BlockDef) -> Rule | None:
    """The model rule ``rule`` says, or None after reporting every problem with it."""
    before = len(engine.diagnostics)
    _unsupported_hedges(engine, rule)
    if len(engine.diagnostics) > before:
        return None
    parsed = _parse(engine, rule)
    if parsed is None:
        return None
    _check_premise(engine, parsed.premise, block, rule)
    for consequent in parsed.consequents:
        output = _variable(engine.outputs, consequent.variable)
        where = consequent.loc
        if output is None:
            noun = "outputs" if _variable(engine.inputs, consequent.variable) is None else \
                "outputs (an input cannot be concluded)"
            engine.report(where, REFERENCE, f"unknown output variable '{consequent.variable}'"
                          + suggest(consequent.variable, [v.name for v in engine.outputs], noun))
        elif consequent.term is None:
            engine.report(where, INVALID, f"a consequent must name a term of '{output.name}'")
        else:
            _check_term(engine, output, consequent.term, where)
    return parsed if len(engine.diagnostics) == before else None


def _unsupported_hedges(engine: EngineDef, rule: RuleDef) -> None:
    """Report fuzzylite's hedge ``any`` (``x is any``: 1 whatever x), which our DSL lacks."""
    words = list(re.finditer(r"[^\s()]+", rule.text))
    for previous, word in pairwise(words):
        if word.group() == "any" and previous.group() in ("is", *_HEDGE_WORDS):
            where = Location(rule.loc.file, rule.loc.line, rule.loc.column + word.start())
            engine.report(where, UNSUPPORTED,
                          f"fuzzylite hedge '{word.group()}' is not supported yet")


def _parse(engine: EngineDef, rule: RuleDef) -> Rule | None:
    """Parse the one rule of ``rule.text``; DSL diagnostics get the file's line as context."""
    start = rule.loc

    def locate(line: int, column: int) -> Location:
        if rule.synthesized:
            return start
        return Location(start.file, start.line + line - 1, start.column + column - 1)

    try:
        statements = parse_rules(rule.text, locate)
    except ConfigError as err:
        for diagnostic in err.diagnostics:
            line = diagnostic.location.line
            context = engine.lines[line - 1] if 0 < line <= len(engine.lines) else None
            engine.diagnostics.append(dataclasses.replace(diagnostic, context=context))
        return None
    if len(statements) != 1 or not isinstance(statements[0], Rule):
        engine.report(start, INVALID, "expected one rule 'if ... then ...'")
        return None
    return _cascaded(statements[0]) if engine.cascade else statements[0]


def _cascaded(rule: Rule) -> Rule:
    """The rule with each consequent's hedges followed by those of the consequents before it.

    fuzzylite hedges a conclusion by modifying the rule's degree in place
    (``Consequent::modify``), so the conclusions after it see the hedged degree:
    ``then A is very x and B is y`` gives B the degree very(d).  We write that out.
    """
    consequents: list[Consequent] = []
    carried: tuple[str, ...] = ()
    for consequent in rule.consequents:
        carried = (*consequent.hedges, *carried)
        consequents.append(dataclasses.replace(consequent, hedges=carried))
    return dataclasses.replace(rule, consequents=tuple(consequents))


def _check_premise(engine: EngineDef, premise: Premise, block: BlockDef, rule: RuleDef) -> None:
    """Every atom names an input and its term; ``and``/``or`` have the block's norm."""
    if isinstance(premise, Atom):
        variable = _variable(engine.inputs, premise.variable)
        if variable is not None:
            _check_term(engine, variable, premise.term, premise.loc)
        elif _variable(engine.outputs, premise.variable) is not None:
            engine.report(premise.loc, UNSUPPORTED, f"rules that read the output variable "
                          f"'{premise.variable}' (chained engines) are not supported yet")
        else:
            engine.report(premise.loc, REFERENCE, f"unknown input variable '{premise.variable}'"
                          + suggest(premise.variable, [v.name for v in engine.inputs], "inputs"))
        return
    if isinstance(premise, Not):
        _check_premise(engine, premise.operand, block, rule)
        return
    word, norm = ("and", "conjunction") if isinstance(premise, And) else ("or", "disjunction")
    if getattr(block, norm) is None:
        engine.report(rule.loc, INVALID,
                      f"the rule uses '{word}' but the rule block's {norm} is none")
    for operand in premise.operands:
        _check_premise(engine, operand, block, rule)


def _check_term(engine: EngineDef, variable: VariableDef, term: str, where: Location) -> None:
    names = [t.name for t in variable.terms]
    if term not in names:
        engine.report(where, REFERENCE, f"'{variable.name}' has no term '{term}'"
                      + suggest(term, names, f"terms of '{variable.name}'"))


def _variable(variables: list[VariableDef], name: str) -> VariableDef | None:
    return next((v for v in variables if v.name == name), None)

