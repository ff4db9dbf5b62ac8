"""Write a model :class:`~fuzzyengine.model.declarations.Ruleset` as FuzzyLite Language, IEC
61131-7 FCL or a MATLAB FIS.

    fll = export_ruleset(ruleset, "fll")                       # fl.FllImporter().from_string(fll)
    fcl = export_ruleset(ruleset, "fcl", behaviour="tipping")  # a PLC tool chain, or fuzzylite
    fis = export_ruleset(ruleset, "fis", dialect="octave")     # readfis, then evalfis(x, fis, 101)

What is translated, and how, is planned in :mod:`fuzzyengine.interop.plan`; this module only
writes text.  FCL cannot record a resolution, an input range policy or an activation
threshold: the writer states them in ``//`` comments, and our FCL importer takes the
resolution and threshold as options.  Triangles, trapezoids and shoulders are written as IEC
points; other shapes in fuzzylite's typed form (``TERM x := Gaussian 5 1.5;``).  FIS files
hold one behaviour, for MATLAB or Octave (:mod:`fuzzyengine.interop.fis_export`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from itertools import pairwise

from ..errors import Location
from ..model.declarations import Behaviour, NoFirePolicy, Ruleset, Variable
from .fcl import METHODS, SNORMS, TNORMS
from .fis_export import EXPORT_DIALECTS, fis_lines
from .plan import (
    FLL_METHODS,
    FLL_SNORMS,
    FLL_TNORMS,
    OutputOut,
    TermOut,
    cannot,
    number,
    output_plan,
    rule_lines,
    selected,
    term_out,
)

_FCL_WORDS = {fuzzylite: word for table in (TNORMS, SNORMS, METHODS)
              for word, fuzzylite in table.items()}
"""fuzzylite class name → FCL keyword (``AlgebraicProduct`` → ``PROD``)."""

Plans = dict[str, tuple[Behaviour, OutputOut]]


def export_ruleset(ruleset: Ruleset, fmt: str, behaviour: str | None = None, *,
                   dialect: str = "matlab") -> str:
    """``ruleset`` (or its ``behaviour``) as ``fmt`` text, ``fll``, ``fcl`` or ``fis``.

    Several behaviours become one engine with a rule block each, if they share their inputs
    (FLL, FCL; a FIS file holds one).  ``dialect``: whose evalfis a FIS file is for, ``matlab``
    or ``octave`` (docs/interop.md).  Raises ConfigError (E084, at the YAML location) for what
    the format cannot express.
    """
    writers: dict[str, Callable[[Ruleset, tuple[Behaviour, ...], Plans], list[str]]] = {
        "fll": _fll, "fcl": _fcl}
    if fmt not in (*writers, "fis") or dialect not in EXPORT_DIALECTS:
        raise ValueError(f"unknown export format '{fmt}' or FIS dialect '{dialect}'; expected "
                         f"one of {', '.join((*writers, 'fis'))} and of "
                         f"{', '.join(EXPORT_DIALECTS)}")
    behaviours = selected(ruleset, behaviour)
    if fmt == "fis":
        if len(behaviours) > 1:
            raise cannot(behaviours[1].loc, "a FIS file holds one behaviour; export one with "
                         "--behaviour NAME (behaviour=NAME in Python)")
        return "\n".join(fis_lines(ruleset, behaviours[0], dialect)) + "\n"
    plans = {o.name: (b, output_plan(b, o)) for b in behaviours for o in b.outputs}
    return "\n".join(writers[fmt](ruleset, behaviours, plans)) + "\n"


def _line(text: str, where: Location) -> str:
    """A description on one line (``#``, ``//`` and ``(*`` would start comments)."""
    if any(mark in text for mark in ("#", "//", "(*")):
        raise cannot(where, "a description containing '#', '//' or '(*', which start comments "
                     "in FLL and FCL")
    return " ".join(text.split())


def _default(policy: NoFirePolicy) -> float:
    """What fuzzylite gives when no rule fires: the default (``error`` cannot be said: nan)."""
    return math.nan if policy.action == "error" or policy.value is None else policy.value


def _notes(behaviours: tuple[Behaviour, ...], plans: Plans) -> list[str]:
    """What the text cannot say, for a comment at the top."""
    notes = [note for _, plan in plans.values() for note in plan.notes]
    if behaviours[0].out_of_range.action == "error":
        notes.append("out_of_range 'error' has no equivalent here: inputs are evaluated as given")
    notes += [f"'{plan.variable.name}': no_rule_fired 'error' has no equivalent; fuzzylite "
              "gives nan" for _, plan in plans.values()
              if plan.variable.no_rule_fired.action == "error"]
    return notes


def _fll(ruleset: Ruleset, behaviours: tuple[Behaviour, ...], plans: Plans) -> list[str]:
    lines = [f"# Exported by fuzzyengine from ruleset '{ruleset.name}'."]
    lines += [f"# {note}" for note in _notes(behaviours, plans)]
    lines.append(f"Engine: {ruleset.name}")
    if ruleset.description:
        lines.append(f"  description: {_line(ruleset.description, ruleset.loc)}")
    lock = behaviours[0].out_of_range.action == "clamp"
    for variable in behaviours[0].inputs:
        lines += _fll_variable("InputVariable", variable, variable.universe, lock)
        lines += [f"  term: {_fll_term(term_out(t, behaviours[0]))}" for t in variable.terms]
    for _, plan in plans.values():
        lines += _fll_variable("OutputVariable", plan.variable, plan.universe, False)
        method = FLL_METHODS[plan.method]
        method += f" {plan.resolution}" if plan.resolution else \
            " Tsukamoto" if plan.method == "tsukamoto" else " TakagiSugeno"
        aggregation = FLL_SNORMS[plan.aggregation] if plan.aggregation else "none"
        lines += [f"  aggregation: {aggregation}", f"  defuzzifier: {method}",
                  f"  default: {number(_default(plan.variable.no_rule_fired))}",
                  "  lock-previous: false"]
        lines += [f"  term: {_fll_term(t)}" for t in plan.terms]
    for behaviour in behaviours:
        lines += _fll_block(behaviour, plans)
    return lines


def _fll_variable(kind: str, variable: Variable, universe: tuple[float, float],
                  lock: bool) -> list[str]:
    lines = [f"{kind}: {variable.name}"]
    if variable.description:
        lines.append(f"  description: {_line(variable.description, variable.loc)}")
    return [*lines, "  enabled: true", f"  range: {number(universe[0])} {number(universe[1])}",
            f"  lock-range: {'true' if lock else 'false'}"]


def _fll_block(behaviour: Behaviour, plans: Plans) -> list[str]:
    ops = behaviour.operators
    implication = "none" if behaviour.kind == "takagi_sugeno" else FLL_TNORMS[ops.implication]
    threshold = ops.activation_threshold
    lines = [f"RuleBlock: {behaviour.name}"]
    if behaviour.description:
        lines.append(f"  description: {_line(behaviour.description, behaviour.loc)}")
    lines += ["  enabled: true", f"  conjunction: {FLL_TNORMS[ops.conjunction]}",
              f"  disjunction: {FLL_SNORMS[ops.disjunction]}", f"  implication: {implication}",
              f"  activation: {f'Threshold >= {number(threshold)}' if threshold else 'General'}"]
    own = {name: plan for name, (_, plan) in plans.items()}
    return lines + [f"  rule: {rule}" for rule in rule_lines(behaviour, own)]


def _fll_term(term: TermOut) -> str:
    values = [*term.params, *([term.height] if term.height != 1.0 else [])]
    return " ".join([term.name, term.kind, *map(number, values)])


def _fcl(ruleset: Ruleset, behaviours: tuple[Behaviour, ...], plans: Plans) -> list[str]:
    lines = [f"// Exported by fuzzyengine from ruleset '{ruleset.name}'."]
    lines += _fcl_description(ruleset.description, ruleset.loc)
    lines += [f"// {note}" for note in _notes(behaviours, plans)]
    if behaviours[0].out_of_range.action == "clamp":
        lines.append("// inputs are clamped to their RANGE (FCL cannot say so)")
    lines += ["", f"FUNCTION_BLOCK {ruleset.name}", "", "VAR_INPUT"]
    lines += [f"  {v.name} : REAL;" for v in behaviours[0].inputs]
    lines += ["END_VAR", "", "VAR_OUTPUT"]
    lines += [f"  {name} : REAL;" for name in plans] + ["END_VAR", ""]
    for variable in behaviours[0].inputs:
        lines += _fcl_description(variable.description, variable.loc)
        lines += [f"FUZZIFY {variable.name}", _fcl_range(variable.universe)]
        lines += [_fcl_term(term_out(t, behaviours[0])) for t in variable.terms]
        lines += ["END_FUZZIFY", ""]
    for _, plan in plans.values():
        lines += _fcl_output(plan)
    for behaviour in behaviours:
        lines += _fcl_block(behaviour, plans)
    return [*lines, "END_FUNCTION_BLOCK"]


def _fcl_description(text: str, where: Location) -> list[str]:
    """A description as a comment line (FCL has no place for one)."""
    return [f"// {_line(text, where)}"] if text else []


def _fcl_range(universe: tuple[float, float]) -> str:
    return f"  RANGE := ({number(universe[0])} .. {number(universe[1])});"


def _fcl_output(plan: OutputOut) -> list[str]:
    variable = plan.variable
    lines = _fcl_description(variable.description, variable.loc)
    lines += [f"DEFUZZIFY {variable.name}", _fcl_range(plan.universe)]
    lines += [_fcl_term(t) for t in plan.terms]
    if plan.method == "tsukamoto":
        raise cannot(variable.defuzzifier.loc, "FCL has no Tsukamoto defuzzifier; export to FLL")
    method = FLL_METHODS[plan.method]
    lines.append(f"  METHOD : {_FCL_WORDS[method]};")
    if plan.resolution:
        lines.append(f"  // at resolution {plan.resolution} (midpoint rule); FCL cannot record it")
    if plan.aggregation:
        fuzzylite = FLL_SNORMS[plan.aggregation]
        lines.append(f"  ACCU : {_FCL_WORDS.get(fuzzylite, fuzzylite)};")
    return [*lines, f"  DEFAULT := {number(_default(plan.variable.no_rule_fired))};", "END_DEFUZZIFY", ""]


def _fcl_block(behaviour: Behaviour, plans: Plans) -> list[str]:
    ops = behaviour.operators
    lines = _fcl_description(behaviour.description, behaviour.loc)
    lines += [f"RULEBLOCK {behaviour.name}",
             f"  AND : {_FCL_WORDS[FLL_TNORMS[ops.conjunction]]};",
             f"  OR : {_FCL_WORDS.get(FLL_SNORMS[ops.disjunction], FLL_SNORMS[ops.disjunction])};"]
    if behaviour.kind == "mamdani":
        lines.append(f"  ACT : {_FCL_WORDS[FLL_TNORMS[ops.implication]]};")
    if ops.activation_threshold:
        lines.append(f"  // rules fire at degrees >= {number(ops.activation_threshold)}; FCL "
                     "cannot record it")
    own = {name: plan for name, (_, plan) in plans.items()}
    lines += [f"  RULE {k} : {rule};"
              for k, rule in enumerate(rule_lines(behaviour, own), start=1)]
    return [*lines, "END_RULEBLOCK", ""]


def _fcl_term(term: TermOut) -> str:
    """IEC points for piecewise-linear shapes with no vertical side, a singleton for a
    Constant, fuzzylite's typed form for the rest."""
    return f"  TERM {term.name} := {_fcl_value(term)};"


def _fcl_value(term: TermOut) -> str:
    p, h = term.params, term.height
    ys = {"triangle": (0, h, 0), "trapezoid": (0, h, h, 0), "left_shoulder": (h, 0),
          "right_shoulder": (0, h)}.get(term.shape)
    xs = p[::-1] if term.shape == "left_shoulder" else p
    if ys and all(math.isfinite(x) for x in xs) and all(a < b for a, b in pairwise(xs)):
        return " ".join(f"({number(x)}, {number(y)})" for x, y in zip(xs, ys, strict=True))
    if term.kind == "Constant":
        return number(p[0])
    return _fll_term(term).split(" ", 1)[1]
