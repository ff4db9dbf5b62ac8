"""A FuzzyLite engine (:class:`~fuzzyengine.interop.records.EngineDef`) → our ruleset document.

One behaviour per rule block, over every input of the engine (a Linear term refers to all of
them) and the outputs the block's rules conclude.  The mapping, feature by feature:

- norms by fuzzylite class name (``AlgebraicProduct`` → ``product``...); ``none`` only where
  nothing uses it (Takagi-Sugeno aggregation ``none`` is ``unbounded_sum``, the per-rule sum);
- ``Centroid [N]`` → ``centroid_midpoint`` at resolution N (1000 when not given), likewise the
  other integral defuzzifiers; ``WeightedAverage``/``WeightedSum`` → a Takagi-Sugeno behaviour;
- ``default: V`` → ``no_rule_fired: {action: default, value: V}`` (``.nan`` for nan);
- input ``lock-range: false`` → ``out_of_range: {action: evaluate}`` (fuzzylite evaluates
  inputs as they are), ``true`` → ``clamp``; output ``lock-range`` clamps the default (an
  integral defuzzifier never leaves the range);
- ``General`` activation (``threshold`` from the import options: fuzzylite C++ fires a rule
  only if its degree >= 1e-6) and ``Threshold >= t``.

Rules are parsed by our own DSL parser (:func:`fuzzyengine.dsl.parser.parse_rules`), placed in the
source file, then checked against the engine's names.  Anything else is a diagnostic naming the
feature and the line.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from ..dsl.parser import format_rule
from ..dsl.words import IDENTIFIER, KEYWORDS, is_name
from ..errors import ConfigError, Location
from ..fuzzy.shapes import SHAPES
from .records import (
    INVALID,
    REFERENCE,
    SYNTAX,
    UNSUPPORTED,
    BlockDef,
    EngineDef,
    Notes,
    RuleDef,
    VariableDef,
    parse_number,
)
from .rules import check_rule
from .terms import FLL_SHAPES, VALUE_CLASSES, convert_term
from .yamlout import comment

TNORMS = {"Minimum": "min", "AlgebraicProduct": "product",
          "BoundedDifference": "bounded_difference", "DrasticProduct": "drastic_product",
          "EinsteinProduct": "einstein_product", "HamacherProduct": "hamacher_product",
          "NilpotentMinimum": "nilpotent_minimum"}
SNORMS = {"Maximum": "max", "AlgebraicSum": "probabilistic_sum", "BoundedSum": "bounded_sum",
          "DrasticSum": "drastic_sum", "EinsteinSum": "einstein_sum",
          "HamacherSum": "hamacher_sum", "NilpotentMaximum": "nilpotent_maximum",
          "NormalizedSum": "normalized_sum", "UnboundedSum": "unbounded_sum"}
INTEGRAL = {"Centroid": "centroid_midpoint", "Bisector": "bisector",
            "MeanOfMaximum": "mean_of_maximum", "SmallestOfMaximum": "smallest_of_maximum",
            "LargestOfMaximum": "largest_of_maximum"}
WEIGHTED = {"WeightedAverage": "weighted_average", "WeightedSum": "weighted_sum"}
SAMPLED = {"Centroid": "centroid", "TrapezoidalCentroid": "centroid_trapezoidal",
           "Bisector": "bisector", "MeanOfMaximum": "mean_of_maximum",
           "SmallestOfMaximum": "smallest_of_maximum", "LargestOfMaximum": "largest_of_maximum"}
"""Integral defuzzifiers on ``linspace(low, high, points)`` (an engine with ``points``: FIS)."""

Mapping = dict[str, Any]
Path = tuple[str, ...]


@dataclass(frozen=True)
class ImportOptions:
    """Choices the source file cannot make for us.

    ``activation_threshold``: fire a rule only when its degree is at least this (fuzzylite C++
    uses 1e-6; pyfuzzylite 0).  ``resolution``: the integral defuzzifiers' resolution when the
    file gives none (fuzzylite's default 1000; FCL never records it).
    """

    activation_threshold: float = 0.0
    resolution: int = 1000


def to_document(engine: EngineDef, options: ImportOptions) -> tuple[Mapping, dict[Path, Notes]]:
    """The ruleset document (plain data) for ``engine`` and the comments to place in it.

    Raises ConfigError with every problem found, the reader's included (after a syntax error,
    only the reader's: the rest would be knock-on errors of the lines it could not read).
    """
    converter = _Converter(engine, options)
    syntax_errors = any(d.code == SYNTAX for d in engine.diagnostics)
    document = {} if syntax_errors else converter.document()  # no knock-on errors
    if engine.diagnostics:
        raise ConfigError(sorted(engine.diagnostics,
                                 key=lambda d: (d.location.line, d.location.column)))
    return document, converter.notes


class _Converter:
    def __init__(self, engine: EngineDef, options: ImportOptions) -> None:
        self.engine = engine
        self.options = options
        self.notes: dict[Path, Notes] = {(): Notes(list(engine.header))}
        self.placed: set[str] = set()
        self.input_names = [v.name for v in engine.inputs]

    def document(self) -> Mapping:
        engine = self.engine
        self.check_names()
        variables = {v.name: self.variable(v) for v in (*engine.inputs, *engine.outputs)}
        outputs = self.assign_outputs()
        behaviours: Mapping = {}
        for index, block in enumerate(engine.blocks):
            name = self.behaviour_name(block, index)
            if name in behaviours:
                engine.report(block.loc, REFERENCE, f"'{name}' is declared twice as a rule block")
            path = ("behaviours", name)
            behaviours[name] = self.behaviour(block, outputs[index], variables, path)
        if not engine.blocks:
            engine.report(Location(engine.file, 1, 1), INVALID, "the engine has no rule block")
        document: Mapping = {"kind": "ruleset", "name": engine.name or _stem(engine.file)}
        if engine.description:
            document["description"] = engine.description
        document["behaviours"] = behaviours
        return document

    def check_names(self) -> None:
        """Variables unique engine-wide, terms unique per variable, every name a DSL name."""
        seen: set[str] = set()
        for variable in (*self.engine.inputs, *self.engine.outputs):
            self.check_name(variable.name, variable.loc, seen, "variable")
            terms: set[str] = set()
            for term in variable.terms:
                self.check_name(term.name, term.loc, terms, f"term of '{variable.name}'")

    def check_name(self, name: str, where: Location, seen: set[str], what: str) -> None:
        if name in seen:
            self.engine.report(where, REFERENCE, f"'{name}' is declared twice as a {what}")
        elif not is_name(name):
            self.engine.report(where, INVALID, f"'{name}' cannot be a {what.split(' ')[0]} name: "
                               "names are letters, digits and '_' and not a rule keyword "
                               f"({', '.join(KEYWORDS)})")
        seen.add(name)

    def variable(self, variable: VariableDef) -> Mapping:
        """A variable's mapping (outputs get their defuzzifier and no-fire policy later)."""
        report = self.engine.report
        if not variable.enabled:
            report(variable.where.get("enabled", variable.loc), UNSUPPORTED,
                   "disabled variables ('enabled: false') are not supported yet")
        mapping: Mapping = {"label": variable.label} if variable.label else {}
        if variable.description:
            mapping["description"] = variable.description
        low, high = variable.universe or (math.nan, math.nan)
        if variable.universe is None and "range" not in variable.where:
            report(variable.loc, INVALID, f"variable '{variable.name}' has no range")
        elif variable.universe and not (math.isfinite(low) and math.isfinite(high) and low < high):
            report(variable.where["range"], INVALID,
                   f"a range must be finite with low < high; found {low:g} {high:g}")
        mapping["universe"] = [low, high]
        if not variable.terms and variable.output:
            report(variable.loc, INVALID, f"output '{variable.name}' has no terms")
        terms = {t.name: convert_term(self.engine, t, self.input_names) for t in variable.terms}
        labels = {t.name: {"label": t.label} for t in variable.terms if t.label}
        mapping["terms"] = {name: {**labels.get(name, {}), **term} for name, term in terms.items()
                            if term is not None}
        return mapping

    def assign_outputs(self) -> list[list[VariableDef]]:
        """The outputs each block concludes (engine order); unconcluded ones go to the first."""
        concluded: dict[str, int] = {}
        per_block: list[list[VariableDef]] = [[] for _ in self.engine.blocks]
        for index, block in enumerate(self.engine.blocks):
            names = {word for rule in block.rules for word in _consequent_names(rule.text)}
            for output in self.engine.outputs:
                if output.name not in names:
                    continue
                if output.name in concluded:
                    self.engine.report(block.loc, UNSUPPORTED,
                                       f"output '{output.name}' concluded by two rule blocks is "
                                       "not supported yet")
                concluded.setdefault(output.name, index)
                per_block[index].append(output)
        if per_block:
            per_block[0].extend(v for v in self.engine.outputs if v.name not in concluded)
        return per_block

    def behaviour_name(self, block: BlockDef, index: int) -> str:
        if block.name and IDENTIFIER.match(block.name):
            return block.name
        if block.name:
            self.engine.report(block.loc, INVALID, f"'{block.name}' cannot be a behaviour name")
        base = re.sub(r"\W", "", self.engine.name) or "engine"
        base = base if IDENTIFIER.match(base) else f"_{base}"
        return base if len(self.engine.blocks) == 1 else f"{base}_{index + 1}"

    def behaviour(self, block: BlockDef, outputs: list[VariableDef], variables: Mapping,
                  path: Path) -> Mapping:
        kind = self.kind(block, outputs)
        mapping: Mapping = {}
        if block.description:
            mapping["description"] = block.description
        mapping["kind"] = kind
        mapping["inputs"] = {v.name: variables[v.name] for v in self.engine.inputs}
        mapping["outputs"] = {v.name: {**variables[v.name], **self.output(v, kind)}
                              for v in outputs}
        rules = [self.rule(rule, block) for rule in block.rules]
        mapping["operators"] = self.operators(block, outputs, kind)
        mapping["out_of_range"] = self.out_of_range(block)
        mapping["rules"] = _rules_text(block.rules, rules)
        self.place_notes(block, outputs, path)
        return mapping

    def kind(self, block: BlockDef, outputs: list[VariableDef]) -> str:
        """takagi_sugeno if the block's outputs are defuzzified by weights, else mamdani
        (Tsukamoto outputs, weighted membership terms, are mamdani)."""
        weighted = [v.name for v in outputs if v.defuzzifier in WEIGHTED]
        if weighted and len(weighted) < len(outputs):
            self.engine.report(block.loc, UNSUPPORTED, "a rule block whose outputs mix weighted "
                               f"({', '.join(weighted)}) and integral defuzzifiers is not "
                               "supported yet")
        tsukamoto = bool(outputs) and all(_tsukamoto(v) for v in outputs)
        kind = "takagi_sugeno" if weighted and not tsukamoto else "mamdani"
        for variable in outputs:
            if tsukamoto and variable.defuzzifier != "WeightedAverage":
                self.engine.report(variable.where.get("defuzzifier", variable.loc), UNSUPPORTED,
                                   f"{variable.defuzzifier} of monotonic terms (Tsukamoto) is not "
                                   "supported yet; WeightedAverage is")
            if tsukamoto:
                for term in variable.terms:
                    if not _monotonic(term.kind):
                        self.engine.report(term.loc, UNSUPPORTED, self.kind_problem(term.kind,
                                                                                    "tsukamoto"))
                continue
            for term in variable.terms:
                if (term.kind in VALUE_CLASSES) != (kind == "takagi_sugeno"):
                    self.engine.report(term.loc, UNSUPPORTED, self.kind_problem(term.kind, kind))
        return kind

    @staticmethod
    def kind_problem(term_kind: str, kind: str) -> str:
        if kind == "tsukamoto":
            return (f"a '{term_kind}' output term under a weighted defuzzifier (Tsukamoto, which "
                    "needs monotonic terms, or the term's membership of the degree) is not "
                    "supported yet")
        if kind == "takagi_sugeno":
            return (f"a '{term_kind}' output term beside Takagi-Sugeno values (Constant, "
                    "Linear) under a weighted defuzzifier is not supported yet")
        return f"a '{term_kind}' output term needs a weighted defuzzifier (WeightedAverage)"

    def output(self, variable: VariableDef, kind: str) -> Mapping:
        """The defuzzifier and no-fire policy of an output."""
        report, where = self.engine.report, variable.where
        default = variable.default
        if variable.lock_previous:
            report(where.get("lock-previous", variable.loc), UNSUPPORTED,
                   "'lock-previous: true' (an output keeping its last value) is not supported yet")
        if variable.lock_range and variable.defuzzifier in WEIGHTED:
            report(where.get("lock-range", variable.loc), UNSUPPORTED,
                   "'lock-range: true' on a weighted output (clamping the output) is not "
                   "supported yet")
        elif variable.lock_range and variable.universe and not math.isnan(default):
            default = min(max(default, variable.universe[0]), variable.universe[1])
        return {"defuzzifier": self.defuzzifier(variable, kind),
                "no_rule_fired": {"action": "default", "value": default}}

    def defuzzifier(self, variable: VariableDef, kind: str) -> Mapping:
        name, args = variable.defuzzifier, variable.defuzzifier_args
        where = variable.where.get("defuzzifier", variable.loc)
        if name in SAMPLED and self.engine.points is not None:
            return {"method": SAMPLED[name], "points": self.engine.points}
        if name in INTEGRAL:
            resolution = parse_number(args[0]) if args else self.options.resolution
            if len(args) > 1 or resolution is None or resolution < 1 or resolution % 1:
                self.engine.report(where, INVALID, f"{name} takes one resolution, a positive "
                                   f"integer; found '{' '.join(args)}'")
                resolution = self.options.resolution
            return {"method": INTEGRAL[name], "resolution": int(resolution)}
        if name in WEIGHTED and kind == "mamdani":  # Tsukamoto (see kind())
            if args and args[0] not in ("Tsukamoto", "Automatic"):
                self.engine.report(where, UNSUPPORTED, f"{name} of type '{args[0]}' over "
                                   "monotonic terms is not supported yet")
            return {"method": "tsukamoto"}
        if name in WEIGHTED:
            if args and args[0] not in ("TakagiSugeno", "Automatic"):
                self.engine.report(where, UNSUPPORTED,
                                   f"{name} of type '{args[0]}' is not supported yet")
            return {"method": WEIGHTED[name]}
        known = ", ".join((*INTEGRAL, *WEIGHTED))
        self.engine.report(where, INVALID if name else UNSUPPORTED,
                           f"unknown defuzzifier '{name}'; expected one of {known}" if name else
                           f"output '{variable.name}' has no defuzzifier")
        return {"method": "centroid_midpoint" if kind == "mamdani" else "weighted_average"}

    def operators(self, block: BlockDef, outputs: list[VariableDef], kind: str) -> Mapping:
        operators: Mapping = {}
        for key, table in (("conjunction", TNORMS), ("disjunction", SNORMS),
                           ("implication", TNORMS)):
            name = getattr(block, key)
            if name is not None:
                operators[key] = self.norm(name, table, block.where.get(key, block.loc), key)
        weighs = kind == "takagi_sugeno" or any(v.defuzzifier in WEIGHTED for v in outputs)
        aggregation = self.aggregation(block, outputs, weighs)
        if aggregation is not None:
            operators["aggregation"] = aggregation
        if weighs:
            operators.pop("implication", None)  # unused: the degree weighs the value
        elif block.implication is None and block.rules:
            self.engine.report(block.loc, INVALID, "a Mamdani rule block needs an implication; "
                               "found none")
        threshold = self.threshold(block)
        if threshold > 0.0:
            operators["activation_threshold"] = threshold
        return operators

    def norm(self, name: str, table: dict[str, str], where: Location, key: str) -> str:
        if name in table:
            return table[name]
        self.engine.report(where, INVALID, f"the {key} must be one of {', '.join(table)}; "
                           f"found '{name}'")
        return next(iter(table.values()))

    def aggregation(self, block: BlockDef, outputs: list[VariableDef], weighs: bool
                    ) -> str | None:
        names = {block.aggregation} if block.aggregation else {v.aggregation for v in outputs}
        where = block.where.get("aggregation", block.loc)
        if len(names) > 1:
            self.engine.report(where, UNSUPPORTED, "outputs of one rule block with different "
                               f"aggregations ({', '.join(sorted(map(str, names)))}) are not "
                               "supported yet")
        name = next(iter(names), None)
        if name is None and weighs:
            return "unbounded_sum"  # pyfuzzylite sums a term's activations when none is given
        if name is None:
            if outputs and block.rules:
                self.engine.report(where, INVALID, "a Mamdani output needs an aggregation; "
                                   "found none")
            return None
        return self.norm(name, SNORMS, outputs[0].where.get("aggregation", where)
                         if outputs else where, "aggregation")

    def threshold(self, block: BlockDef) -> float:
        where = block.where.get("activation", block.loc)
        args = block.activation_args
        if block.activation == "General" and not args:
            return self.options.activation_threshold
        if block.activation == "Threshold" and len(args) == 2 and args[0] in (">=", ">"):
            value = parse_number(args[1])
            if value is not None and 0.0 <= value <= 1.0 and (args[0] == ">=" or value == 0.0):
                return max(value, self.options.activation_threshold)
        self.engine.report(where, UNSUPPORTED, f"fuzzylite activation "
                           f"'{' '.join([str(block.activation), *args])}' is not supported yet")
        return 0.0

    def out_of_range(self, block: BlockDef) -> Mapping:
        locks = {v.lock_range for v in self.engine.inputs}
        if len(locks) > 1:
            self.engine.report(block.loc, UNSUPPORTED, "inputs with different 'lock-range' "
                               "settings in one engine are not supported yet")
        return {"action": "clamp" if True in locks and len(locks) == 1 else "evaluate"}

    def rule(self, rule: RuleDef, block: BlockDef) -> str | None:
        """The rule as our DSL text, or None after reporting why it cannot be imported."""
        parsed = check_rule(self.engine, rule, block)
        return format_rule(parsed) if parsed is not None else None

    def place_notes(self, block: BlockDef, outputs: list[VariableDef], path: Path) -> None:
        """Comments of the block, and of its variables the first time they are written."""
        self.notes[path] = block.notes
        for group, variables in (("inputs", self.engine.inputs), ("outputs", outputs)):
            for variable in variables:
                if variable.name in self.placed:
                    continue
                self.placed.add(variable.name)
                where = (*path, group, variable.name)
                self.notes[where] = variable.notes
                for term in variable.terms:
                    self.notes[(*where, "terms", term.name)] = term.notes


def _monotonic(term_kind: str) -> bool:
    """Whether the fuzzylite class ``term_kind`` is a shape Tsukamoto can invert."""
    shape = FLL_SHAPES.get(term_kind, ("", ""))[0]
    return shape in SHAPES and SHAPES[shape].inverse is not None


def _tsukamoto(variable: VariableDef) -> bool:
    """Whether ``variable`` is a Tsukamoto output: weighted, with membership terms only."""
    return variable.defuzzifier in WEIGHTED and bool(variable.terms) and \
        not any(term.kind in VALUE_CLASSES for term in variable.terms)


def _consequent_names(text: str) -> set[str]:
    """The words after ``then`` (enough to know which outputs a rule names)."""
    _, _, after = text.partition(" then ")
    return set(after.replace("(", " ").replace(")", " ").split())


def _rules_text(rules: list[RuleDef], texts: list[str | None]) -> str:
    """The rules block: one rule a line, comments kept as DSL comments."""
    lines: list[str] = []
    for rule, text in zip(rules, texts, strict=True):
        lines.extend(comment(line) for line in rule.notes.leading)
        trailing = f"  {comment(rule.notes.trailing)}" if rule.notes.trailing else ""
        lines.append(f"{text or ''}{trailing}")
    return "\n".join(lines) + "\n"


def _stem(file: str) -> str:
    name = file.replace("\\", "/").rsplit("/", 1)[-1]
    return name.rsplit(".", 1)[0] or "engine"

