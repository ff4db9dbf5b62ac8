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
:data:`~fuzzyengine.limits.MAX_NESTING` (E487).  Unknown names (E485) need the
ruleset's names: :func:`check_names`.  The stages: :mod:`~fuzzyengine.expressions.syntax` (parse
tree → nodes, syntax errors), :mod:`~fuzzyengine.expressions.check` (kinds and ranks) and
:mod:`~fuzzyengine.expressions.evaluation` (the nodes; shapes, numerics and compilation to numpy).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
import numpy.typing as npt
from lark.exceptions import UnexpectedInput

from ..dsl.parser import tree_depth
from ..errors import ConfigError, Diagnostic, InputError, Location
from ..limits import MAX_NESTING
from .check import Checker, suggestion
from .evaluation import BOOLEAN, PREV, Call, Env, Evaluator, Name, Node, build_evaluator, children
from .syntax import BUILTIN_CONSTANTS, ToNodes, expression_parser, line_column, syntax_message

__all__ = ["BUILTIN_CONSTANTS", "Expression", "check_names", "parse_expression"]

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


def parse_expression(text: str, locate: Locate | None = None, *,
                     vectors: Iterable[str] = ()) -> Expression:
    """Parse, check and compile ``text``; raise ConfigError with every problem found.

    ``locate`` places positions of the text in its file (e.g. ``Document.text_location``
    bound to the string's path); ``vectors`` are the names whose values have shape (N, K).
    """
    locate = locate or _in_text
    vector_names = frozenset(vectors)
    compile_text = _compiled_text if len(text) <= CACHED_CHARS else _compile_text
    compiled = compile_text(text, vector_names)
    if compiled.problems:
        raise ConfigError([_diagnostic(text, locate, pos, code, message)
                           for pos, code, message in compiled.problems])
    assert compiled.root is not None and compiled.evaluator is not None
    return Expression(text, compiled.root, compiled.kind, compiled.vector, compiled.names,
                      compiled.prev_names, vector_names, locate, compiled.evaluator)


@dataclass(frozen=True)
class _Compiled:
    """What parsing, checking and compiling a text gives, before it is placed in a file: the
    problems ((line, column), code, message), or the nodes and their evaluator."""

    problems: tuple[tuple[tuple[int, int], str, str], ...]
    root: Node | None = None
    kind: str = ""
    vector: bool = False
    names: frozenset[str] = frozenset()
    prev_names: frozenset[str] = frozenset()
    evaluator: Evaluator | None = None


CACHED_CHARS = 4096
"""Texts up to this long are compiled once per process (:data:`_compiled_text`), so its cache
holds at most 4,096 entries of this size: a longer text is compiled every time."""


def _compile_text(text: str, vectors: frozenset[str]) -> _Compiled:
    """:func:`parse_expression` of ``text`` up to its placing in a file."""
    try:
        tree = expression_parser().parse(text)
    except UnexpectedInput as exc:
        pos, message = syntax_message(text, exc)
        return _Compiled(((line_column(text, pos), "E480", message),))
    if tree_depth(tree) > MAX_NESTING:  # checking, compiling and evaluating all recurse
        return _Compiled((((1, 1), "E487", (
            f"the expression nests operators, calls and parentheses more than {MAX_NESTING} "
            "levels deep")),))
    root: Node = ToNodes().transform(tree)
    checker = Checker(vectors)
    kind, rank = checker.check(root)
    if checker.problems:
        return _Compiled(tuple(sorted(checker.problems)))
    read = list(_reads(root))
    return _Compiled((), root, kind, bool(rank), frozenset(n.name for n, p in read if not p),
                     frozenset(n.name for n, p in read if p), build_evaluator(root, vectors))


_compiled_text = lru_cache(maxsize=4096)(_compile_text)
""":func:`_compile_text` once per (text, vectors): a ruleset included by a reproduction's and a
sweep's variants has its selector's expressions read once per variant (``validate rulesets
worlds`` parsed 718 expressions, most of them the same few dozen).  The nodes are frozen and
an evaluator keeps no state, so the result is shared."""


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
                                            + suggestion(node.name, candidates, "names")))
    return problems


def _reads(node: Node, through_prev: bool = False) -> Iterator[tuple[Name, bool]]:
    """Every name read in ``node``, with whether it is read through ``prev()``."""
    if isinstance(node, Name):
        yield node, through_prev
    is_prev = isinstance(node, Call) and node.function == PREV
    for child in children(node):
        yield from _reads(child, through_prev or is_prev)
