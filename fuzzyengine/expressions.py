"""The expression language of reinforcement signals and behaviour selectors (issues 3 and 5).

A ruleset writes signals and selector terms as text, e.g. the paper's eqs. 17 and 27::

    -1.0 when min(d1, d2, d3, d4, d5) < R * (1 + eps) else 0
    sum(K_r * a_max * v * cos(phi) / max(2 * a_max * (e - R) - v^2 * cos(phi)^2, floor)
        where cos(phi) > 0 and e < e_max)

:func:`parse_expression` parses it (``grammars/expressions.lark``, LALR), checks it statically
and compiles it once; :meth:`Expression.evaluate` runs it on numpy arrays.  Nothing is ever
passed to Python's ``eval``.

The language:

- numbers (``2``, ``0.5``, ``1e-3``), names (inputs and declared constants) and the built-in
  constants ``pi`` and ``inf`` (reserved: a ruleset cannot redefine them);
- ``+ - * / ^`` with the usual precedence; ``^`` is right-associative and binds tighter than
  unary minus (``-x^2`` = -(x^2), ``2^3^2`` = 2^9);
- comparisons ``< <= > >= == !=`` (they do not chain) giving *conditions*, combined with
  ``and``, ``or``, ``not``;
- ``A when COND else B`` (numbers A, B), elementwise; without ``else``, 0 where COND is false;
- elementwise functions ``abs sqrt exp log sin cos tan sign floor ceil`` (one argument),
  ``atan2(y, x)``, ``clip(x, lo, hi)``, and ``min``/``max`` of two or more arguments;
- ``prev(x)``: input ``x`` at the previous step (the second environment given to evaluate);
- reductions over a vector's last axis, optionally only where a test holds: ``sum(X)``,
  ``min_over(X)``, ``max_over(X)``, ``count(COND)``, ``any(COND)``, ``all(COND)``, each
  accepting ``... where COND`` (a mean is ``sum(X where C) / count(C)``).

Static checks, all reported at parse time as diagnostics with the position and the source
line: syntax (E480), unknown function (E481), number of arguments
(E482), kinds (E483: number vs condition, e.g. ``A + (x < 1)`` or ``x < 1 and y``), misuse of
``prev``/``where`` (E484), reductions that read no vector (E486), nesting deeper than
:data:`~fuzzyengine.dsl.MAX_NESTING` (E487).  Unknown names (E485) need the
ruleset's names: :func:`check_names`.  Shapes and numerics: :mod:`fuzzyengine.expressions_eval`.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
import numpy.typing as npt
from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from .dsl import MAX_NESTING, tree_depth
from .errors import ConfigError, Diagnostic, InputError, Location
from .expressions_eval import (
    BINARY,
    BOOLEAN,
    FUNCTIONS,
    NUMBER,
    PREV,
    REDUCTIONS,
    UNARY,
    Binary,
    Call,
    Env,
    Evaluator,
    Name,
    Node,
    Number,
    Unary,
    When,
    build_evaluator,
    children,
)
from .resources import lalr_parser

__all__ = ["BUILTIN_CONSTANTS", "Expression", "check_names", "parse_expression"]

BUILTIN_CONSTANTS = {"pi": math.pi, "inf": math.inf}
Locate = Callable[[int, int], Location]
"""Maps a (line, column) of the expression's text, 1-based, to a file location."""


def _in_text(line: int, column: int) -> Location:
    return Location("<expression>", line, column)


