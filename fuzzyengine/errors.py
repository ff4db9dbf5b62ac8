"""Errors and diagnostics: every problem a user can cause carries its source location.

A :class:`Diagnostic` is one problem found in a file (``FILE:LINE:COL: error[CODE]: message``).
A :class:`ConfigError` carries *all* diagnostics found by a pass, so a user fixes every problem
in one round instead of one per run.  Lower layers never print; the CLI renders.
"""

from __future__ import annotations

import difflib
import json
import re
from collections.abc import Iterable
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Location:
    """A position in a source file (1-based line and column)."""

    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"

    def shifted(self, line: int, column: int) -> Location:
        """The location ``line`` lines and ``column`` columns after this one.

        Used to place positions found inside an embedded text (a DSL block in a YAML string)
        back into the enclosing file.  ``line`` and ``column`` are 1-based within the text; the
        column offset only applies on the text's first line.
        """
        if line == 1:
            return Location(self.file, self.line, self.column + column - 1)
        return Location(self.file, self.line + line - 1, column)


UNKNOWN = Location("<unknown>", 0, 0)


def located() -> Location:
    """The ``loc`` field of a frozen node: where it was written, :data:`UNKNOWN` by default,
    left out of equality and repr (the same content written elsewhere is the same node)."""
    return field(default=UNKNOWN, compare=False, repr=False)


@dataclass(frozen=True)
class Diagnostic:
    """One problem in one place.

    ``code`` is a stable identifier (``E101``, ``W301``...) documented in ``docs/``; tests and
    CI annotations key on it.  ``context`` holds the offending source line and ``caret`` the
    column span to underline, when known.
    """

    location: Location
    code: str
    message: str
    severity: str = "error"
    context: str | None = field(default=None, compare=False)

    def render(self) -> str:
        """The one-line form ``FILE:LINE:COL: error[CODE]: message`` (plus the source line and
        a caret under the column, if known).  Control characters and line separators in the
        message and the line are escaped, so user text can neither break the line nor forge
        another diagnostic; a long source line is cut to :data:`CONTEXT_CHARS` around the
        column."""
        head = f"{self.location}: {self.severity}[{self.code}]: {printable(self.message)}"
        if self.context is None:
            return head
        column = max(self.location.column - 1, 0)
        start = max(0, min(column - CONTEXT_CHARS // 2, len(self.context) - CONTEXT_CHARS))
        shown = self.context[start:start + CONTEXT_CHARS].replace("\t", " ")
        before = "..." if start else ""
        after = "..." if start + CONTEXT_CHARS < len(self.context) else ""
        caret = " " * (len(before) + len(printable(shown[:column - start]))) + "^"
        return f"{head}\n    {before}{printable(shown)}{after}\n    {caret}"

    def render_github(self) -> str:
        """A GitHub Actions workflow annotation (``::error file=...,line=...,col=...::``),
        escaped as the workflow-command format requires (``%``, CR, LF; also ``:`` and ``,``
        in the properties)."""
        kind = "error" if self.severity == "error" else "warning"
        loc = self.location
        return (f"::{kind} file={_escape_property(loc.file)},line={loc.line},col={loc.column},"
                f"title={_escape_property(self.code)}::{_escape_data(self.message)}")

    def as_dict(self) -> dict[str, object]:
        """The stable JSON shape documented in ``docs/``."""
        loc = self.location
        return {
            "file": loc.file,
            "line": loc.line,
            "column": loc.column,
            "severity": self.severity,
            "code": self.code,
            "message": self.message,
        }


CONTEXT_CHARS = 160
"""The most characters of a source line a diagnostic shows (a minified or generated file's
one line may be megabytes long)."""

_CONTROL = re.compile("[\x00-\x08\x0a-\x1f\x7f-\x9f\u2028\u2029]")


def printable(text: str) -> str:
    r"""``text`` with control characters and line separators (tab excepted) as escapes
    (``\n``, ``\x1b``, ``\u2028``): what a terminal shows as one line, as it is."""
    return _CONTROL.sub(lambda m: m.group().encode("unicode_escape").decode("ascii"), text)


FOUND_CHARS = 60
"""The most characters of a found value a message quotes: a wrong file read as YAML is one
long string, and a message should say what it was, not print it."""


def found_value(value: object) -> str:
    """``repr(value)``, cut to :data:`FOUND_CHARS`: a value from a user's file, quoted in a
    message."""
    shown = repr(value)
    return shown if len(shown) <= FOUND_CHARS else f"{shown[:FOUND_CHARS - 3]}..."


def _escape_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(text: str) -> str:
    return _escape_data(text).replace(":", "%3A").replace(",", "%2C")


def render_diagnostics(diagnostics: list[Diagnostic], fmt: str = "text") -> str:
    """Render diagnostics as ``text`` (one per line), ``json`` (a list) or ``github``."""
    if fmt == "json":
        return json.dumps([d.as_dict() for d in diagnostics], indent=2)
    if fmt == "github":
        return "\n".join(d.render_github() for d in diagnostics)
    return "\n".join(d.render() for d in diagnostics)


class FuzzyEngineError(Exception):
    """Base class of every error fuzzyengine raises on purpose."""


class ConfigError(FuzzyEngineError, ValueError):
    """A configuration (ruleset, world, DSL text) is invalid; carries every diagnostic found."""

    def __init__(self, diagnostics: list[Diagnostic]) -> None:
        self.diagnostics = list(diagnostics)
        super().__init__(render_diagnostics(self.errors or self.diagnostics))

    @property
    def errors(self) -> list[Diagnostic]:
        """The diagnostics of severity ``error`` (warnings do not make a config invalid)."""
        return [d for d in self.diagnostics if d.severity == "error"]


class InputError(FuzzyEngineError, ValueError):
    """Inputs given to inference are unusable under the declared policy (NaN, out of range);
    ``row``: the batch row at fault, where there is one."""

    def __init__(self, message: str, row: int | None = None) -> None:
        super().__init__(message)
        self.row = row

    def __reduce__(self) -> tuple[type[InputError], tuple[str, int | None]]:
        """Pickled with its row (a Dask worker raises it; the client reports the row's line)."""
        return type(self), (str(self), self.row)


class NoRuleFiredError(FuzzyEngineError, ArithmeticError):
    """No rule fired for an output whose declared ``no_rule_fired`` policy is ``error``;
    ``row``: the first batch row where none fired."""

    def __init__(self, message: str, row: int | None = None) -> None:
        super().__init__(message)
        self.row = row

    def __reduce__(self) -> tuple[type[NoRuleFiredError], tuple[str, int | None]]:
        """Pickled with its row, as :class:`InputError`."""
        return type(self), (str(self), self.row)


class FolderBusyError(OSError):
    """Another process is writing the folder (it holds the folder's lock); an I/O condition,
    not bad input (the command line exits 2)."""


class CheckpointError(FuzzyEngineError, OSError):
    """A checkpoint or learned-state file cannot be read or does not match its ruleset."""


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """``; did you mean 'x'?`` for the nearest of ``choices`` to a near miss, else ``""``."""
    close = difflib.get_close_matches(word, [str(c) for c in choices], n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def suggest(word: str, choices: Iterable[str], noun: str) -> str:
    """``; did you mean 'x'?`` for a near miss, else ``; NOUN are a, b, c`` (or none)."""
    names = list(choices)
    hint = did_you_mean(word, names)
    if hint:
        return hint
    return f"; {noun} are {', '.join(names)}" if names else f"; there are no {noun}"
