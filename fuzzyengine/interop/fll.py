"""Read the FuzzyLite Language (FLL) into an :class:`~fuzzyengine.interop.records.EngineDef`.

FLL is one ``key: value`` per line under ``Engine:``, ``InputVariable:``, ``OutputVariable:``
and ``RuleBlock:`` headers (https://fuzzylite.com/fll-fld/).  Each line is parsed on its own
with ``grammars/fll.lark``, so every bad line is reported at its file:line:col; ``#`` starts a
comment, as in fuzzylite, and comments are kept as notes for the YAML.  Values are read here,
key by key; what they mean (and whether we support it) is decided by
:mod:`fuzzyengine.interop.convert`.
"""

from __future__ import annotations

from lark import Token, Tree

from ..errors import Location
from .records import (
    INVALID,
    SYNTAX,
    BlockDef,
    EngineDef,
    Notes,
    RuleDef,
    TermDef,
    VariableDef,
    parse_line,
    parse_number,
    split_args,
)

_KEYS = {
    "Engine": ("description",),
    "InputVariable": ("description", "enabled", "range", "lock-range", "term"),
    "OutputVariable": ("description", "enabled", "range", "lock-range", "aggregation",
                       "defuzzifier", "default", "lock-previous", "term"),
    "RuleBlock": ("description", "enabled", "conjunction", "disjunction", "implication",
                  "activation", "rule"),
}
_WORDS = {"COLON": "':'", "TEXT": "a value", "NAME": "a name", "KEY": "a key",
          "SECTION": "a section header", "TERM": "'term'"}
_NORM_KEYS = ("aggregation", "conjunction", "disjunction", "implication")
_FLAGS = {"enabled": "enabled", "lock-range": "lock_range", "lock-previous": "lock_previous"}

Section = EngineDef | VariableDef | BlockDef


def read_fll(text: str, file: str) -> EngineDef:
    """The engine described by the FLL ``text`` (problems are in ``engine.diagnostics``)."""
    engine = EngineDef("", file, "fll", lines=[line.rstrip("\r") for line in text.split("\n")])
    reader = _Reader(engine)
    for number, line in enumerate(engine.lines, start=1):
        code, hash_sign, comment = line.partition("#")
        if not code.strip():
            if hash_sign:
                reader.pending.append(comment.strip())
            continue
        reader.number = number
        tree = parse_line(engine, "fll", number, code, _WORDS)
        if tree is None:
            continue
        notes = Notes(reader.pending, comment.strip() if hash_sign else None)
        reader.pending = []
        reader.line(tree, notes)
    return engine


class _Reader:
    """The state of a read: the line, the current section, the comment lines not yet placed."""

    def __init__(self, engine: EngineDef) -> None:
        self.engine = engine
        self.section: Section | None = None
        self.pending: list[str] = []
        self.number = 0

    def at(self, token: Token) -> Location:
        return Location(self.engine.file, self.number, token.column or 1)

    def line(self, tree: Tree[Token], notes: Notes) -> None:
        """Dispatch one parsed line: a header, a term or a ``key: value`` entry."""
        node = tree.children[0]
        assert isinstance(node, Tree)
        tokens = [t for t in node.children if isinstance(t, Token)]
        if node.data == "header":
            self.header(tokens, notes)
        elif self.section is None:
            self.engine.report(self.at(tokens[0]), SYNTAX,
                               f"expected a section ('Engine:', 'InputVariable:'...) before "
                               f"'{tokens[0]}:'")
        elif node.data == "term":
            self.term(tokens, notes)
        else:
            self.entry(tokens[0], tokens[1] if len(tokens) > 1 else None, notes)

    def header(self, tokens: list[Token], notes: Notes) -> None:
        """``Engine:``, ``InputVariable: NAME``, ``OutputVariable: NAME``, ``RuleBlock: [NAME]``."""
        kind, name = str(tokens[0]), str(tokens[1]) if len(tokens) > 1 else ""
        where = self.at(tokens[1] if len(tokens) > 1 else tokens[0])
        engine = self.engine
        if kind == "Engine":
            engine.name, self.section = name, engine
            engine.header.extend(notes.lines())
            return
        if kind == "RuleBlock":
            block = BlockDef(name, where, notes=notes)
            engine.blocks.append(block)
            self.section = block
            return
        if not name:
            engine.report(where, SYNTAX, f"expected the variable's name after '{kind}:'")
        variable = VariableDef(name, kind == "OutputVariable", where, notes=notes)
        (engine.outputs if variable.output else engine.inputs).append(variable)
        self.section = variable

    def term(self, tokens: list[Token], notes: Notes) -> None:
        """``term: NAME Class p1 p2 ...``."""
        section = self.section
        if not isinstance(section, VariableDef):
            self.engine.report(self.at(tokens[0]), SYNTAX, _not_a_key("term", section))
            return
        args = split_args(tokens[3], self.at(tokens[3])) if len(tokens) > 3 else ()
        section.terms.append(TermDef(str(tokens[1]), str(tokens[2]), args, self.at(tokens[1]),
                                     notes))

    def entry(self, key: Token, value: Token | None, notes: Notes) -> None:
        """``key: value`` in the current section, read by what ``key`` expects."""
        section = self.section
        assert section is not None
        name, text = str(key), str(value) if value is not None else ""
        where = self.at(value) if value is not None else self.at(key)
        if name not in _KEYS[_kind(section)]:
            self.engine.report(self.at(key), SYNTAX, _not_a_key(name, section))
            return
        if name == "rule" and isinstance(section, BlockDef):
            section.rules.append(RuleDef(text, where, notes))
            return
        owner = self.engine.header if isinstance(section, EngineDef) else section.notes.leading
        owner.extend(notes.lines())
        if name == "description":
            section.description = text
        elif not isinstance(section, EngineDef):
            section.where[name] = where
            self.value(section, name, text, where)

    def value(self, section: VariableDef | BlockDef, key: str, text: str,
              where: Location) -> None:
        """Read the value of a variable's or a rule block's ``key``."""
        report = self.engine.report
        if key in _FLAGS:
            if text not in ("true", "false"):
                report(where, INVALID, f"'{key}' must be true or false; found '{text}'")
            setattr(section, _FLAGS[key], text == "true")
        elif key in _NORM_KEYS:
            setattr(section, key, None if text in ("", "none") else text)
        elif key in ("defuzzifier", "activation"):
            words = text.split()
            named = words[0] if words and words[0] != "none" else None
            setattr(section, key, named)
            setattr(section, f"{key}_args", tuple(words[1:]))
        elif isinstance(section, VariableDef) and key == "range":
            numbers = [parse_number(word) for word in text.split()]
            if len(numbers) != 2 or None in numbers:
                report(where, INVALID, f"'range' must be two numbers 'low high'; found '{text}'")
            else:
                section.universe = (numbers[0], numbers[1])  # type: ignore[assignment]
        elif isinstance(section, VariableDef) and key == "default":
            number = parse_number(text)
            if number is None:
                report(where, INVALID, f"'default' must be a number or nan; found '{text}'")
            else:
                section.default = number


def _kind(section: Section) -> str:
    if isinstance(section, EngineDef):
        return "Engine"
    if isinstance(section, BlockDef):
        return "RuleBlock"
    return "OutputVariable" if section.output else "InputVariable"


def _not_a_key(key: str, section: Section | None) -> str:
    kind = _kind(section) if section is not None else "Engine"
    return f"'{key}' is not a key of {kind}; expected one of {', '.join(_KEYS[kind])}"