@dataclass(frozen=True)
class Expression:
    """A parsed, checked and compiled expression.

    ``kind`` is ``"number"`` or ``"boolean"`` (a condition); ``vector`` is true when the result
    has one value per vector element (shape (N, K)) rather than one per sample.  ``names`` are
    the names read at the current step, ``uses_prev`` those read through ``prev()``.
    """

    text: str
    root: Node
    kind: str
    vector: bool
    names: frozenset[str]
    uses_prev: frozenset[str]
    vectors: frozenset[str]
    locate: Locate = field(compare=False, repr=False)
    evaluator: Evaluator = field(compare=False, repr=False)

    def __str__(self) -> str:
        """The source text."""
        return self.text

    def evaluate(self, env: Env, prev: Env | None = None) -> npt.NDArray[Any]:
        """The value on ``env`` (current values) and ``prev`` (previous step's values).

        ``env`` must hold every name in ``names`` (inputs and constants alike), ``prev`` every
        name in ``uses_prev``; the first step of a trial must decide what ``prev`` is.  Arrays
        carry the batch axis first ((N,) or (N, K) for declared vectors); the result has shape
        (N,) (or (N, K) if ``vector``), () when every input is a float.  A float array for
        numbers, a bool array for conditions; numpy warnings are silenced (module docstring).
        """
        self._require(env, self.names, "the environment")
        if self.uses_prev:
            self._require(prev or {}, self.uses_prev, "the previous values")
        try:
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                value = self.evaluator(env, prev or {})
        except InputError as exc:
            raise InputError(f"in '{self.text}': {exc}") from None
        except (ValueError, TypeError) as exc:
            shapes = ", ".join(f"{n}: {np.shape(env[n])}" for n in sorted(self.names))
            raise InputError(f"cannot evaluate '{self.text}' on inputs of shapes "
                             f"{shapes}: {exc}") from None
        result = np.asarray(value, dtype=bool if self.kind == BOOLEAN else float)
        if result.ndim != 2 if self.vector else result.ndim > 1:
            wanted = "(N, K)" if self.vector else "(N,)"
            raise InputError(f"'{self.text}' gave shape {result.shape}, not {wanted}: give "
                             "per-sample scalars as (N,) arrays and declared vectors as (N, K)")
        return result

    def _require(self, env: Env, names: frozenset[str], what: str) -> None:
        missing = names.difference(env)
        if missing:
            raise InputError(f"'{self.text}' needs {', '.join(map(repr, sorted(missing)))}, "
                             f"missing from {what}")

    def diagnostic(self, pos: tuple[int, int], code: str, message: str) -> Diagnostic:
        """A diagnostic at ``pos`` (line, column) of the text, placed in the file by ``locate``."""
        return _diagnostic(self.text, self.locate, pos, code, message)


def _diagnostic(text: str, locate: Locate, pos: tuple[int, int], code: str,
                message: str) -> Diagnostic:
    """Located at ``pos``; the context is the text's line, shifted to its column in the file."""
    where = locate(*pos)
    lines = text.splitlines()
    pad = where.column - pos[1]
    context = " " * pad + lines[pos[0] - 1] if pad >= 0 and pos[0] <= len(lines) else None
    return Diagnostic(where, code, message, context=context)


def _parser() -> Lark:
    """The expression grammar's LALR parser (built once, cached by :func:`lalr_parser`)."""
    return lalr_parser("expressions", maybe_placeholders=True)


def parse_expression(text: str, locate: Locate | None = None, *,
                     vectors: Iterable[str] = ()) -> Expression:
    """Parse, check and compile ``text``; raise ConfigError with every problem found.

    ``locate`` places positions of the text in its file (e.g. ``Document.text_location``
    bound to the string's path); ``vectors`` are the names whose values have shape (N, K).
    """
    locate = locate or _in_text
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        pos, message = _syntax_message(text, exc)
        raise ConfigError([_diagnostic(text, locate, _line_column(text, pos), "E480",
                                       message)]) from None
    if tree_depth(tree) > MAX_NESTING:  # checking, compiling and evaluating all recurse
        raise ConfigError([_diagnostic(text, locate, (1, 1), "E487", (
            f"the expression nests operators, calls and parentheses more than {MAX_NESTING} "
            "levels deep"))])
    root: Node = _ToNodes().transform(tree)
    vector_names = frozenset(vectors)
    checker = _Checker(vector_names)
    kind, rank = checker.check(root)
    if checker.problems:
        raise ConfigError([_diagnostic(text, locate, pos, code, message)
                           for pos, code, message in sorted(checker.problems)])
    read = list(_reads(root))
    return Expression(text, root, kind, bool(rank), frozenset(n.name for n, p in read if not p),
                      frozenset(n.name for n, p in read if p), vector_names, locate,
                      build_evaluator(root, vector_names))


