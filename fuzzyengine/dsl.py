"""The rule DSL: ``if ... then ...`` and ``grid ... then ...`` text → model.Rule / model.Grid.

The grammar is ``grammars/rules.lark`` (LALR, loaded once).  A text is lexed whole, then split
into statements at ``if``/``grid`` (reserved words that only ever start a statement), and each
statement is parsed on its own: one bad statement does not hide the problems of the next, and
the first problem is always reported exactly.  A separate transformer pass builds the frozen
model nodes with their locations.  Lark's errors are translated here, at the boundary, into
:class:`Diagnostic` objects worded for users (E401 syntax, E402 invalid number or weight).

:func:`format_rule` and :func:`format_statement` write nodes back as DSL text that parses to an
equal node (centres and weights are written with ``repr``, which round-trips floats exactly).
"""

from __future__ import annotations

import math
import re
from bisect import bisect_right
from collections.abc import Callable
from dataclasses import dataclass, field

from lark import Lark, Token, Transformer, Tree, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedToken, VisitError
from lark.lexer import LexerThread
from lark.parsers.lalr_interactive_parser import InteractiveParser
from lark.tree import Meta

from .errors import ConfigError, Diagnostic, Location
from .model import (
    HEDGES,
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
)
from .resources import lalr_parser

__all__ = ["KEYWORDS", "MAX_NESTING", "MAX_RULES", "format_rule", "format_statement",
           "parse_rules", "tree_depth"]

Locate = Callable[[int, int], Location]

KEYWORDS = ("if", "then", "and", "or", "not", "is", "with", "grid", "in",
            "very", "somewhat", "extremely")
"""Reserved words: the DSL's keywords and hedges; never a variable or term name."""

MAX_RULES = 100_000
"""The most rules a behaviour may have (each rule of an expanded grid counted); a text with
more statements is refused while it is lexed, a grid with more cells before it is expanded."""
MAX_NESTING = 64
"""The deepest a premise may nest ``not`` and parentheses (an atom is depth 1); also the
deepest an expression (:mod:`fuzzyengine.expressions`) may nest.  Every later stage walks
premises recursively, so deeper ones are refused at the parser."""

_STARTS = {"IF", "GRID"}
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
# How an expected terminal is named in a message, in the order phrases are listed.
_WORDS = {"NUMBER": "a number", "QMARK": "'?'", "IS": "'is'", "COMMA": "','", "AND": "'and'",
          "IN": "'in'", "LSQB": "'['", "RSQB": "']'", "THEN": "'then'", "WITH": "'with'"}
_AFTER_CONDITION = {"THEN", "RPAR", "AND", "OR"}


def _parser() -> Lark:
    """The rule grammar's LALR parser (built once, cached by :func:`lalr_parser`).

    Keywords need the basic lexer: the contextual one would lex a misplaced ``is`` as a NAME.
    """
    return lalr_parser("rules", lexer="basic")


def parse_rules(text: str, locate: Locate | None = None, tag: str = "") -> list[Statement]:
    """Parse a block of DSL text into Rule/Grid statements (model.Statement).

    ``locate(line, column)`` maps 1-based positions inside ``text`` to file Locations (default:
    ``Location("<rules>", line, column)``).  Every Rule gets ``tag``.  Raises ConfigError with
    a Diagnostic per problem found (E401 syntax; E402 invalid number or weight; E403 premise
    nested deeper than MAX_NESTING; E427 more than MAX_RULES statements), each with
    ``context`` = the offending source line, so the caret renders under the column.
    """
    source = _Source(text, locate or (lambda line, column: Location("<rules>", line, column)))
    tokens, bad = _lex(source)
    chunks = _split(tokens)
    starts = [0] + [chunk[0].start_pos or 0 for chunk in chunks[1:]]
    # A statement with a bad character is not parsed: its parse error would repeat the report.
    skipped = {bisect_right(starts, pos) - 1 for pos in bad}
    transformer = _ToModel(source, tag)
    statements: list[Statement] = []
    for k, chunk in enumerate(chunks):
        if k in skipped:
            continue
        tree, swallowed = _parse_statement(chunk, chunks[k + 1][:2] if k + 1 < len(chunks)
                                           else [], source)
        if swallowed:  # the next `if`/`grid` was a misused name, part of this statement
            skipped.add(k + 1)
        if tree is not None and _too_deep(tree, source):
            continue
        try:  # our own errors, not lark's VisitError wrapper
            statements.extend(transformer.transform(tree) if tree is not None else [])
        except VisitError as err:
            raise err.orig_exc from None
    if source.diagnostics:
        raise ConfigError(sorted(source.diagnostics,
                                 key=lambda d: (d.location.line, d.location.column)))
    return statements


