"""Reading the expressions of the ``selector`` and ``controllers`` sections, with located errors.

Both sections are ordered mappings of names to expressions over declared inputs, constants and
earlier names.  :class:`ExpressionReader` parses each expression at its document path (so a
problem points at its file, line and column), checks its names against what its scope may read
and the ruleset's constants, its kind (a number or a condition) and rank (one value per robot,
or one per vector element), and that each defined name means one thing.  Codes E703, E704,
E709, E710 (and the expression language's E48x).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from ..config.source import Document, JsonPath
from ..errors import ConfigError, Diagnostic, Location
from ..expressions.expression import BUILTIN_CONSTANTS, Expression, check_names, parse_expression

Scope = dict[str, bool]
"""Names an expression may read (besides constants), each with whether it is a vector."""

INPUT_KINDS = {"scalar": False, "vector": True}
"""How an ``inputs`` entry declares its shape: one value per robot, or one per element."""

_WORDS = {"boolean": "a condition (a test such as 'x < 1')", "number": "a number"}


def data_at(document: Document, path: JsonPath) -> Any:
    """The value at ``path`` in the (schema-valid) document."""
    value = document.data
    for part in path:
        value = value[part]
    return value


class ExpressionReader:
    """Parses a section's expressions at their document paths, collecting every problem."""

    def __init__(self, document: Document, constants: Iterable[str]) -> None:
        self.document = document
        self.constants = list(constants)
        self.problems: list[Diagnostic] = []
        self.failed: set[str] = set()
        """Names whose expression had a problem: what reads them is not checked further, so
        one slip gives one message (read as vectors while parsing: their rank is unknown)."""

    def report(self, path: JsonPath, code: str, message: str, *, key: bool = True) -> None:
        """Record a problem at ``path`` (at its key if it has one)."""
        self.problems.append(self.document.diagnostic(path, code, message, key=key))

    def inputs(self, path: JsonPath) -> Scope:
        """The ``inputs`` mapping at ``path`` (name: scalar | vector) as a scope."""
        scope: Scope = {}
        for name, kind in data_at(self.document, path).items():
            if self.define((*path, name), name, {}):
                scope[name] = INPUT_KINDS[kind]
        return scope

    def expression(self, path: JsonPath, scope: Scope, *, condition: bool = False,
                   scalar: bool = True) -> Expression | None:
        """The expression at ``path``, or None (its problems recorded).  It must be a
        condition if ``condition`` (else a number), and per robot if ``scalar``."""
        text = str(data_at(self.document, path))

        def locate(line: int, column: int) -> Location:
            return self.document.text_location(path, line, column)
        vectors = [n for n, v in scope.items() if v or n in self.failed]
        try:
            expr = parse_expression(text, locate, vectors=vectors)
        except ConfigError as exc:
            self.problems.extend(exc.diagnostics)
            return None
        if expr.names & self.failed:
            return None
        names = check_names(expr, scope, self.constants)
        self.problems.extend(names)
        wanted = "boolean" if condition else "number"
        if names:
            return None
        if expr.uses_prev:
            self.report(path, "E710", f"'{text}' uses prev(), which selectors and controllers "
                        "do not keep; declare a selector state variable instead", key=False)
        elif expr.kind != wanted:
            self.report(path, "E703", f"'{text}' must be {_WORDS[wanted]}; it is "
                        f"{_WORDS[expr.kind].split(' (')[0]}", key=False)
        elif scalar and expr.vector:
            read = ", ".join(sorted(n for n in expr.names if scope.get(n)))
            self.report(path, "E704", f"'{text}' must give one value per robot, but it reads "
                        f"the vector(s) {read} without reducing them (sum, min_over, "
                        "max_over, count, any, all)", key=False)
        else:
            return expr
        return None

    def define(self, path: JsonPath, name: str, taken: Mapping[str, str]) -> bool:
        """Whether ``name`` may be defined at ``path``; E709 if it already means something."""
        meaning = taken.get(name)
        if name in BUILTIN_CONSTANTS:
            meaning = "a built-in constant"
        elif name in self.constants:
            meaning = "a ruleset constant"
        if meaning is None:
            return True
        self.report(path, "E709", f"'{name}' is already {meaning}; give it another name")
        return False

    def bindings(self, path: JsonPath, scope: Scope, taken: dict[str, str], what: str
                 ) -> list[tuple[str, Expression]]:
        """The ordered ``name: expression`` mapping at ``path``; each name joins ``scope``
        and ``taken`` (as ``what``) for the entries after it.  Entries with a problem are
        left out, but their names stay defined (and in :attr:`failed`)."""
        result = []
        for name in data_at(self.document, path):
            where = (*path, name)
            if not self.define(where, name, taken):
                continue
            expr = self.expression(where, scope, scalar=False)
            taken[name] = what
            scope[name] = bool(expr is not None and expr.vector)
            if expr is None:
                self.failed.add(name)
            else:
                result.append((name, expr))
        return result