def check_names(expr: Expression, known: Iterable[str],
                constants: Iterable[str]) -> list[Diagnostic]:
    """Unknown names (with a "did you mean"), and ``prev()`` of a constant, in ``expr``.

    ``known`` are the variables (inputs) the expression may read, ``constants`` the ruleset's
    declared constants.
    """
    variables, fixed = set(known), set(constants)
    candidates = sorted(variables | fixed)
    problems = []
    for node, through_prev in _reads(expr.root):
        if through_prev and node.name in fixed:
            problems.append(expr.diagnostic(node.pos, "E484", (
                f"prev() reads an input's value at the previous step; '{node.name}' is a "
                "constant")))
        elif node.name not in variables and node.name not in fixed:
            problems.append(expr.diagnostic(node.pos, "E485", f"unknown name '{node.name}'"
                                            + _suggestion(node.name, candidates, "names")))
    return problems


_SHOWN = 12
"""How many candidates an "unknown name" message lists when none is close."""


def _reads(node: Node, through_prev: bool = False) -> Iterator[tuple[Name, bool]]:
    """Every name read in ``node``, with whether it is read through ``prev()``."""
    if isinstance(node, Name):
        yield node, through_prev
    is_prev = isinstance(node, Call) and node.function == PREV
    for child in children(node):
        yield from _reads(child, through_prev or is_prev)


def _suggestion(name: str, candidates: list[str], what: str) -> str:
    """``; did you mean 'x'?`` for a close candidate, else (some of) the candidates."""
    folded = [c for c in candidates if c.lower() == name.lower()]
    close = folded or difflib.get_close_matches(name, candidates, n=1, cutoff=0.6)
    if close:
        return f"; did you mean '{close[0]}'?"
    if not candidates:
        return f"; no {what} are declared"
    shown = ", ".join(candidates[:_SHOWN]) + (", ..." if len(candidates) > _SHOWN else "")
    return f"; the known {what} are {shown}"


# --- syntax errors: lark's exceptions in our words -------------------------------------------

_OPERATORS = {"PLUS", "MINUS", "STAR", "SLASH", "CIRCUMFLEX", "COMPARATOR", "AND", "OR", "WHEN"}
_END = "the end of the expression"
_TOKEN_WORDS = {"COMMA": "','", "RPAR": "')'", "ELSE": "'else'", "WHERE": "'where'", "$END": _END}
_COMPARATORS = {op for op, spec in BINARY.items()
                if spec.operand == NUMBER and spec.result == BOOLEAN}


def _syntax_message(text: str, exc: UnexpectedInput) -> tuple[int, str]:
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
    before = [t for t in _parser().lex(text[:pos]) if isinstance(t, Token)]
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


def _line_column(text: str, pos: int) -> tuple[int, int]:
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
class _ToNodes(Transformer[Token, Node]):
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


# --- static checks: kinds, arities, ranks ----------------------------------------------------

_KIND_WORDS = {NUMBER: "a number", BOOLEAN: "a condition"}
Problem = tuple[tuple[int, int], str, str]


