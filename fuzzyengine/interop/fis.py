"""Read a MATLAB Fuzzy Inference System (.fis) into an :class:`~.records.EngineDef`.

``[System]`` gives the norms and the defuzzifier of every output; ``[InputN]``/``[OutputN]``
the variables; ``[Rules]`` one rule a line as term codes: ``1 -2.2, 3 (0.5) : 1`` is
``if in1 is t1 and in2 is not very t2 then out1 is t3 with 0.5`` (0 = not used, negative =
``not``, fraction = hedge: .01 seldom, .05 somewhat, .2 very, .3 extremely, .4 very very; 1 = and,
2 = or).  Membership functions take MATLAB's parameter order (``gaussmf [sigma c]``,
``gbellmf [a b c]`` = width, slope, centre, ``sigmf [a c]`` = slope, inflection).  Read as
fuzzylite reads it (its FisImporter), so a centroid samples fuzzylite's 1000 midpoints unless
the import option says otherwise (MATLAB itself samples 101 points, ends included) -- except
that a ``sugeno`` system ignores ``AggMethod``, as MATLAB does: its output is the weighted
average over the rules (fuzzylite would merge the rules of a term by the maximum).
"""

from __future__ import annotations

import math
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
)

_CLASSES = {"trimf": "Triangle", "trapmf": "Trapezoid", "gaussmf": "Gaussian",
            "gbellmf": "Bell", "sigmf": "Sigmoid", "rampmf": "Ramp", "rectmf": "Rectangle",
            "constant": "Constant", "linear": "Linear", "discretemf": "Discrete",
            "binarymf": "Binary", "concavemf": "Concave", "cosinemf": "Cosine",
            "gauss2mf": "GaussianProduct", "pimf": "PiShape", "smf": "SShape", "zmf": "ZShape",
            "dsigmf": "SigmoidDifference", "psigmf": "SigmoidProduct", "spikemf": "Spike",
            "function": "Function"}
_ORDER = {"gaussmf": (1, 0), "gbellmf": (2, 0, 1), "sigmf": (1, 0), "gauss2mf": (1, 0, 3, 2),
          "dsigmf": (1, 0, 2, 3), "psigmf": (1, 0, 2, 3)}
"""MATLAB's parameter order → fuzzylite's (Gaussian mean sigma, Bell centre width slope,
GaussianProduct mean_a sigma_a mean_b sigma_b, SigmoidDifference left rising falling right...)."""
_TNORMS = {"min": "Minimum", "prod": "AlgebraicProduct", "bounded_difference":
           "BoundedDifference", "drastic_product": "DrasticProduct", "einstein_product":
           "EinsteinProduct", "hamacher_product": "HamacherProduct",
           "nilpotent_minimum": "NilpotentMinimum"}
_SNORMS = {"max": "Maximum", "probor": "AlgebraicSum", "bounded_sum": "BoundedSum",
           "normalized_sum": "NormalizedSum", "drastic_sum": "DrasticSum",
           "einstein_sum": "EinsteinSum", "hamacher_sum": "HamacherSum",
           "nilpotent_maximum": "NilpotentMaximum", "sum": "UnboundedSum"}
_METHODS = {"centroid": "Centroid", "bisector": "Bisector", "lom": "LargestOfMaximum",
            "mom": "MeanOfMaximum", "som": "SmallestOfMaximum", "wtaver": "WeightedAverage",
            "wtsum": "WeightedSum"}
_HEDGES = {0.0: (), 0.01: ("seldom",), 0.05: ("somewhat",), 0.2: ("very",),
           0.3: ("extremely",), 0.4: ("very", "very")}
_NOT_YET = {0.99: "any"}
_WORDS = {"NAME": "a key", "STRING": "a quoted string", "NUMBER": "a number",
          "EQUAL": "'='", "LSQB": "'['", "RSQB": "']'", "COLON": "':'", "COMMA": "','",
          "LPAR": "'('", "RPAR": "')'"}
_SYSTEM = {"AndMethod": ("conjunction", _TNORMS), "OrMethod": ("disjunction", _SNORMS),
           "ImpMethod": ("implication", _TNORMS)}
_SYSTEM_KEYS = ("Name", "Type", "Version", "NumInputs", "NumOutputs", "NumRules", "AndMethod",
                "OrMethod", "ImpMethod", "AggMethod", "DefuzzMethod")


