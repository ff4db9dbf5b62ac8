"""Read IEC 61131-7 FCL into an :class:`~fuzzyengine.interop.records.EngineDef`.

Accepts the standard (``TERM x := (0, 0) (5, 1) (10, 0);`` points, singletons, ``ACCU`` in the
RULEBLOCK, upper-case rule keywords) and fuzzylite's exports (``TERM x := Triangle 0 5 10;``,
lower-case rules without ``;``).  Keywords go to fuzzylite's names (``PROD`` →
``AlgebraicProduct``, ``COG`` → ``Centroid``...) so one converter serves FLL and FCL.  FCL
cannot record an integral defuzzifier's resolution: the import option gives it.
"""

from __future__ import annotations

import re

from lark import Token, Tree

from ..errors import Location
from .records import (
    INVALID,
    REFERENCE,
    SYNTAX,
    UNSUPPORTED,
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

TNORMS = {"MIN": "Minimum", "PROD": "AlgebraicProduct", "BDIF": "BoundedDifference",
          "DPROD": "DrasticProduct", "EPROD": "EinsteinProduct", "HPROD": "HamacherProduct",
          "NMIN": "NilpotentMinimum"}
SNORMS = {"MAX": "Maximum", "ASUM": "AlgebraicSum", "BSUM": "BoundedSum",
          "NSUM": "NormalizedSum", "DSUM": "DrasticSum", "ESUM": "EinsteinSum",
          "HSUM": "HamacherSum", "NMAX": "NilpotentMaximum"}
METHODS = {"COG": "Centroid", "COA": "Bisector", "LM": "SmallestOfMaximum",
           "RM": "LargestOfMaximum", "MM": "MeanOfMaximum", "COGS": "WeightedAverage",
           "COGSS": "WeightedSum"}
_WORDS = {"NAME": "a name", "NUMBER": "a number", "TEXT": "a value", "COLON": "':'",
          "SEMICOLON": "';'", "LPAR": "'('", "RPAR": "')'", "COMMA": "','", "VBAR": "'|'",
          "OPEN": "a block", "CLOSE": "END_...", "RULE": "RULE", "TERM": "TERM"}
_PLACES = {"declaration": ("VAR_INPUT", "VAR_OUTPUT"), "range": ("FUZZIFY", "DEFUZZIFY"),
           "singleton": ("FUZZIFY", "DEFUZZIFY"), "points": ("FUZZIFY", "DEFUZZIFY"),
           "typed": ("FUZZIFY", "DEFUZZIFY"), "default": ("DEFUZZIFY",),
           "lock": ("DEFUZZIFY",), "rule": ("RULEBLOCK",)}
_SETTINGS = {"METHOD": ("DEFUZZIFY",), "ACCU": ("DEFUZZIFY", "RULEBLOCK"),
             "AND": ("RULEBLOCK",), "OR": ("RULEBLOCK",), "ACT": ("RULEBLOCK",),
             "ENABLED": ("FUZZIFY", "DEFUZZIFY", "RULEBLOCK")}
_COMMENT = re.compile(r"\(\*.*?\*\)|//[^\n]*|#[^\n]*", re.DOTALL)
_KEYWORDS = re.compile(r"\b(IF|THEN|IS|AND|OR|NOT|WITH|VERY|SOMEWHAT|EXTREMELY|SELDOM)\b")


def read_fcl(text: str, file: str) -> EngineDef:
    """The engine described by the FCL ``text`` (problems are in ``engine.diagnostics``)."""
    lines = [line.rstrip("\r") for line in text.split("\n")]
    engine = EngineDef("", file, "fcl", lines=lines)
    reader = _Reader(engine)
    code, comments = _without_comments("\n".join(lines))
    for number, (line, notes) in enumerate(zip(code, comments, strict=True), start=1):
        if not line.strip() or line.lstrip().startswith("%"):
            reader.pending.extend(notes)
            continue
        tree = parse_line(engine, "fcl", number, line, _WORDS)
        if tree is None:
            continue
        reader.number = number
        note = Notes(reader.pending, " ".join(notes) or None)
        reader.pending = []
        for statement in tree.children:
            if isinstance(statement, Tree):
                reader.statement(statement, note)
                note = Notes()
    if reader.block:
        engine.report(Location(file, len(lines), 1), SYNTAX, f"{_closer(reader.block)} expected "
                      f"before the end of the file ({reader.block} is still open)")
    return engine


def _without_comments(text: str) -> tuple[list[str], list[list[str]]]:
    """Each line with its comments blanked out (columns kept), and the comments' texts."""
    comments: list[list[str]] = [[] for _ in text.split("\n")]
    for match in _COMMENT.finditer(text):
        line = text.count("\n", 0, match.start())
        body = match.group().strip("(*)/# \t")
        if body:
            comments[line].append(" ".join(body.split()))
    blanked = _COMMENT.sub(lambda m: re.sub(r"[^\n]", " ", m.group()), text)
    return blanked.split("\n"), comments


class _Reader:
    """The state of a read: the line, the open block and its variable or rule block."""

    def __init__(self, engine: EngineDef) -> None:
        self.engine = engine
        self.number = 0
        self.block = ""
        self.target: VariableDef | BlockDef | None = None
        self.pending: list[str] = []

    def at(self, token: Token) -> Location:
        return Location(self.engine.file, self.number, token.column or 1)

    def statement(self, node: Tree[Token], notes: Notes) -> None:
        tokens = [t for t in node.children if isinstance(t, Token)]
        kind = node.data
        if kind == "open":
            self.open(tokens, notes)
        elif kind == "close":
            self.close(tokens[0])
        elif not self.allowed(kind, tokens):
            return
        elif kind == "declaration":
            self.declare(tokens, notes)
        elif kind in ("singleton", "points", "typed"):
            self.term(node, tokens, notes)
        else:
            self.entry(kind, tokens, notes)

    def allowed(self, kind: str, tokens: list[Token]) -> bool:
        """Whether the statement may appear in the open block (else report it)."""
        word = str(tokens[0]).upper()
        places = _SETTINGS[word] if kind == "setting" else _PLACES[kind]
        if self.block in places:
            return True
        where = f"inside {self.block}" if self.block else "outside a block"
        self.engine.report(self.at(tokens[0]), SYNTAX, f"'{tokens[0]}' cannot appear {where}; "
                           f"it belongs in {' or '.join(places)}")
        return False

    def open(self, tokens: list[Token], notes: Notes) -> None:
        word, name = str(tokens[0]).upper(), str(tokens[1]) if len(tokens) > 1 else ""
        engine, where = self.engine, self.at(tokens[-1])
        if word == "FUNCTION_BLOCK":
            engine.name = name
            engine.header.extend(notes.lines())
            return
        if self.block:
            engine.report(self.at(tokens[0]), SYNTAX,
                          f"{_closer(self.block)} expected before {word}")
        self.block, self.target = word, None
        if word == "RULEBLOCK":
            self.target = BlockDef(name, where, notes=notes)
            engine.blocks.append(self.target)
        elif word in ("FUZZIFY", "DEFUZZIFY"):
            variables = engine.outputs if word == "DEFUZZIFY" else engine.inputs
            self.target = next((v for v in variables if v.name == name), None)
            if self.target is None:
                engine.report(where, REFERENCE, f"{word} '{name}': no such "
                              f"{'VAR_OUTPUT' if word == 'DEFUZZIFY' else 'VAR_INPUT'} declared")
            else:
                self.target.notes.leading.extend(notes.leading)
        elif word == "OPTION":
            engine.report(where, UNSUPPORTED, "FCL OPTION blocks are not supported yet")

    def close(self, token: Token) -> None:
        word = str(token).upper()
        if word == "END_FUNCTION_BLOCK" and self.block:
            self.engine.report(self.at(token), SYNTAX,
                               f"{_closer(self.block)} expected before {word}")
        elif word != "END_FUNCTION_BLOCK" and word != _closer(self.block):
            opened = f"{self.block} is open" if self.block else "no block is open"
            self.engine.report(self.at(token), SYNTAX, f"unexpected {word}: {opened}")
        self.block, self.target = "", None

    def declare(self, tokens: list[Token], notes: Notes) -> None:
        output = self.block == "VAR_OUTPUT"
        variable = VariableDef(str(tokens[0]), output, self.at(tokens[0]), notes=notes)
        (self.engine.outputs if output else self.engine.inputs).append(variable)

    def term(self, node: Tree[Token], tokens: list[Token], notes: Notes) -> None:
        if not isinstance(self.target, VariableDef):
            return
        name, where = str(tokens[1]), self.at(tokens[1])
        args: tuple[tuple[str, Location], ...]
        if node.data == "singleton":
            kind, args = "Constant", ((str(tokens[2]), self.at(tokens[2])),)
        elif node.data == "points":
            kind = "Discrete"
            args = tuple((str(t), self.at(t)) for point in node.children
                         if isinstance(point, Tree) for t in point.children
                         if isinstance(t, Token))
        else:
            kind = str(tokens[2])
            args = split_args(str(tokens[3]), self.at(tokens[3])) if len(tokens) > 3 else ()
        self.target.terms.append(TermDef(name, kind, args, where, notes))

    def entry(self, kind: str, tokens: list[Token], notes: Notes) -> None:
        """RANGE, the settings, DEFAULT, LOCK and RULE of the open block's target."""
        target = self.target
        if target is None:
            return
        if kind == "rule" and isinstance(target, BlockDef):
            text = _KEYWORDS.sub(lambda m: m.group().lower(), str(tokens[-1]))
            target.rules.append(RuleDef(text, self.at(tokens[-1]), notes))
            return
        target.notes.leading.extend(notes.lines())
        word = str(tokens[0]).upper()
        where = self.at(tokens[1] if len(tokens) > 1 else tokens[0])
        target.where[word.lower()] = where
        if kind in ("default", "lock"):
            target.where["lock-previous"] = where
        if isinstance(target, VariableDef):
            self.variable_entry(target, kind, word, tokens, where)
        else:
            self.block_entry(target, word, tokens)

    def variable_entry(self, target: VariableDef, kind: str, word: str,
                       tokens: list[Token], where: Location) -> None:
        values = [str(t).upper() for t in tokens[1:]]
        if kind == "range":
            target.universe = (float(tokens[1]), float(tokens[2]))
        elif kind == "default":
            number = parse_number(str(tokens[1]))
            target.default = float("nan") if number is None else number
            target.lock_previous = "NC" in values
            if number is None and values[0] != "NC":
                self.engine.report(self.at(tokens[1]), INVALID,
                                   f"DEFAULT must be a number or NC; found '{tokens[1]}'")
        elif kind == "lock":
            target.lock_previous = "PREVIOUS" in values
            target.lock_range = "RANGE" in values
            target.where["lock-range"] = where
        elif word == "METHOD":
            target.defuzzifier = METHODS.get(values[0], str(tokens[1]))
        elif word == "ACCU":
            target.aggregation = _norm(SNORMS, str(tokens[1]))
        else:
            target.enabled = values[0] == "TRUE"

    def block_entry(self, target: BlockDef, word: str, tokens: list[Token]) -> None:
        value = str(tokens[1])
        if word == "ENABLED":
            target.enabled = value.upper() == "TRUE"
        elif word in ("AND", "ACT"):
            setattr(target, "conjunction" if word == "AND" else "implication",
                    _norm(TNORMS, value))
        else:
            setattr(target, "disjunction" if word == "OR" else "aggregation", _norm(SNORMS, value))


def _closer(block: str) -> str:
    """The keyword that closes ``block`` (``END_VAR`` for both VAR blocks)."""
    return "END_VAR" if block.startswith("VAR_") else f"END_{block}"


def _norm(table: dict[str, str], word: str) -> str | None:
    """Fuzzylite's class name for an FCL norm keyword (``NONE`` → None; other words as given,
    as fuzzylite does, so ``UnboundedSum`` works)."""
    upper = word.upper()
    return None if upper == "NONE" else table.get(upper, word)
