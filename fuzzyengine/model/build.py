"""Build the frozen model from a schema-valid ruleset document, collecting every problem.

The schema pass has already checked types and keys, so this stage is about *names*: each rule
atom must name an input of its behaviour and one of that input's terms, each consequent an
output and something that output can take (a term, or a centre / ``?`` for per-rule sets).
Every problem is collected (with a "did you mean" suggestion) before anything is reported; a
rule with a problem is left out of the model.  (Constants are checked for finiteness here too:
the model keeps no location for them.)

``grid`` statements expand here into one rule per combination, first axis slowest.  An explicit
rule whose premise is exactly one cell's conjunction (same atoms, any order, no hedges) is
merged into that cell: its consequents replace the cell's for the outputs it names, and the
merged rule takes its weight, tag and location.  Defaults are the documented ones
(docs/design.md, "Defaults when a key is absent").  Reading the rule texts (inline or in
files) is :mod:`fuzzyengine.model.rule_texts`.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

from ..config.source import Document, JsonPath
from ..dsl.statements import And, Atom, Consequent, Grid, Not, Premise, Rule, Statement
from ..errors import Diagnostic, Location, suggest
from ..limits import MAX_RULES
from .declarations import (
    Behaviour,
    Defuzzifier,
    NoFirePolicy,
    Operators,
    OutputVariable,
    RangePolicy,
    Ruleset,
    RuleSetShape,
    Term,
    Variable,
)
from .rule_texts import StatementReader

CellKey = frozenset[tuple[str, str]]

CORE_SECTIONS = ("kind", "name", "description", "include", "constants", "behaviours")
"""Top-level keys the core builds from; any other section the schema admits (``learning``...)
is passed on as plain data in ``Ruleset.extras``."""

DEFAULT_DEFUZZIFIERS: dict[str, dict[str, Any]] = {
    "mamdani": {"method": "centroid", "points": 101},
    "takagi_sugeno": {"method": "weighted_average"}}
"""The defuzzifier of an output that declares none, by behaviour kind (docs/design.md)."""


def build_ruleset(document: Document) -> tuple[Ruleset, list[Diagnostic]]:
    """The model of a schema-valid ruleset ``document``, and every name problem found."""
    builder = _Builder(document)
    data = document.data
    constants = tuple((name, float(value)) for name, value in data.get("constants", {}).items())
    for name, value in constants:
        if not math.isfinite(value):
            builder.report(("constants", name), "E308",
                           f"constant '{name}' must be a finite number; found {value}")
    behaviours = tuple(builder.behaviour(name, spec) for name, spec in data["behaviours"].items())
    extras = tuple((key, value) for key, value in data.items() if key not in CORE_SECTIONS)
    ruleset = Ruleset(data["name"], behaviours, constants, data.get("description", ""),
                      document.path, extras, loc=document.locate(()))
    return ruleset, builder.diagnostics


class _Builder(StatementReader):
    """Builds behaviours from the document, appending every problem to ``diagnostics``."""

    def behaviour(self, name: str, spec: dict[str, Any]) -> Behaviour:
        """One behaviour: variables, operators and policies, then its resolved rules."""
        path: JsonPath = ("behaviours", name)
        kind = spec.get("kind", "mamdani")
        inputs = tuple(self.variable((*path, "inputs", n), n, s) for n, s in spec["inputs"].items())
        outputs = tuple(self.output((*path, "outputs", n), n, s, kind)
                        for n, s in spec["outputs"].items())
        for output in outputs:
            if output.name in spec["inputs"]:
                self.report((*path, "outputs", output.name), "E205",
                            f"'{output.name}' is both an input and an output of behaviour "
                            f"'{name}'")
        self._check_coefficients(path, inputs, spec["outputs"])
        scope = _Scope(self, name, inputs, outputs)
        rules = scope.rules(self.statements((*path, "rules"), spec["rules"]))
        norms = dict(spec.get("operators", {}))
        norms["activation_threshold"] = float(norms.get("activation_threshold", 0.0))
        operators = Operators(**norms, loc=self.document.locate((*path, "operators")))
        policy = spec.get("out_of_range", {"action": "clamp"})
        out_of_range = RangePolicy(policy["action"], policy.get("warn", False),
                                   loc=self.document.locate((*path, "out_of_range")))
        return Behaviour(name, inputs, outputs, rules, operators, out_of_range, kind,
                         spec.get("description", ""), loc=self.document.locate(path, key=True))

    def variable(self, path: JsonPath, name: str, spec: dict[str, Any]) -> Variable:
        """An input variable."""
        return Variable(name, _universe(spec), self._terms(path, spec.get("terms", {})),
                        spec.get("description", ""), loc=self.document.locate(path, key=True),
                        label=spec.get("label"))

    def output(self, path: JsonPath, name: str, spec: dict[str, Any], kind: str
               ) -> OutputVariable:
        """An output variable, with its defuzzifier (default by behaviour kind) and policies."""
        locate = self.document.locate
        method = spec.get("defuzzifier")
        defuzzifier = Defuzzifier(**DEFAULT_DEFUZZIFIERS[kind], loc=locate(path, key=True)) \
            if method is None else Defuzzifier(method["method"], method.get("points"),
                                               method.get("resolution"),
                                               loc=locate((*path, "defuzzifier")))
        policy = spec["no_rule_fired"]
        value = policy.get("value")
        no_fire = NoFirePolicy(policy["action"], None if value is None else float(value),
                               policy.get("warn", False), loc=locate((*path, "no_rule_fired")))
        sets = spec.get("rule_sets")
        rule_sets = None if sets is None else RuleSetShape(
            sets["shape"], float(sets.get("half_width", 0.0)), float(sets["initial_centre"]),
            loc=locate((*path, "rule_sets")))
        return OutputVariable(name, _universe(spec), self._terms(path, spec.get("terms", {})),
                              spec.get("description", ""), loc=locate(path, key=True),
                              label=spec.get("label"), defuzzifier=defuzzifier, no_rule_fired=no_fire,
                              rule_sets=rule_sets)

    def _terms(self, path: JsonPath, specs: dict[str, Any]) -> tuple[Term, ...]:
        terms = []
        for name, spec in specs.items():
            if spec["shape"] == "linear":
                params: tuple[float, ...] = (float(spec["constant"]),)
                coefficients = tuple((k, float(v)) for k, v in spec["coefficients"].items())
            else:
                params, coefficients = tuple(map(float, spec["params"])), ()
            terms.append(Term(name, spec["shape"], params, float(spec.get("height", 1.0)),
                              coefficients, loc=self.document.locate((*path, "terms", name),
                                                                     key=True),
                              label=spec.get("label")))
        return tuple(terms)

    def _check_coefficients(self, path: JsonPath, inputs: tuple[Variable, ...],
                            outputs: dict[str, Any]) -> None:
        """Linear terms' coefficients must each name an input of the behaviour (E206)."""
        names = [v.name for v in inputs]
        for output, spec in outputs.items():
            for term, term_spec in spec.get("terms", {}).items():
                for coefficient in term_spec.get("coefficients", {}):
                    if coefficient not in names:
                        self.report(
                            (*path, "outputs", output, "terms", term, "coefficients",
                             coefficient), "E206",
                            f"coefficient '{coefficient}' of term '{term}' names no input of "
                            f"behaviour '{path[1]}'" + suggest(coefficient, names, "its inputs"))


