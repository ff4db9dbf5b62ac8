"""Read a MATLAB Fuzzy Inference System (.fis) into an :class:`~.records.EngineDef`.

``[System]`` gives the norms and the defuzzifier of every output; ``[InputN]``/``[OutputN]``
the variables; ``[Rules]`` one rule a line as term codes: ``1 -2, 3 (0.5) : 1`` is
``if in1 is t1 and in2 is not t2 then out1 is t3 with 0.5`` (0 = not used, negative = ``not``;
1 = and, 2 = or).  Membership functions take MATLAB's parameter order (``gaussmf [sigma c]``,
``gbellmf [a b c]`` = width, slope, centre, ``sigmf [a c]`` = slope, inflection).

Three dialects, each read as its tool evaluates it (docs/interop.md lists the differences):
``matlab`` (MATLAB's evalfis: a centroid over 101 points, ends included; Sugeno rules summed;
the midpoint of the range when no rule fires; only MATLAB's built-in methods and MFs: any
other name is a custom function), ``octave`` (Octave's fuzzy-logic-toolkit: the trapezoidal
centroid of its defuzz.m, AggMethod merging Sugeno rules, a code's fraction as the exponent
of its hedge, its extra norms) and ``fuzzylite`` (fuzzylite's FisImporter: centroid on 1000
midpoints, fractions .01 seldom, .05 somewhat, .2 very, .3 extremely, .4 very very).  Names
that are not identifiers (``'Food-Quality'``) are mapped by :func:`identifiers`, the original
kept as the ``label``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from lark import Token, Tree

from ..dsl.statements import power_hedge
from ..dsl.words import KEYWORDS, is_name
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

MF_CLASSES = {"trimf": "Triangle", "trapmf": "Trapezoid", "gaussmf": "Gaussian",
            "gbellmf": "Bell", "sigmf": "Sigmoid", "rampmf": "Ramp", "rectmf": "Rectangle",
            "constant": "Constant", "linear": "Linear", "discretemf": "Discrete",
            "binarymf": "Binary", "concavemf": "Concave", "cosinemf": "Cosine",
            "gauss2mf": "GaussianProduct", "pimf": "PiShape", "smf": "SShape", "zmf": "ZShape",
            "dsigmf": "SigmoidDifference", "psigmf": "SigmoidProduct", "spikemf": "Spike",
            "function": "Function", "linsmf": "Ramp", "linzmf": "Ramp"}
MF_ORDER = {"linzmf": (1, 0), "gaussmf": (1, 0), "gbellmf": (2, 0, 1), "sigmf": (1, 0),
          "gauss2mf": (1, 0, 3, 2), "dsigmf": (1, 0, 2, 3), "psigmf": (1, 0, 2, 3)}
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
_OCTAVE_NORMS = {"min": "Minimum", "max": "Maximum", "prod": "AlgebraicProduct",
                 "algebraic_product": "AlgebraicProduct", "sum": "UnboundedSum",
                 "algebraic_sum": "AlgebraicSum", "bounded_difference": "BoundedDifference",
                 "bounded_sum": "BoundedSum", "einstein_product": "EinsteinProduct",
                 "einstein_sum": "EinsteinSum", "hamacher_product": "HamacherProduct",
                 "hamacher_sum": "HamacherSum"}
"""The toolkit's norms (eval_firing_strength.m and its *_product.m, *_sum.m files)."""
_DRASTIC = ("the toolkit's {} of more than two degrees (drastic_product.m, drastic_sum.m: "
            "the least or the greatest of them all, not the pairwise norm)")
_MATLAB_MFS = ("trimf", "trapmf", "gaussmf", "gauss2mf", "gbellmf", "sigmf", "dsigmf", "psigmf",
               "pimf", "smf", "zmf", "constant", "linear")


