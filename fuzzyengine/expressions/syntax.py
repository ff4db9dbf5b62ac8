"""The expression language's syntax: lark's parse tree as typed nodes, and its syntax errors.

:func:`expression_parser` is ``grammars/expressions.lark`` (LALR, built once); :class:`ToNodes`
turns its tree into the frozen nodes of :mod:`fuzzyengine.expressions.evaluation` with (line, column)
positions, the built-in constants read as numbers; :func:`syntax_message` words a lark error
as what was expected after what, and what was found, with a hint for the usual slips.  Used
by :func:`fuzzyengine.expressions.expression.parse_expression`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, cast

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from ..config.resources import lalr_parser
from .evaluation import BINARY, BOOLEAN, NUMBER, Binary, Call, Name, Node, Number, Unary, When

__all__ = ["BUILTIN_CONSTANTS", "ToNodes", "expression_parser", "line_column", "syntax_message"]

BUILTIN_CONSTANTS = {"pi": math.pi, "inf": math.inf}


def expression_parser() -> Lark:
    """The expression grammar's LALR parser (built once, cached by :func:`lalr_parser`)."""
    return lalr_parser("expressions", maybe_placeholders=True)


# --- syntax errors: lark's exceptions in our words -------------------------------------------

_OPERATORS = {"PLUS", "MINUS", "STAR", "SLASH", "CIRCUMFLEX", "COMPARATOR", "AND", "OR", "WHEN"}
_END = "the end of the expression"
_TOKEN_WORDS = {"COMMA": "','", "RPAR": "')'", "ELSE": "'else'", "WHERE": "'where'", "$END": _END}
_COMPARATORS = {op for op, spec in BINARY.items()
                if spec.operand == NUMBER and spec.result == BOOLEAN}


def syntax_message(text: str, exc: UnexpectedInput) -> tuple[int, str]:
    """(offset, message) of a lark syntax error: what was expected after what, and found."""
    accepts: set[str] = set(cast(Any, exc).interactive_parser.accepts())
    if isinstance(exc, UnexpectedCharacters):
        pos = exc.pos_in_stream or 0
        found = f"'{text[pos]}'"
    else:
        assert isinstance(exc, UnexpectedToken)
        at_end = exc.token.type == "$END"
        pos = len(text.rstrip()) if at_end else exc.token.start_pos or 0
        found = _END if at_end else f"'{exc.token}'"
    before = [t for t in expression_parser().lex(text[:pos]) if isinstance(t, Token)]
    after = f" after '{before[-1]}'" if before else ""
    message = f"expected {_expected_words(accepts)}{after}, found {found}"
    return pos, message + _hint(found, before, accepts)


def _expected_words(accepts: set[str]) -> str:
    if accepts & {"NUMBER", "NAME"}:
        words = ["an expression"]
    else:
        words = ["an operator"] if accepts & _OPERATORS else []
        words += [word for token, word in _TOKEN_WORDS.items() if token in accepts]
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


def _hint(found: str, before: list[Token], accepts: set[str]) -> str:
    """A hint for the usual slips: chained comparisons, '=' for '==', '**' for '^'."""
    if found.strip("'") in _COMPARATORS and "COMPARATOR" not in accepts:
        return " (comparisons do not chain: write 'a < b and b < c')"
    if found == "'='":
        return " (equality is written '==')"
    if found == "'*'" and before and before[-1] == "*":
        return " (powers are written 'x^2')"
    return ""


def line_column(text: str, pos: int) -> tuple[int, int]:
    """The 1-based line and column of character ``pos`` of ``text``."""
    line_start = text.rfind("\n", 0, pos) + 1
    return text.count("\n", 0, pos) + 1, pos - line_start + 1


# --- the parse tree as typed nodes -----------------------------------------------------------

def _at(meta: Any) -> tuple[int, int]:
    return (meta.line, meta.column)


def _binary(op: str) -> Callable[[Any, Any, list[Node]], Node]:
    """The transformer method for the binary operator ``op``."""
    def build(self: Any, meta: Any, items: list[Node]) -> Node:
        return Binary(op, items[0], items[1], pos=_at(meta))
    return build


@v_args(meta=True)
class ToNodes(Transformer[Token, Node]):
    """Lark's tree → frozen nodes with (line, column) positions; reports nothing itself."""

    def number(self, meta: Any, items: list[Token]) -> Node:
        return Number(float(items[0]), pos=_at(meta))

    def name(self, meta: Any, items: list[Token]) -> Node:
        text = str(items[0])
        if text in BUILTIN_CONSTANTS:
            return Number(BUILTIN_CONSTANTS[text], pos=_at(meta))
        return Name(text, pos=_at(meta))

    def call(self, meta: Any, items: list[Any]) -> Node:
        function, args, where = items
        return Call(str(function), tuple(args or ()), where, pos=_at(meta))

    def arguments(self, meta: Any, items: list[Node]) -> list[Node]:
        return items

    def where(self, meta: Any, items: list[Node]) -> Node:
        return items[0]

    def when(self, meta: Any, items: list[Any]) -> Node:
        return When(items[0], items[1], items[2], pos=_at(meta))

    def neg(self, meta: Any, items: list[Node]) -> Node:
        return Unary("-", items[0], pos=_at(meta))

    def not_(self, meta: Any, items: list[Node]) -> Node:
        return Unary("not", items[0], pos=_at(meta))

    def compare(self, meta: Any, items: list[Any]) -> Node:
        return Binary(str(items[1]), items[0], items[2], pos=_at(meta))

    add, sub, mul, div, pow_ = (_binary(op) for op in "+-*/^")
    and_, or_ = _binary("and"), _binary("or")