def _universe(spec: dict[str, Any]) -> tuple[float, float]:
    low, high = spec["universe"]
    return float(low), float(high)


class _Scope:
    """The names one behaviour's rules may use; resolves statements into checked rules."""

    def __init__(self, builder: _Builder, behaviour: str, inputs: tuple[Variable, ...],
                 outputs: tuple[OutputVariable, ...]) -> None:
        self.builder = builder
        self.behaviour = behaviour
        self.inputs = {v.name: v for v in inputs}
        self.outputs = {v.name: v for v in outputs}

    def rules(self, statements: list[Statement]) -> tuple[Rule, ...]:
        """Checked rules in order, grids expanded and explicit cell rules merged into them."""
        rules: list[Rule] = []
        cells: dict[CellKey, int] = {}  # first grid rule of each cell
        from_grids: set[int] = set()
        for statement in statements:
            problems = len(self.builder.diagnostics)
            if isinstance(statement, Grid):
                for rule, key in self._grid(statement, len(rules)):
                    cells.setdefault(key, len(rules))
                    from_grids.add(len(rules))
                    rules.append(rule)
                continue
            self._premise(statement.premise)
            self._consequents(statement.consequents)
            if len(self.builder.diagnostics) > problems:
                continue
            if len(rules) == MAX_RULES:
                self.builder.report(statement.loc, "E427", f"behaviour '{self.behaviour}' has "
                                    f"more than {MAX_RULES:,} rules, the most it may have")
                break
            rules.append(statement)
        return tuple(_merge_cells(rules, cells, from_grids))

    def _grid(self, grid: Grid, before: int) -> list[tuple[Rule, CellKey]]:
        """One conjunctive rule per combination of the axes' terms (first axis slowest), each
        with its cell's key; nothing (E427) if with the ``before`` rules of the behaviour so
        far that would be more than MAX_RULES, counted from the axes before expanding."""
        problems = len(self.builder.diagnostics)
        axes: list[list[Atom]] = []
        seen: set[str] = set()
        for axis in grid.axes:
            if axis.variable in seen:
                self.builder.report(axis.loc, "E413", f"grid lists '{axis.variable}' twice")
            seen.add(axis.variable)
            variable = self._input(axis.variable, axis.loc)
            if variable is None:
                continue
            if not variable.terms:
                self.builder.report(axis.loc, "E202", self._termless(variable, "a grid axis"))
                continue
            names = axis.terms or tuple(t.name for t in variable.terms)
            for term in sorted({t for t in names if names.count(t) > 1}):
                self.builder.report(axis.loc, "E413",
                                    f"grid axis '{axis.variable}' lists '{term}' twice")
            axes.append([Atom(variable.name, t, loc=axis.loc) for t in dict.fromkeys(names)
                         if self._term(variable, t, axis.loc, "input")])
        self._consequents(grid.consequents)
        if len(self.builder.diagnostics) > problems:
            return []
        size = math.prod(len(atoms) for atoms in axes)
        if before + size > MAX_RULES:
            shape = " x ".join(str(len(atoms)) for atoms in axes)
            total = f", {before + size:,} with the rules before it" if before else ""
            self.builder.report(grid.loc, "E427", f"this grid expands to {size:,} rules "
                                f"({shape} terms){total}; a behaviour may have at most "
                                f"{MAX_RULES:,} rules")
            return []
        return [(Rule(atoms[0] if len(atoms) == 1 else And(atoms, loc=grid.loc),
                      grid.consequents, grid.weight, "grid", loc=grid.loc),
                 frozenset((a.variable, a.term) for a in atoms))
                for atoms in itertools.product(*axes)]

    def _premise(self, premise: Premise) -> None:
        if isinstance(premise, Atom):
            variable = self._input(premise.variable, premise.loc)
            if variable is not None:
                self._term(variable, premise.term, premise.loc, "input")
        elif isinstance(premise, Not):
            self._premise(premise.operand)
        else:
            for operand in premise.operands:
                self._premise(operand)

    def _input(self, name: str, loc: Location) -> Variable | None:
        if name in self.inputs:
            return self.inputs[name]
        if name in self.outputs:
            self.builder.report(loc, "E203",
                                f"'{name}' is an output of behaviour '{self.behaviour}'; a "
                                f"premise may only use its inputs ({', '.join(self.inputs)})")
        else:
            self.builder.report(loc, "E201",
                                f"unknown input '{name}' in behaviour '{self.behaviour}'"
                                + suggest(name, self.inputs, "its inputs"))
        return None

    def _term(self, variable: Variable, term: str, loc: Location, role: str) -> bool:
        if variable.term(term) is not None:
            return True
        if not variable.terms and role == "input":
            self.builder.report(loc, "E202", self._termless(variable, f"'{variable.name} is "
                                                            f"{term}'"))
            return False
        names = [t.name for t in variable.terms]
        self.builder.report(loc, "E202", f"{role} '{variable.name}' has no term '{term}'"
                            + suggest(term, names, "its terms"))
        return False

    def _termless(self, variable: Variable, what: str) -> str:
        """Why a premise cannot name an input declared without terms."""
        return (f"input '{variable.name}' of behaviour '{self.behaviour}' has no terms "
                f"('terms: {{}}': only linear terms read it), so {what} cannot name it; "
                "give it terms to use it in rules")

    def _consequents(self, consequents: tuple[Consequent, ...]) -> None:
        given: set[str] = set()
        for consequent in consequents:
            name, loc = consequent.variable, consequent.loc
            if name in given:
                self.builder.report(loc, "E212", f"this rule gives output '{name}' twice")
            given.add(name)
            output = self.outputs.get(name)
            if output is None and name in self.inputs:
                self.builder.report(loc, "E204",
                                    f"'{name}' is an input of behaviour '{self.behaviour}'; a "
                                    f"consequent must name one of its outputs "
                                    f"({', '.join(self.outputs)})")
            elif output is None:
                self.builder.report(loc, "E201",
                                    f"unknown output '{name}' in behaviour '{self.behaviour}'"
                                    + suggest(name, self.outputs, "its outputs"))
            elif consequent.term is not None:
                self._term_consequent(output, consequent)
            elif output.rule_sets is None:
                value = "?" if consequent.learned else f"{consequent.centre:g}"
                terms = ", ".join(t.name for t in output.terms)
                self.builder.report(loc, "E211",
                                    f"'{name} is {value}' needs per-rule output sets, but "
                                    f"output '{name}' has no 'rule_sets'; use one of its terms "
                                    f"({terms}) or declare 'rule_sets'")

    def _term_consequent(self, output: OutputVariable, consequent: Consequent) -> None:
        if output.terms or output.rule_sets is None:
            self._term(output, consequent.term or "", consequent.loc, "output")
            return
        self.builder.report(consequent.loc, "E210",
                            f"output '{output.name}' has no terms (it uses per-rule sets): "
                            f"give a centre ('{output.name} is "
                            f"{output.rule_sets.initial_centre:g}') or '?'")