def read_fis(text: str, file: str) -> EngineDef:
    """The engine described by the FIS ``text`` (problems are in ``engine.diagnostics``)."""
    lines = [line.rstrip("\r") for line in text.split("\n")]
    engine = EngineDef("", file, "fis", lines=lines)
    block = BlockDef("", Location(file, 1, 1))
    engine.blocks.append(block)
    reader = _Reader(engine, block)
    for number, line in enumerate(lines, start=1):
        code, comment = _split_comment(line)
        if not code.strip():
            reader.pending += [comment] if comment else []
            continue
        tree = parse_line(engine, "fis", number, code, _WORDS)
        if tree is None:
            continue
        reader.number = number
        node = tree.children[0]
        assert isinstance(node, Tree)
        reader.line(node, Notes(reader.pending, comment or None))
        reader.pending = []
    reader.finish()
    return engine


def _split_comment(line: str) -> tuple[str, str]:
    """A line's code and comment (``#`` or ``//`` to the end; a line starting with ``%``)."""
    if line.lstrip().startswith("%"):
        return "", line.lstrip()[1:].strip()
    found = re.search(r"#|//", line)
    if not found:
        return line, ""
    return line[:found.start()], line[found.end():].strip()


class _Reader:
    """The state of a read: the section, its variable, and the system's methods."""

    def __init__(self, engine: EngineDef, block: BlockDef) -> None:
        self.engine = engine
        self.block = block
        self.number = 0
        self.section = ""
        self.variable: VariableDef | None = None
        self.system: dict[str, tuple[str, Location]] = {}
        self.rules: list[tuple[int, list[Token], Notes]] = []
        self.pending: list[str] = []

    def at(self, token: Token) -> Location:
        return Location(self.engine.file, self.number, token.column or 1)

    def line(self, node: Tree[Token], notes: Notes) -> None:
        tokens = list(node.scan_values(lambda v: isinstance(v, Token)))
        if node.data == "section":
            self.open(tokens[0], notes)
        elif node.data == "rule" and self.section == "Rules":
            self.rules.append((self.number, tokens, notes))
        elif node.data == "rule" or not self.section or self.section == "Rules":
            self.engine.report(self.at(tokens[0]), SYNTAX, "expected "
                               + ("a rule" if self.section == "Rules" else "'key=value'")
                               + f" in [{self.section or 'System'}]")
        elif self.section == "System" and str(tokens[0]) in _SYSTEM_KEYS:
            self.system[str(tokens[0])] = (_unquoted(tokens[1]), self.at(tokens[1]))
        elif self.section == "System":
            self.engine.report(self.at(tokens[0]), SYNTAX, f"unknown key '{tokens[0]}' in "
                               f"[System]; expected one of {', '.join(_SYSTEM_KEYS)}")
        else:
            self.entry(node, tokens, notes)

    def open(self, name: Token, notes: Notes) -> None:
        kind = re.sub(r"\d+\Z", "", str(name))
        if kind not in ("System", "Input", "Output", "Rules"):
            self.engine.report(self.at(name), SYNTAX, f"unknown section [{name}]; expected "
                               "[System], [InputN], [OutputN] or [Rules]")
        self.section, self.variable = kind, None
        if kind in ("Input", "Output"):
            self.variable = VariableDef("", kind == "Output", self.at(name), notes=notes)
            (self.engine.outputs if kind == "Output" else self.engine.inputs).append(self.variable)
        elif kind == "System":
            self.engine.header += notes.lines()

    def entry(self, node: Tree[Token], tokens: list[Token], notes: Notes) -> None:
        """A key of an [InputN] or [OutputN] section."""
        variable, key = self.variable, str(tokens[0])
        assert variable is not None
        where = self.at(tokens[1]) if len(tokens) > 1 else self.at(tokens[0])
        numbers = [float(t) for t in tokens[1:] if t.type == "NUMBER"]
        if key == "Name":
            variable.name, variable.loc = _unquoted(tokens[1]), where
        elif key == "Range" and len(numbers) == 2:
            variable.universe, variable.where["range"] = (numbers[0], numbers[1]), where
        elif key.startswith("MF") and any(isinstance(c, Tree) and c.data == "mf"
                                          for c in node.children):
            variable.terms.append(self.term(tokens, notes))
        elif variable.output and key in ("Default", "LockPrevious", "LockRange") and numbers:
            self.output_flag(variable, key, numbers[0], where)
        elif key == "Enabled" and numbers:
            variable.enabled = numbers[0] == 1.0
        elif key != "NumMFs":
            self.engine.report(self.at(tokens[0]), SYNTAX, f"unexpected '{key}' here")

    @staticmethod
    def output_flag(variable: VariableDef, key: str, value: float, where: Location) -> None:
        if key == "Default":
            variable.default = value
            return
        flag = "lock_previous" if key == "LockPrevious" else "lock_range"
        setattr(variable, flag, value == 1.0)
        variable.where[flag.replace("_", "-")] = where

    def term(self, tokens: list[Token], notes: Notes) -> TermDef:
        """``MFk='name':'class',[p1 p2 ...]`` in fuzzylite's class and parameter order."""
        name, kind = _unquoted(tokens[1]), _unquoted(tokens[2])
        args = [(str(t), self.at(t)) for t in tokens[3:]]
        order = _ORDER.get(kind)
        if order and len(args) >= len(order):
            args = [args[i] for i in order] + args[len(order):]
        return TermDef(name, _CLASSES.get(kind, kind), tuple(args), self.at(tokens[1]), notes)

    def finish(self) -> None:
        """Apply [System] to the rule block and the outputs, then write the rules."""
        engine, block, system = self.engine, self.block, self.system
        engine.name = system.get("Name", ("", block.loc))[0]
        for key, (attribute, table) in _SYSTEM.items():
            if key in system:
                value, where = system[key]
                setattr(block, attribute, table.get(value, value))
                block.where[attribute] = where
        sugeno = system.get("Type", ("",))[0] == "sugeno"
        for output in engine.outputs:
            for key, attribute, table in (("AggMethod", "aggregation", _SNORMS),
                                          ("DefuzzMethod", "defuzzifier", _METHODS)):
                if key in system and not (sugeno and key == "AggMethod"):
                    value, where = system[key]
                    setattr(output, attribute, table.get(value, value))
                    output.where[attribute] = where
        for number, tokens, notes in self.rules:
            self.number = number
            rule = self.rule(tokens)
            if rule is not None:
                block.rules.append(RuleDef(rule, self.at(tokens[0]), notes, synthesized=True))

    def rule(self, tokens: list[Token]) -> str | None:
        """The rule text for one line of codes, or None after reporting a bad code."""
        engine = self.engine
        count = len(engine.inputs)
        codes, weight, connector = tokens[:-2], tokens[-2], str(tokens[-1])
        if len(codes) != count + len(engine.outputs) or connector not in ("1", "2"):
            engine.report(self.at(tokens[0]), SYNTAX, f"expected {count} input and "
                          f"{len(engine.outputs)} output codes, then (weight) : 1 or 2")
            return None
        premise = [self.atom(v, c) for v, c in zip(engine.inputs, codes[:count], strict=True) if float(c)]
        conclusion = [self.atom(v, c) for v, c in zip(engine.outputs, codes[count:], strict=True) if float(c)]
        if None in premise or None in conclusion:
            return None
        if not premise or not conclusion:
            engine.report(self.at(tokens[0]), INVALID, "a rule needs an input and an output "
                          "code other than 0")
            return None
        word = " and " if connector == "1" else " or "
        with_weight = "" if float(weight) == 1.0 else f" with {float(weight)!r}"
        return (f"if {word.join(map(str, premise))} then {' and '.join(map(str, conclusion))}"
                f"{with_weight}")

    def atom(self, variable: VariableDef, code: Token) -> str | None:
        """``name is [not] [hedges] term`` for a term code, or None after reporting it."""
        value = float(code)
        index, fraction = int(abs(value)) - 1, round(math.fmod(abs(value), 1.0), 6)
        where = self.at(code)
        if fraction in _NOT_YET:
            self.engine.report(where, UNSUPPORTED,
                               f"fuzzylite hedge '{_NOT_YET[fraction]}' is not supported yet")
            return None
        if fraction not in _HEDGES or not 0 <= index < len(variable.terms):
            self.engine.report(where, REFERENCE, f"code {code} names no term of "
                               f"'{variable.name}' (1 to {len(variable.terms)}, a hedge as "
                               ".01, .05, .2, .3 or .4)")
            return None
        hedges = ("not",) * (value < 0) + _HEDGES[fraction]
        return " ".join((variable.name, "is", *hedges, variable.terms[index].name))


def _unquoted(token: Token) -> str:
    return str(token)[1:-1] if str(token).startswith("'") else str(token)
