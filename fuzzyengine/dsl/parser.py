"""The rule DSL: ``if ... then ...`` and ``grid ... then ...`` text → model.Rule / model.Grid.

The grammar is ``grammars/rules.lark`` (LALR, loaded once).  A text is lexed whole, then split
into statements at ``if``/``grid`` (reserved words that only ever start a statement), and each
statement is parsed on its own: one bad statement does not hide the problems of the next, and
the first problem is always reported exactly.  A separate transformer pass builds the frozen
model nodes with their locations.  Lark's errors are translated here, at the boundary, into
:class:`Diagnostic` objects worded for users (E401 syntax, E402 invalid number, weight or
exponent).

The stages live apart: :mod:`~fuzzyengine.dsl.words` (reserved words and names),
:mod:`~fuzzyengine.dsl.syntax_errors` (located-error reporting), :mod:`~fuzzyengine.dsl.transform`
(parse tree → model) and :mod:`~fuzzyengine.dsl.formatter` (model → text: :func:`format_rule`,
:func:`format_statement`).
"""

from __future__ import annotations

from bisect import bisect_right

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedToken, VisitError
from lark.lexer import LexerThread

from ..config.resources import lalr_parser
from ..errors import ConfigError, Location
from ..limits import MAX_NESTING, MAX_RULES
from .formatter import format_rule, format_statement
from .statements import Statement
from .syntax_errors import Cursor, Locate, RuleSource, report_unexpected
from .transform import ToModel
from .words import KEYWORDS, STATEMENT_STARTS

__all__ = ["KEYWORDS", "MAX_NESTING", "MAX_RULES", "format_rule", "format_statement",
           "parse_rules", "tree_depth"]



def _parser() -> Lark:
    """The rule grammar's LALR parser (built once, cached by :func:`lalr_parser`).

    Keywords need the basic lexer: the contextual one would lex a misplaced ``is`` as a NAME.
    """
    return lalr_parser("rules", lexer="basic")


def parse_rules(text: str, locate: Locate | None = None, tag: str = "") -> list[Statement]:
    """Parse a block of DSL text into Rule/Grid statements (model.Statement).

    ``locate(line, column)`` maps 1-based positions inside ``text`` to file Locations (default:
    ``Location("<rules>", line, column)``).  Every Rule gets ``tag``.  Raises ConfigError with
    a Diagnostic per problem found (E401 syntax; E402 invalid number, weight or exponent; E403
    premise nested deeper than MAX_NESTING; E427 more than MAX_RULES statements), each with
    ``context`` = the offending source line, so the caret renders under the column.
    """
    source = RuleSource(text, locate or (lambda line, column: Location("<rules>", line, column)))
    tokens, bad = _lex(source)
    chunks = _split(tokens)
    starts = [0] + [chunk[0].start_pos or 0 for chunk in chunks[1:]]
    # A statement with a bad character is not parsed: its parse error would repeat the report.
    skipped = {bisect_right(starts, pos) - 1 for pos in bad}
    transformer = ToModel(source, tag)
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


def _lex(source: RuleSource) -> tuple[list[Token], list[int]]:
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
                statements += tok.type in STATEMENT_STARTS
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


def _too_deep(tree: Tree[Token], source: RuleSource) -> bool:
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
        if tok.type in STATEMENT_STARTS or not chunks:
            chunks.append([])
        chunks[-1].append(tok)
    return chunks


def _parse_statement(chunk: list[Token], after: list[Token],
                     source: RuleSource) -> tuple[Tree[Token] | None, bool]:
    """Feed one statement's tokens to the parser: its tree, or None if it reported an error.

    ``after`` holds the (up to two) tokens that follow the statement.  Also says whether the
    statement swallowed the next one: its ``if``/``grid`` was a reserved word used as a name.
    """
    interactive = _parser().parse_interactive()
    cursor = Cursor()
    for i, tok in enumerate(chunk):
        try:
            interactive.feed_token(tok)
        except UnexpectedToken as err:
            nxt = chunk[i + 1] if i + 1 < len(chunk) else next(iter(after), None)
            report_unexpected(source, err, interactive, cursor, tok, nxt)
            return None, False
        cursor.advance(tok)
    try:
        tree: Tree[Token] = interactive.feed_eof(chunk[-1])  # type: ignore[no-untyped-call]
    except UnexpectedToken as err:
        end = Token("$END", "", 0, chunk[-1].end_line, chunk[-1].end_column)
        found, nxt = ([*after, end, end])[:2]
        reserved = report_unexpected(source, err, interactive, cursor, found,
                                      None if nxt is end else nxt)
        return None, reserved
    return tree, False