@dataclass(frozen=True)
class Dialect:
    """What one tool accepts and how it evaluates: per [System] key, the names it knows
    (FIS name → fuzzylite class); its MF types; ``points`` sampled by integral defuzzifiers
    (None: fuzzylite's midpoints); hedges as ``fuzzylite`` codes, ``octave`` exponents or
    none; whether AggMethod merges Sugeno rules; the output when no rule fires."""

    name: str
    methods: dict[str, dict[str, str]]
    refused: dict[str, str]
    mfs: tuple[str, ...]
    points: int | None
    hedges: str
    sugeno_aggregation: bool

    def no_fire(self, method: str, low: float, high: float) -> float:
        """The output of ``method`` when no rule fires: MATLAB's evalfis gives the range's
        midpoint; Octave's defuzz.m 0/0 (centroid), the mean, the least or the largest of the
        whole range (mom, som, lom: the maximum 0 is everywhere); its Sugeno evalfis stops
        with an error (aggregate_output_sugeno.m leaves nothing to index): NaN here."""
        if self.name == "matlab":
            return (low + high) / 2.0
        if self.name == "octave":
            return {"MeanOfMaximum": (low + high) / 2.0, "SmallestOfMaximum": low,
                    "LargestOfMaximum": high}.get(method, math.nan)
        return math.nan


_MATLAB_DEFUZZ = {"centroid": "Centroid", "mom": "MeanOfMaximum", "wtaver": "WeightedAverage",
                  "wtsum": "WeightedSum"}
DIALECTS = {
    "matlab": Dialect("matlab", {
        "AndMethod": {"min": "Minimum", "prod": "AlgebraicProduct"},
        "OrMethod": {"max": "Maximum", "probor": "AlgebraicSum"},
        "ImpMethod": {"min": "Minimum", "prod": "AlgebraicProduct"},
        "AggMethod": {"max": "Maximum", "sum": "UnboundedSum", "probor": "AlgebraicSum"},
        "DefuzzMethod": _MATLAB_DEFUZZ},
        {"bisector": "MATLAB's bisector", "som": "MATLAB's som (the smallest magnitude among "
         "the maxima)", "lom": "MATLAB's lom (the largest magnitude among the maxima)"},
        (*_MATLAB_MFS, "linsmf", "linzmf"), 101, "none", False),
    "octave": Dialect("octave", {
        "AndMethod": _OCTAVE_NORMS, "OrMethod": _OCTAVE_NORMS, "ImpMethod": _OCTAVE_NORMS,
        "AggMethod": _OCTAVE_NORMS,
        "DefuzzMethod": {**_MATLAB_DEFUZZ, "centroid": "TrapezoidalCentroid",
                         "som": "SmallestOfMaximum", "lom": "LargestOfMaximum"}},
        {"bisector": "the toolkit's bisector (defuzz.m returns a sample's index, not a point "
         "of the range)", "drastic_product": _DRASTIC.format("drastic_product"),
         "drastic_sum": _DRASTIC.format("drastic_sum")}, _MATLAB_MFS, 101, "octave", True),
    "fuzzylite": Dialect("fuzzylite", {
        "AndMethod": _TNORMS, "OrMethod": _SNORMS, "ImpMethod": _TNORMS, "AggMethod": _SNORMS,
        "DefuzzMethod": _METHODS}, {}, tuple(MF_CLASSES), None, "fuzzylite", False),
}
"""The dialects by name: ``matlab`` (the default), ``octave``, ``fuzzylite``."""

_HEDGES = {0.0: (), 0.01: ("seldom",), 0.05: ("somewhat",), 0.2: ("very",),
           0.3: ("extremely",), 0.4: ("very", "very")}
_NOT_YET = {0.99: "any"}
_WORDS = {"NAME": "a key", "STRING": "a quoted string", "NUMBER": "a number",
          "EQUAL": "'='", "LSQB": "'['", "RSQB": "']'", "COLON": "':'", "COMMA": "','",
          "LPAR": "'('", "RPAR": "')'"}
_SYSTEM = {"AndMethod": "conjunction", "OrMethod": "disjunction", "ImpMethod": "implication"}
_SYSTEM_KEYS = ("Name", "Type", "Version", "NumInputs", "NumOutputs", "NumRules", "AndMethod",
                "OrMethod", "ImpMethod", "AggMethod", "DefuzzMethod")


