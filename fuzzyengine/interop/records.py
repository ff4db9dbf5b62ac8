"""A FuzzyLite-shaped description of an engine: what the FLL, FCL and FIS readers produce.

The readers translate their syntax into these plain records, in fuzzylite's own vocabulary
(term classes ``Triangle``, norms ``AlgebraicProduct``, defuzzifier ``Centroid 200``), with
the location of every entry; :mod:`fuzzyengine.interop.convert` then maps one record to our
ruleset document, so each feature is decided (supported or a diagnostic) in one place.
Comments of the source travel along as ``notes`` to be written into the YAML.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field

from lark import Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from ..config.resources import lalr_parser
from ..errors import Diagnostic, Location

_NUMBER = re.compile(r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|nan|inf)\Z",
                     re.IGNORECASE)


@dataclass
class Notes:
    """Source comments around an entry: whole lines before it and the end of its own line."""

    leading: list[str] = field(default_factory=list)
    trailing: str | None = None

    def lines(self) -> list[str]:
        """Every comment, the leading lines then the trailing one: for an entry whose comments
        go to its section (the YAML has no place of their own for them)."""
        return [*self.leading, *([self.trailing] if self.trailing else [])]


@dataclass
class TermDef:
    """``term: NAME Class p1 p2 ...``: the class and its parameters as written, each with its
    location (a trailing height included; numbers are read once the class is known)."""

    name: str
    kind: str
    args: tuple[tuple[str, Location], ...]
    loc: Location
    notes: Notes = field(default_factory=Notes)
    label: str = ""
    """The name as the file wrote it, when ``name`` had to be made an identifier (FIS)."""


@dataclass
class VariableDef:
    """An input or output variable; output-only fields stay at their fuzzylite defaults for
    inputs.  ``where`` holds the location of each key given (``range``, ``default``...)."""

    name: str
    output: bool
    loc: Location
    description: str = ""
    label: str = ""
    """The name as the file wrote it, when ``name`` had to be made an identifier (FIS)."""
    enabled: bool = True
    universe: tuple[float, float] | None = None
    lock_range: bool = False
    terms: list[TermDef] = field(default_factory=list)
    aggregation: str | None = None
    defuzzifier: str | None = None
    defuzzifier_args: tuple[str, ...] = ()
    default: float = float("nan")
    lock_previous: bool = False
    where: dict[str, Location] = field(default_factory=dict)
    notes: Notes = field(default_factory=Notes)


@dataclass
class RuleDef:
    """One rule's text and where it starts in the file (for DSL diagnostics).

    ``synthesized``: the text was written by the reader (a FIS rule's codes), so its columns
    are not the file's and diagnostics point at the rule's line.
    """

    text: str
    loc: Location
    notes: Notes = field(default_factory=Notes)
    synthesized: bool = False


@dataclass
class BlockDef:
    """A rule block: its norms by fuzzylite class name (None = ``none``) and its rules."""

    name: str
    loc: Location
    description: str = ""
    enabled: bool = True
    conjunction: str | None = None
    disjunction: str | None = None
    implication: str | None = None
    activation: str | None = "General"
    activation_args: tuple[str, ...] = ()
    aggregation: str | None = None
    """FCL's ``ACCU`` inside a RULEBLOCK (IEC 61131-7); None when the outputs say it."""
    rules: list[RuleDef] = field(default_factory=list)
    where: dict[str, Location] = field(default_factory=dict)
    notes: Notes = field(default_factory=Notes)


@dataclass
class EngineDef:
    """A whole engine as read from one file, plus every problem found reading it."""

    name: str
    file: str
    fmt: str
    description: str = ""
    inputs: list[VariableDef] = field(default_factory=list)
    outputs: list[VariableDef] = field(default_factory=list)
    blocks: list[BlockDef] = field(default_factory=list)
    header: list[str] = field(default_factory=list)
    """Comment lines before the engine's first entry."""
    lines: list[str] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    points: int | None = None
    """Integral defuzzifiers sample ``linspace(low, high, points)`` (MATLAB's and Octave's
    evalfis, 101) instead of fuzzylite's midpoints; ``TrapezoidalCentroid`` is Octave's."""
    cascade: bool = True
    """A consequent's hedges carry to the consequents after it (fuzzylite's rules)."""

    def report(self, loc: Location, code: str, message: str) -> None:
        """Record an error at ``loc``, with the source line as caret context."""
        context = self.lines[loc.line - 1] if 0 < loc.line <= len(self.lines) else None
        self.diagnostics.append(Diagnostic(loc, code, message, context=context))


# Diagnostic codes of the importers (E08x: loading a foreign format).
SYNTAX = "E080"
"""The file does not follow the format's syntax."""
UNSUPPORTED = "E081"
"""A feature of the format that fuzzyengine does not support yet."""
INVALID = "E082"
"""A value the format allows in syntax but that cannot be right (a bad number, a range)."""
REFERENCE = "E083"
"""A name that refers to nothing (unknown variable or term), or is declared twice."""


def parse_number(text: str) -> float | None:
    """The number ``text`` is written as (decimal, ``nan``, ``inf``, ``-inf``), else None."""
    return float(text) if _NUMBER.match(text) else None


def split_args(text: str, start: Location) -> tuple[tuple[str, Location], ...]:
    """The space-separated words of ``text`` (which starts at ``start``), each located."""
    return tuple((m.group(), Location(start.file, start.line, start.column + m.start()))
                 for m in re.finditer(r"\S+", text))


def parse_line(engine: EngineDef, grammar: str, number: int, code: str,
               words: Mapping[str, str]) -> Tree[Token] | None:
    """Line ``number``'s ``code`` parsed with the line grammar ``grammar``, or None after
    reporting why it does not parse (E080, at the column lark stopped)."""
    try:
        return lalr_parser(grammar).parse(code)
    except UnexpectedInput as err:
        engine.report(Location(engine.file, number, err.column), SYNTAX,
                      syntax_message(err, code, words))
        return None


def syntax_message(err: UnexpectedInput, code: str, words: Mapping[str, str]) -> str:
    """Lark's refusal in words: what was expected (``words`` names the terminals) and found."""
    if isinstance(err, UnexpectedToken):
        expected, found = set(err.expected), err.token
        what = "end of line" if found.type == "$END" else f"'{found.value}'"
    elif isinstance(err, UnexpectedCharacters):
        expected, what = set(err.allowed), f"'{code[err.pos_in_stream or 0]}'"
    else:
        return "unexpected end of line"
    names = sorted({words.get(name, "end of line" if name == "$END" else name.lower())
                    for name in expected})
    listed = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]
    return f"expected {listed}, found {what}"