class _Checker:
    """Computes each node's (kind, rank) and collects every problem (position, code, message).

    Rank 0 is one value per sample, 1 one per element of a declared vector.  After a problem
    a node still reports the kind it should have had, so one slip gives one message.
    """

    def __init__(self, vectors: frozenset[str]) -> None:
        self.vectors = vectors
        self.problems: list[Problem] = []

    def check(self, node: Node) -> tuple[str, int]:
        if isinstance(node, Number):
            return NUMBER, 0
        if isinstance(node, Name):
            return NUMBER, int(node.name in self.vectors)
        if isinstance(node, Unary):
            spec = UNARY[node.op]
            return spec.result, self.expect(node.operand, spec.operand,
                                            f"the operand of '{node.op}'")
        if isinstance(node, Binary):
            spec = BINARY[node.op]
            left = self.expect(node.left, spec.operand, f"the left side of '{node.op}'")
            right = self.expect(node.right, spec.operand, f"the right side of '{node.op}'")
            return spec.result, max(left, right)
        if isinstance(node, When):
            ranks = [self.expect(node.value, NUMBER, "the value before 'when'"),
                     self.expect(node.condition, BOOLEAN, "the test after 'when'")]
            if node.otherwise is not None:
                ranks.append(self.expect(node.otherwise, NUMBER, "the value after 'else'"))
            return NUMBER, max(ranks)
        return self.call(node)

    def expect(self, node: Node, kind: str, what: str) -> int:
        """Check ``node`` and that it is of ``kind``; its rank."""
        found, rank = self.check(node)
        if found != kind:
            self.report(node, "E483",
                        f"{what} must be {_KIND_WORDS[kind]}, found {_KIND_WORDS[found]}")
        return rank

    def report(self, node: Node, code: str, message: str) -> None:
        self.problems.append((node.pos, code, message))

    def call(self, node: Call) -> tuple[str, int]:
        if node.function == PREV:
            return self.prev(node)
        if node.function in REDUCTIONS:
            return self.reduction(node)
        if node.function not in FUNCTIONS:
            known = sorted([*FUNCTIONS, *REDUCTIONS, PREV])
            self.report(node, "E481", f"unknown function '{node.function}'"
                        + _suggestion(node.function, known, "functions"))
            return NUMBER, max([self.check(arg)[1] for arg in children(node)], default=0)
        spec = FUNCTIONS[node.function]
        self.arity(node, spec.min_args, spec.max_args)
        if node.where is not None:
            self.report(node.where, "E484", f"'where' only goes in a reduction "
                        f"({', '.join(REDUCTIONS)}); {node.function} is elementwise")
        single = len(node.args) == 1
        return NUMBER, max([self.expect(arg, NUMBER, f"the argument of {node.function}" if single
                                        else f"argument {i} of {node.function}")
                            for i, arg in enumerate(node.args, 1)], default=0)

    def arity(self, node: Call, low: int, high: int | None) -> None:
        found = len(node.args)
        if low <= found and (high is None or found <= high):
            return
        plural = "" if low == 1 else "s"
        wanted = f"at least {low} arguments" if high is None else f"{low} argument{plural}"
        over = f"{node.function}_over"
        hint = f" (to reduce over a vector, use {over})" if over in REDUCTIONS else ""
        self.report(node, "E482", f"{node.function} takes {wanted}, found {found}" + hint)

    def prev(self, node: Call) -> tuple[str, int]:
        if len(node.args) == 1 and isinstance(node.args[0], Name) and node.where is None:
            return NUMBER, int(node.args[0].name in self.vectors)
        self.report(node, "E484", "prev takes one variable name, e.g. prev(psi)")
        return NUMBER, 0

    def reduction(self, node: Call) -> tuple[str, int]:
        spec = REDUCTIONS[node.function]
        if len(node.args) != 1:
            self.report(node, "E482", f"{node.function} takes 1 argument (and an optional "
                        f"'where' test), found {len(node.args)}")
            return spec.result, 0
        rank = self.expect(node.args[0], spec.operand, f"the argument of {node.function}")
        if node.where is not None:
            rank = max(rank, self.expect(node.where, BOOLEAN, "the test after 'where'"))
        if rank == 0:
            declared = ", ".join(sorted(self.vectors)) or "none"
            self.report(node, "E486", f"{node.function} reduces over a vector, but its argument "
                        f"reads no vector variable (declared vectors: {declared})")
        return spec.result, 0