def read_fis(text: str, file: str, dialect: str = "matlab") -> EngineDef:
    """The engine described by the FIS ``text`` as the tool ``dialect`` (a key of
    :data:`DIALECTS`) reads it; problems are in ``engine.diagnostics``."""
    lines = [line.rstrip("\r") for line in text.split("\n")]
    tool = DIALECTS[dialect]
    engine = EngineDef("", file, "fis", lines=lines, points=tool.points,
                       cascade=tool.hedges == "fuzzylite")
    block = BlockDef("", Location(file, 1, 1))
    engine.blocks.append(block)
    reader = _Reader(engine, block, tool)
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

    def __init__(self, engine: EngineDef, block: BlockDef, tool: Dialect) -> None:
        self.engine = engine
        self.block = block
        self.tool = tool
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
        if kind not in self.tool.mfs and kind in MF_CLASSES:
            self.engine.report(self.at(tokens[2]), UNSUPPORTED, f"'{kind}' is not a "
                               f"{self.tool.name} membership function: {self.hint()}")
        elif kind not in self.tool.mfs:
            self.engine.report(self.at(tokens[2]), UNSUPPORTED, f"custom membership function "
                               f"'{kind}' (a function of that name on the {self.tool.name} "
                               "path) is not supported")
        order = MF_ORDER.get(kind)
        if order and len(args) >= len(order):
            args = [args[i] for i in order] + args[len(order):]
        return TermDef(name, MF_CLASSES.get(kind, kind), tuple(args), self.at(tokens[1]), notes)

    def hint(self) -> str:
        """Where a name the dialect lacks may come from."""
        others = [name for name in DIALECTS if name != self.tool.name]
        return f"import with dialect {' or '.join(others)} if the file comes from there"

    def method(self, key: str) -> str:
        """The fuzzylite class of [System] ``key`` in this dialect (reporting a name it lacks)."""
        value, where = self.system[key]
        table = self.tool.methods[key]
        if value in table:
            return table[value]
        if value in self.tool.refused:
            self.engine.report(where, UNSUPPORTED, f"{self.tool.refused[value]} is not "
                               "supported yet")
        elif self.tool.name == "fuzzylite":
            return value  # convert reports the unknown name, as for FLL
        elif any(value in d.methods[key] for d in DIALECTS.values()):
            self.engine.report(where, UNSUPPORTED, f"{key} '{value}' is not a {self.tool.name} "
                               f"method: {self.hint()}")
        else:
            self.engine.report(where, UNSUPPORTED, f"custom {key} '{value}' (a function of that "
                               f"name on the {self.tool.name} path) is not supported")
        return next(iter(table.values()))  # reported: no ruleset, and no knock-on errors

    def outputs(self) -> None:
        """Every output's aggregation, defuzzifier and value when no rule fires."""
        system = self.system
        aggregation = self.method("AggMethod") if "AggMethod" in system else None
        defuzzifier = self.method("DefuzzMethod") if "DefuzzMethod" in system else None
        if system.get("Type", ("",))[0] == "sugeno" and not self.tool.sugeno_aggregation:
            aggregation = "UnboundedSum"  # MATLAB sums the rules of a Sugeno output
        for output in self.engine.outputs:
            low, high = output.universe or (math.nan, math.nan)
            for key, attribute, value in (("AggMethod", "aggregation", aggregation),
                                          ("DefuzzMethod", "defuzzifier", defuzzifier)):
                if value is not None:
                    setattr(output, attribute, value)
                    output.where[attribute] = system[key][1]
            if defuzzifier is not None:
                output.default = self.tool.no_fire(defuzzifier, low, high)

    def finish(self) -> None:
        """Apply [System] to the rule block and the outputs, map the names, write the rules."""
        engine, block, system = self.engine, self.block, self.system
        engine.name = system.get("Name", ("", block.loc))[0]
        if engine.name and not is_name(engine.name):
            block.name = identifiers([engine.name])[0]
        for key, attribute in _SYSTEM.items():
            if key in system:
                setattr(block, attribute, self.method(key))
                block.where[attribute] = system[key][1]
        self.outputs()
        _rename(engine.inputs + engine.outputs)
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
        sugeno = self.system.get("Type", ("",))[0] == "sugeno"
        premise = [self.atom(v, c, None) for v, c in zip(engine.inputs, codes[:count],
                                                         strict=True) if float(c)]
        conclusion = [self.atom(v, c, sugeno) for v, c in zip(engine.outputs, codes[count:],
                                                             strict=True) if float(c)]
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

    def atom(self, variable: VariableDef, code: Token, sugeno: bool | None) -> str | None:
        """``name is [not] [hedges] term`` for a term code, or None after reporting it
        (``sugeno``: None in a premise, else whether the conclusion is a Sugeno one)."""
        value = float(code)
        index, fraction = int(abs(value)) - 1, round(math.fmod(abs(value), 1.0), 6)
        where = self.at(code)
        if self.tool.hedges != "fuzzylite" and not 0 <= index < len(variable.terms):
            self.engine.report(where, REFERENCE, f"code {code} names no term of "
                               f"'{variable.label or variable.name}' (1 to "
                               f"{len(variable.terms)})")
            return None
        if self.tool.hedges != "fuzzylite":
            hedges = self.octave_hedges(value, fraction, sugeno, where)
            if hedges is None:
                return None
            return " ".join((variable.name, "is", *hedges, variable.terms[index].name))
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


    def octave_hedges(self, value: float, fraction: float, sugeno: bool | None,
                      where: Location) -> tuple[str, ...] | None:
        """The DSL hedges of a code's sign and fraction, or None after refusing them.

        MATLAB codes are whole numbers.  The toolkit (get_mf_index_and_hedge.m) reads the
        fraction as the exponent h of :func:`octave_exponent`, a membership to the power h then
        ``not`` (evalmf_private.m): the powers 2^k are very (k > 0) and somewhat (k < 0), the
        others the power hedge ``^h``.  A Sugeno conclusion raises the rule's degree to 1/h
        (eval_rules_sugeno.m), which our consequent hedges do; a Mamdani one hedges the output
        set, which they do not.
        """
        negated = value < 0
        if self.tool.hedges == "none" and fraction:
            self.engine.report(where, UNSUPPORTED, f"code {value:g}: MATLAB's codes are whole "
                               f"numbers (a fraction is a hedge): {self.hint()}")
            return None
        exponent = octave_exponent(abs(value))
        if sugeno is not None and negated:
            self.engine.report(where, UNSUPPORTED, f"code {value:g}: a negated output (the "
                               "complement of its set or degree) is not supported yet")
            return None
        if sugeno is False and exponent not in (0.0, 1.0):
            self.engine.report(where, UNSUPPORTED, f"code {value:g}: an Octave hedge of a "
                               "Mamdani output set (its membership to the power "
                               f"{exponent:g}) is not supported yet")
            return None
        power = 1.0 if not exponent else 1.0 / exponent if sugeno else exponent
        twos = round(math.log2(power))
        if 2.0 ** twos != power:
            return ("not",) * negated + (power_hedge(power),)
        return ("not",) * negated + ("very" if twos > 0 else "somewhat",) * abs(twos)