@dataclass
class _Source:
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


def _lex(source: _Source) -> tuple[list[Token], list[int]]:
    """All tokens of the text, and the offsets of the characters no token can start with.

    Each such character is reported and skipped (as lark's own ``on_error`` resumes), so every
    one of them is found in one pass.

    Lexing stops, reported (E427), at the statement after the first MAX_RULES: the tokens of
    a huge text are never all held.
    """
    thread = LexerThread.from_text(_parser().parser.lexer, source.text)  # the parser's own
    tokens: list[Token] = []
    bad: list[int] = []
    statements = 0
    while True:
        try:
            for tok in thread.lex(None):  # type: ignore[no-untyped-call]
                statements += tok.type in _STARTS
                if statements > MAX_RULES:
                    source.report(tok.line or 1, tok.column or 1, "E427",
                                  f"more than {MAX_RULES:,} rule statements; a behaviour may "
                                  f"have at most {MAX_RULES:,} rules")
                    return tokens, bad
                tokens.append(tok)
            return tokens, bad
        except UnexpectedCharacters as err:
            char = err.char if err.char.isprintable() else repr(err.char)
            source.report(err.line, err.column, "E401", f"unexpected character '{char}'")
            bad.append(err.pos_in_stream or 0)
            thread.state.line_ctr.feed(err.char)  # type: ignore[union-attr]


def tree_depth(tree: Tree[Token]) -> int:
    """The number of levels of a parse tree (tokens not counted), found without recursion:
    deep trees are what it guards against."""
    depth, stack = 0, [(tree, 1)]
    while stack:
        node, level = stack.pop()
        depth = max(depth, level)
        stack.extend((child, level + 1) for child in node.children if isinstance(child, Tree))
    return depth


def _too_deep(tree: Tree[Token], source: _Source) -> bool:
    """Report (E403) a rule whose premise nests deeper than MAX_NESTING; whether it did."""
    statement = tree.children[0]
    if not isinstance(statement, Tree) or statement.data != "rule":
        return False
    keyword, premise = statement.children[:2]
    if not isinstance(premise, Tree) or tree_depth(premise) <= MAX_NESTING:
        return False
    assert isinstance(keyword, Token)
    source.report(keyword.line or 1, keyword.column or 1, "E403",
                  f"this rule's premise nests 'not' and parentheses more than {MAX_NESTING} "
                  "levels deep")
    return True


def _split(tokens: list[Token]) -> list[list[Token]]:
    """The tokens cut before every ``if``/``grid``: one list per statement.

    If the text does not start with a statement, the first list holds the stray tokens.
    """
    chunks: list[list[Token]] = []
    for tok in tokens:
        if tok.type in _STARTS or not chunks:
            chunks.append([])
        chunks[-1].append(tok)
    return chunks


