"""The rule DSL's transformer: a statement's parse tree → frozen model nodes with locations.

A separate pass after parsing (a transformer given to lark itself would lose ``meta``
positions): each node is located at its first token.  Numbers and weights are checked here,
where their tokens are: a malformed or infinite number is E402, a weight outside [0, 1] or a
power hedge's exponent <= 0 too.
"""

from __future__ import annotations

import math
import re

from lark import Token, Transformer, v_args
from lark.tree import Meta

from ..errors import Location
from .statements import (
    And,
    Atom,
    Consequent,
    Grid,
    GridAxis,
    Not,
    Or,
    Premise,
    Rule,
    Statement,
    power_hedge,
)
from .syntax_errors import RuleSource

__all__ = ["ToModel"]

_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")


@v_args(inline=True)
class ToModel(Transformer[Token, list[Statement]]):
    """Parse tree → frozen model nodes, each at the location of its first token."""

    def __init__(self, source: RuleSource, tag: str) -> None:
        super().__init__()
        self.source = source
        self.tag = tag

    def _at(self, where: Token | Meta) -> Location:
        return self.source.locate(where.line or 1, where.column or 1)

    def start(self, *statements: Statement) -> list[Statement]:
        return list(statements)

    def rule(self, keyword: Token, premise: Premise, consequents: tuple[Consequent, ...],
             weight: float = 1.0) -> Rule:
        return Rule(premise, consequents, weight, self.tag, loc=self._at(keyword))

    def grid(self, keyword: Token, axes: tuple[GridAxis, ...],
             consequents: tuple[Consequent, ...], weight: float = 1.0) -> Grid:
        return Grid(axes, consequents, weight, loc=self._at(keyword))

    def axis(self, variable: Token, *terms: Token) -> GridAxis:
        return GridAxis(str(variable), tuple(map(str, terms)), loc=self._at(variable))

    def weight(self, number: Token) -> float:
        value = self._number(number)
        if not (0.0 <= value <= 1.0 or math.isnan(value)):  # NaN: reported as a bad number
            self._invalid(number, f"a rule weight must be between 0 and 1; found {number}")
        return value

    def term_consequent(self, variable: Token, *words: Token) -> Consequent:
        return Consequent(str(variable), term=str(words[-1]),
                          hedges=tuple(map(str, words[:-1])), loc=self._at(variable))

    def centre_consequent(self, variable: Token, number: Token) -> Consequent:
        return Consequent(str(variable), centre=self._number(number), loc=self._at(variable))

    def learned_consequent(self, variable: Token) -> Consequent:
        return Consequent(str(variable), learned=True, loc=self._at(variable))

    def atom(self, variable: Token, *words: Token) -> Atom:
        return Atom(str(variable), str(words[-1]), tuple(map(str, words[:-1])),
                    loc=self._at(variable))

    def power(self, number: Token) -> str:
        exponent = self._number(number)
        if exponent <= 0.0:
            self._invalid(number, f"a power hedge's exponent must be > 0; found {number}")
        return power_hedge(exponent)

    def negation(self, keyword: Token, operand: Premise) -> Not:
        return Not(operand, loc=self._at(keyword))

    @v_args(meta=True)
    def and_expr(self, meta: Meta, operands: list[Premise]) -> And:
        return And(tuple(operands), loc=self._at(meta))

    @v_args(meta=True)
    def or_expr(self, meta: Meta, operands: list[Premise]) -> Or:
        return Or(tuple(operands), loc=self._at(meta))

    @v_args(inline=False)
    def axes(self, items: list[GridAxis]) -> tuple[GridAxis, ...]:
        return tuple(items)

    @v_args(inline=False)
    def consequents(self, items: list[Consequent]) -> tuple[Consequent, ...]:
        return tuple(items)

    def _number(self, number: Token) -> float:
        """The value of a NUMBER token.

        A malformed or infinite number is reported (E402) and read as NaN: the statement is
        discarded with the error anyway.
        """
        if not _NUMBER.match(number):
            self._invalid(number, f"'{number}' is not a valid number")
            return math.nan
        value = float(number)
        if not math.isfinite(value):
            self._invalid(number, f"'{number}' is too large: numbers must be finite")
            return math.nan
        return value

    def _invalid(self, number: Token, message: str) -> None:
        self.source.report(number.line or 1, number.column or 1, "E402", message)