def octave_exponent(code: float) -> float:
    """The toolkit's hedge exponent h of a code >= 0: round(100 (code - fix(code))) / 10, the
    round half away from zero (get_mf_index_and_hedge.m); 0 is no hedge."""
    hundredths = 100.0 * (code - math.trunc(code))
    whole = math.floor(hundredths)
    return (whole + (hundredths - whole >= 0.5)) / 10


def identifiers(names: list[str], taken: tuple[str, ...] = ()) -> list[str]:
    """The DSL names for ``names`` (MATLAB's: any text), one to one and in order.

    A name that is already a DSL name stays; otherwise each run of characters other than
    letters, digits and '_' becomes one '_', a leading digit gets a '_' before it, a reserved
    word (``if``, ``very``...) a '_' after it; a name then equal to one before it (or to any
    kept name, or ``taken``) gets ``_2``, ``_3``... so that no two collide.
    """
    used = {*taken, *(name for name in names if is_name(name))}
    out: list[str] = []
    for name in names:
        if is_name(name):
            out.append(name)
            continue
        base = re.sub(r"[^A-Za-z0-9_]+", "_", name) or "_"
        base = f"_{base}" if base[0].isdigit() else base
        base = f"{base}_" if base in KEYWORDS else base
        mapped, count = base, 1
        while mapped in used:
            count += 1
            mapped = f"{base}_{count}"
        used.add(mapped)
        out.append(mapped)
    return out


def _rename(variables: list[VariableDef]) -> None:
    """Give variables (engine-wide) and terms (per variable) DSL names, keeping each
    original that changes as its ``label``."""
    for variable, name in zip(variables, identifiers([v.name for v in variables]), strict=True):
        variable.label, variable.name = ("" if name == variable.name else variable.name), name
        for term, term_name in zip(variable.terms, identifiers([t.name for t in variable.terms]),
                                   strict=True):
            term.label, term.name = ("" if term_name == term.name else term.name), term_name


def _unquoted(token: Token) -> str:
    return str(token)[1:-1] if str(token).startswith("'") else str(token)