@dataclass
class _Cursor:
    """Where a statement's parse is: the last token fed, the section, the open parentheses."""

    previous: Token | None = None
    section: str = "start"
    parens: list[Token] = field(default_factory=list)

    _SECTIONS = {"IF": "premise", "GRID": "axes", "LSQB": "subset", "RSQB": "axes",
                 "THEN": "consequents", "WITH": "weight"}

    def advance(self, tok: Token) -> None:
        """Record ``tok`` as accepted."""
        self.previous = tok
        self.section = self._SECTIONS.get(tok.type, self.section)
        if tok.type == "LPAR":
            self.parens.append(tok)
        elif tok.type == "RPAR" and self.parens:
            self.parens.pop()


def _parse_statement(chunk: list[Token], after: list[Token],
                     source: _Source) -> tuple[Tree[Token] | None, bool]:
    """Feed one statement's tokens to the parser: its tree, or None if it reported an error.

    ``after`` holds the (up to two) tokens that follow the statement.  Also says whether the
    statement swallowed the next one: its ``if``/``grid`` was a reserved word used as a name.
    """
    interactive = _parser().parse_interactive()
    cursor = _Cursor()
    for i, tok in enumerate(chunk):
        try:
            interactive.feed_token(tok)
        except UnexpectedToken as err:
            nxt = chunk[i + 1] if i + 1 < len(chunk) else next(iter(after), None)
            _report_unexpected(source, err, interactive, cursor, tok, nxt)
            return None, False
        cursor.advance(tok)
    try:
        tree: Tree[Token] = interactive.feed_eof(chunk[-1])  # type: ignore[no-untyped-call]
    except UnexpectedToken as err:
        end = Token("$END", "", 0, chunk[-1].end_line, chunk[-1].end_column)
        found, nxt = (after + [end, end])[:2]
        reserved = _report_unexpected(source, err, interactive, cursor, found,
                                      None if nxt is end else nxt)
        return None, reserved
    return tree, False


def _report_unexpected(source: _Source, err: UnexpectedToken, interactive: InteractiveParser,
                       cursor: _Cursor, found: Token, nxt: Token | None) -> bool:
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
    source.report(found.line or 1, found.column or 1, "E401", message)
    return reserved


def _fits_as_name(interactive: InteractiveParser, nxt: Token | None) -> bool:
    """Whether the statement would go on parsing if the refused keyword were a NAME.

    ``interactive`` is the parser that refused it, still in a valid state (lark only reduces
    before it refuses), so it can be tried on.
    """
    try:
        interactive.feed_token(Token("NAME", "_"))
        if nxt is None or nxt.type in _STARTS:
            interactive.feed_eof(Token("NAME", "_"))  # type: ignore[no-untyped-call]
        else:
            interactive.feed_token(nxt)
    except UnexpectedToken:
        return False
    return True


def _name_role(expected: set[str], cursor: _Cursor) -> str:
    """What a NAME would be at this point of the statement."""
    if "VERY" in expected or cursor.section == "subset":  # hedges come before a term
        return "a term name"
    if cursor.section == "consequents":
        return "an output variable name"
    return "a variable name"


def _expectation(expected: set[str], cursor: _Cursor, source: _Source) -> str:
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


@v_args(inline=True)
class _ToModel(Transformer[Token, list[Statement]]):
    """Parse tree → frozen model nodes, each at the location of its first token."""

    def __init__(self, source: _Source, tag: str) -> None:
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
    bad = [h for h in hedges if h not in HEDGES]
    if bad:
        raise ValueError(f"'{bad[0]}' is not a hedge; expected one of {', '.join(HEDGES)}")
    return " ".join((*hedges, _name(term)))


def _format_number(value: float) -> str:
    if not math.isfinite(value):
        raise ValueError(f"the DSL can only write finite numbers; found {value!r}")
    return repr(float(value))


def _name(name: str) -> str:
    """``name`` itself, if the DSL can read it back as a name."""
    if not _NAME.match(name) or name in KEYWORDS:
        raise ValueError(f"'{name}' cannot be written as a DSL name: names match "
                         "[A-Za-z_][A-Za-z0-9_]* and are not reserved words")
    return name

