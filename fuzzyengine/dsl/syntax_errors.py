"""Located-error reporting for the rule DSL: lark's refusals, in words, with a caret.

:mod:`fuzzyengine.dsl.parser` feeds each statement's tokens to an interactive LALR parser; when the
parser refuses one, :func:`report_unexpected` says what was expected and what was found in the
DSL's own vocabulary (lark's terminal names translated), naming the section of the statement
(premise, grid axes, consequents...) and an unclosed parenthesis, and tells a reserved word
used as a name from a plain syntax error.  :class:`RuleSource` collects every diagnostic, each
with its source line as caret context.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import ClassVar

from lark import Token
from lark.exceptions import UnexpectedToken
from lark.parsers.lalr_interactive_parser import InteractiveParser

from ..errors import Diagnostic, Location
from .words import KEYWORDS, STATEMENT_STARTS

__all__ = ["Cursor", "Locate", "RuleSource", "report_unexpected"]

Locate = Callable[[int, int], Location]

# How an expected terminal is named in a message, in the order phrases are listed.
_WORDS = {"NUMBER": "a number", "QMARK": "'?'", "IS": "'is'", "COMMA": "','", "AND": "'and'",
          "IN": "'in'", "LSQB": "'['", "RSQB": "']'", "THEN": "'then'", "WITH": "'with'"}
_AFTER_CONDITION = {"THEN", "RPAR", "AND", "OR"}


@dataclass
class RuleSource:
    """The text being parsed, its locator, and the diagnostics found so far."""

    text: str
    locate: Locate
    diagnostics: list[Diagnostic] = field(default_factory=list)
    lines: list[str] = field(init=False)

    def __post_init__(self) -> None:
        self.lines = self.text.split("\n")

    def report(self, line: int, column: int, code: str, message: str) -> None:
        """Add a diagnostic at (line, column) of the text, with the line as caret context.

        The context line is indented by the column offset ``locate`` adds (a DSL block inside
        a YAML file), so the caret stays under the column when rendered.
        """
        location = self.locate(line, column)
        context = self.lines[line - 1].rstrip("\r") if 1 <= line <= len(self.lines) else ""
        pad = " " * max(location.column - column, 0)
        self.diagnostics.append(Diagnostic(location, code, message, context=pad + context))


@dataclass
class Cursor:
    """Where a statement's parse is: the last token fed, the section, the open parentheses."""

    previous: Token | None = None
    section: str = "start"
    parens: list[Token] = field(default_factory=list)

    _SECTIONS: ClassVar[dict[str, str]] = {"IF": "premise", "GRID": "axes", "LSQB": "subset", "RSQB": "axes",
                                          "THEN": "consequents", "WITH": "weight"}

    def advance(self, tok: Token) -> None:
        """Record ``tok`` as accepted."""
        self.previous = tok
        self.section = self._SECTIONS.get(tok.type, self.section)
        if tok.type == "LPAR":
            self.parens.append(tok)
        elif tok.type == "RPAR" and self.parens:
            self.parens.pop()


def report_unexpected(source: RuleSource, err: UnexpectedToken, interactive: InteractiveParser,
                       cursor: Cursor, found: Token, nxt: Token | None) -> bool:
    """Report the token the parser refused, in words (lark's terminal names translated).

    Returns whether it was reported as a reserved word used as a name.
    """
    expected = set(err.expected)
    what = f"'{found.value}'" if found.type != "$END" else "end of text"
    reserved = (found.value in KEYWORDS and "NAME" in expected
                and _fits_as_name(interactive, nxt))
    if reserved:
        message = (f"'{found.value}' is a reserved word and cannot be used as "
                   f"{_name_role(expected, cursor)}")
    else:
        message = f"expected {_expectation(expected, cursor, source)}, found {what}"
        if found.type == "RPAR" and not cursor.parens:
            message += " with no matching '('"
        lower = str(found.value).lower()
        if lower != found.value and lower in KEYWORDS:
            message += f": keywords are lower case (write '{lower}')"
    source.report(found.line or 1, found.column or 1, "E401", message)
    return reserved


def _fits_as_name(interactive: InteractiveParser, nxt: Token | None) -> bool:
    """Whether the statement would go on parsing if the refused keyword were a NAME.

    ``interactive`` is the parser that refused it, still in a valid state (lark only reduces
    before it refuses), so it can be tried on.
    """
    try:
        interactive.feed_token(Token("NAME", "_"))
        if nxt is None or nxt.type in STATEMENT_STARTS:
            interactive.feed_eof(Token("NAME", "_"))  # type: ignore[no-untyped-call]
        else:
            interactive.feed_token(nxt)
    except UnexpectedToken:
        return False
    return True


def _name_role(expected: set[str], cursor: Cursor) -> str:
    """What a NAME would be at this point of the statement."""
    if "VERY" in expected or cursor.section == "subset":  # hedges come before a term
        return "a term name"
    if cursor.section == "consequents":
        return "an output variable name"
    return "a variable name"


def _expectation(expected: set[str], cursor: Cursor, source: RuleSource) -> str:
    """``X, Y or Z after 'PREVIOUS'``: what could have come here."""
    if cursor.section == "premise" and expected & _AFTER_CONDITION:  # a condition is complete
        if not cursor.parens:
            return "'then' after the premise"
        opened = source.locate(cursor.parens[-1].line or 1, cursor.parens[-1].column or 1)
        return (f"')' to close the '(' at line {opened.line}, column {opened.column}")
    phrases = [_name_role(expected, cursor)] if "NAME" in expected else []
    phrases += [word for name, word in _WORDS.items() if name in expected]
    if not phrases:
        phrases = ["a new rule ('if' or 'grid')"]
    listed = phrases[0] if len(phrases) == 1 else ", ".join(phrases[:-1]) + " or " + phrases[-1]
    return listed if cursor.previous is None else f"{listed} after '{cursor.previous.value}'"