def cell_key(premise: Premise) -> CellKey | None:
    """The (variable, term) pairs of a premise that could be one grid cell: a conjunction of
    atoms without hedges, each on a different variable; else None."""
    atoms = premise.operands if isinstance(premise, And) else (premise,)
    if not all(isinstance(a, Atom) and not a.hedges for a in atoms):
        return None
    key = frozenset((a.variable, a.term) for a in atoms)  # type: ignore[union-attr]
    return key if len(key) == len({v for v, _ in key}) == len(atoms) else None


def _merge_cells(rules: list[Rule], cells: dict[CellKey, int], from_grids: set[int]
                 ) -> list[Rule]:
    """Merge each explicit rule that names exactly one grid cell into that cell (the first
    such rule per cell; later ones stay, and the semantic pass reports them as duplicates)."""
    merged: dict[int, Rule] = {}
    consumed: set[int] = set()
    for position, rule in enumerate(rules):
        key = None if position in from_grids else cell_key(rule.premise)
        target = cells.get(key) if key is not None else None
        if target is None or target in merged:
            continue
        cell = rules[target]
        named = {c.variable: c for c in rule.consequents}
        consequents = tuple(named.pop(c.variable, c) for c in cell.consequents)
        merged[target] = Rule(cell.premise, consequents + tuple(named.values()), rule.weight,
                              rule.tag, loc=rule.loc)
        consumed.add(position)
    return [merged.get(i, rule) for i, rule in enumerate(rules) if i not in consumed]


