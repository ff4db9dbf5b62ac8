"""Write one behaviour as a MATLAB Fuzzy Inference System (.fis) for MATLAB's or Octave's readfis.

The export is the inverse of the import in the same dialect (:mod:`.fis`): the file, evaluated
by that dialect's tool (MATLAB's ``evalfis(fis, x)``, the toolkit's ``evalfis(x, fis, 101)``),
gives fuzzyengine's numbers wherever a rule fires and the input is in its range, or it is not
written: every feature the dialect would read differently is refused with E084 where the
ruleset says it (docs/interop.md, "Exporting to FIS").  Names are written as their ``label``
where an import kept one, so import, export and import again give the same names.  Learned
per-rule centres become ordinary MFs (:func:`.plan.rule_set_terms`); a shoulder or ramp
becomes MATLAB's ``linsmf``/``linzmf``, or for Octave (which has neither) a ``trapmf`` closed
beyond the range, exact on the range only (:func:`_mf`).
"""

from __future__ import annotations

import math
from collections import Counter

from ..dsl.statements import And, Atom, Consequent, Not, Or, Premise, Rule, hedge_power
from ..errors import Location
from ..model.declarations import Behaviour, OutputVariable, Ruleset, Term, Variable
from .convert import SAMPLED, WEIGHTED
from .fis import DIALECTS, MF_CLASSES, MF_ORDER, Dialect, octave_exponent
from .plan import FLL_SNORMS, FLL_TNORMS, OutputOut, TermOut, cannot, number, rule_set_terms, term_out

EXPORT_DIALECTS = ("matlab", "octave")
"""The dialects a FIS export targets (fuzzylite reads FIS files its own way: export FLL)."""
_UNREADABLE = {"matlab": "'#", "octave": "'#=:,[] \t"}
"""Characters a written name may not hold: our reader takes ``#`` and ``//`` for comments
and a name ends at a quote; Octave's readfis also splits MF lines at ``=':,[]`` and blanks,
and reads Name= up to a blank (readfis.m: get_next_mf, sscanf ``%s``)."""


def fis_lines(ruleset: Ruleset, behaviour: Behaviour, dialect: str) -> list[str]:
    """The FIS text of ``behaviour`` for the tool of ``dialect`` (``matlab`` or ``octave``),
    one line a list item; ConfigError (E084, located) for what that tool would read otherwise."""
    tool = DIALECTS[dialect]
    ops = behaviour.operators
    if ops.activation_threshold:
        raise cannot(ops.loc, "an activation threshold: a FIS file has none (every rule fires "
                     "at any degree)")
    method = _defuzzifier(behaviour, tool)
    weighted = method in ("wtaver", "wtsum")
    plans = [_output_plan(behaviour, o, weighted) for o in behaviour.outputs]
    lines = ["[System]", f"Name='{_written(ruleset.name, None, ruleset.loc, tool)}'",
             f"Type='{'sugeno' if weighted else 'mamdani'}'", "Version=2.0",
             f"NumInputs={len(behaviour.inputs)}", f"NumOutputs={len(behaviour.outputs)}",
             f"NumRules={len(behaviour.rules)}",
             f"AndMethod='{_norm(tool, 'AndMethod', FLL_TNORMS, ops.conjunction, ops.loc)}'",
             f"OrMethod='{_norm(tool, 'OrMethod', FLL_SNORMS, ops.disjunction, ops.loc)}'",
             f"ImpMethod='{_implication(tool, behaviour, weighted)}'",
             f"AggMethod='{_aggregation(tool, behaviour, weighted, plans)}'",
             f"DefuzzMethod='{method}'"]
    for k, variable in enumerate(behaviour.inputs, start=1):
        terms = [_checked(t, behaviour) for t in variable.terms]
        lines += _variable(f"Input{k}", variable, terms, [t.label for t in variable.terms], tool,
                           behaviour)
    for k, plan in enumerate(plans, start=1):
        labels = [t.label for t in plan.variable.terms]
        lines += _variable(f"Output{k}", plan.variable, plan.terms,
                           labels + [None] * (len(plan.terms) - len(labels)), tool, behaviour)
    lines += ["", "[Rules]"]
    lines += [_rule(rule, r, behaviour, plans, tool, weighted)
              for r, rule in enumerate(behaviour.rules)]
    return lines


def _defuzzifier(behaviour: Behaviour, tool: Dialect) -> str:
    """The one DefuzzMethod of every output: the dialect's name for our method, sampled on
    the points its evalfis samples (101)."""
    names = _methods(tool)
    first = behaviour.outputs[0].defuzzifier
    for output in behaviour.outputs:
        found = output.defuzzifier
        if found.method != first.method:
            raise cannot(found.loc, f"outputs with different defuzzifiers ({first.method}, "
                         f"{found.method}): a FIS file has one DefuzzMethod")
        if found.method not in names:
            others = [name for name in EXPORT_DIALECTS
                      if name != tool.name and found.method in _methods(DIALECTS[name])]
            hint = f"; export with dialect {others[0]}" if others else ""
            raise cannot(found.loc, f"{found.method} is not a {tool.name} DefuzzMethod{hint}")
        if found.method in SAMPLED.values() and (found.points != tool.points
                                                 or found.resolution is not None):
            raise cannot(found.loc, f"{found.method} on {found.points or found.resolution} "
                         f"points: a FIS file cannot say how many, and evalfis samples "
                         f"{tool.points} by default (points: {tool.points})")
    return names[first.method]


def _methods(tool: Dialect) -> dict[str, str]:
    """Our defuzzifiers → the dialect's DefuzzMethod names (the import's table, inverted)."""
    ours = {**SAMPLED, **WEIGHTED}
    return {ours[cls]: fis for fis, cls in tool.methods["DefuzzMethod"].items()}


def _norm(tool: Dialect, key: str, table: dict[str, str], ours: str, where: Location) -> str:
    """The dialect's [System] name for our norm (the first of its names for the same norm)."""
    found = next((fis for fis, cls in tool.methods[key].items() if cls == table[ours]), None)
    if found is None:
        why = tool.refused.get(ours, f"{tool.name} has no such method")
        raise cannot(where, f"{key} {ours}: {why}")
    return found


def _implication(tool: Dialect, behaviour: Behaviour, weighted: bool) -> str:
    """The implication; 'prod' for Sugeno files, whose evalfis does not use it."""
    ops = behaviour.operators
    return "prod" if weighted else _norm(tool, "ImpMethod", FLL_TNORMS, ops.implication,
                                         ops.loc)


def _aggregation(tool: Dialect, behaviour: Behaviour, weighted: bool,
                 plans: list[OutputOut]) -> str:
    """AggMethod.  Sugeno: MATLAB adds every rule (it ignores AggMethod; 'sum' makes Octave
    add them too), which is ours when the aggregation merges nothing (the sum, or no named
    term concluded by two rules: per-rule sets never merge).  Otherwise only Octave merges,
    the rules of equal values: with no two MFs at the same constant, those of one term."""
    ops = behaviour.operators
    if not weighted:
        return _norm(tool, "AggMethod", FLL_SNORMS, ops.aggregation, ops.loc)
    twice = _merged(behaviour)
    if twice is None:
        return "sum"
    if tool.name == "matlab":
        raise cannot(twice.loc, f"'{twice.variable} is {twice.term}' concluded by two rules "
                     f"under aggregation {ops.aggregation}: MATLAB adds every Sugeno rule "
                     "(AggMethod is ignored); use aggregation unbounded_sum, or export with "
                     "dialect octave")
    for plan in plans:
        values = Counter(t.params[0] for t in plan.terms if t.kind == "Constant")
        same = [value for value, count in values.items() if count > 1]
        if same:
            raise cannot(plan.variable.loc, f"two MFs of '{plan.variable.name}' at "
                         f"{number(same[0])} under aggregation {ops.aggregation}: Octave "
                         "merges the Sugeno rules of equal values, fuzzyengine those of one "
                         "term (per-rule sets not at all); use aggregation unbounded_sum")
    return _norm(tool, "AggMethod", FLL_SNORMS, ops.aggregation, ops.loc)


def _merged(behaviour: Behaviour) -> Consequent | None:
    """A named term's second conclusion, which the aggregation merges with the first (None
    when it merges nothing: the sum, or every named term concluded once)."""
    if behaviour.operators.aggregation == "unbounded_sum":
        return None
    seen: set[tuple[str, str]] = set()
    for rule in behaviour.rules:
        for consequent in rule.consequents:
            key = (consequent.variable, consequent.term or "")
            if consequent.term is not None and key in seen:
                return consequent
            seen.add(key)
    return None


def _output_plan(behaviour: Behaviour, variable: OutputVariable, weighted: bool
                 ) -> OutputOut:
    """The output's MFs: its terms, then one per per-rule set (per rule when the
    aggregation merges named terms: Octave would merge equal centres)."""
    terms = [_checked(t, behaviour, weighted) for t in variable.terms]
    merged = weighted and _merged(behaviour) is not None
    plan = OutputOut(variable, variable.universe, terms, variable.defuzzifier.method, None,
                     behaviour.operators.aggregation if merged else None)
    rule_set_terms(behaviour, plan, weighted)
    return plan


def _checked(term: Term, behaviour: Behaviour, weighted: bool = False) -> TermOut:
    """``term`` as the TermOut to write, refusing a height or a shape with no FIS MF."""
    if term.height != 1.0:
        raise cannot(term.loc, f"a term of height {number(term.height)}: FIS MFs have none")
    if not weighted and term.shape not in _SHAPES:
        raise cannot(term.loc, f"a {term.shape} term: no FIS membership function computes it")
    return term_out(term, behaviour, weighted and behaviour.kind == "mamdani")


_SHAPES = ("triangle", "trapezoid", "left_shoulder", "right_shoulder", "ramp", "gaussian",
           "bell", "sigmoid", "s_shape", "z_shape", "pi_shape", "sigmoid_difference",
           "sigmoid_product", "gaussian_product", "constant", "linear")
"""Our shapes with a FIS MF in both dialects (shoulders and ramps as trapmf)."""


def _variable(section: str, variable: Variable, terms: list[TermOut],
              labels: list[str | None], tool: Dialect, behaviour: Behaviour) -> list[str]:
    low, high = variable.universe
    name = _written(variable.name, variable.label, variable.loc, tool)
    lines = ["", f"[{section}]", f"Name='{name}'", f"Range=[{_number(low)} {_number(high)}]",
             f"NumMFs={len(terms)}"]
    for k, (term, label) in enumerate(zip(terms, labels, strict=True), start=1):
        kind, params = _mf(term, tool, variable, behaviour)
        written = _written(term.name, label, variable.loc, tool)
        lines.append(f"MF{k}='{written}':'{kind}',[{' '.join(map(_number, params))}]")
    return lines


def _mf(term: TermOut, tool: Dialect, variable: Variable, behaviour: Behaviour
        ) -> tuple[str, list[float]]:
    """The FIS type and parameters (MATLAB's order: the inverse of :data:`.fis.MF_ORDER`).

    A ramp (a shoulder, a trapezoid open at one end) is MATLAB's linsmf or linzmf; Octave has
    neither, and its trapmf needs a < b <= c < d (are_mf_params.m), so there it is a trapmf
    closed beyond the range: exact on the range, so only where inputs are kept in it."""
    params = list(term.params)
    if term.kind == "Trapezoid" and math.isinf(params[0]) and math.isinf(params[3]):
        raise cannot(variable.loc, f"the trapezoid '{term.name}' open at both ends: no FIS MF")
    if term.kind == "Trapezoid" and math.isinf(params[0] + params[3]):
        params = params[2:][::-1] if math.isinf(params[0]) else params[:2]
        term = TermOut(term.name, "Ramp", params)
    if term.kind == "Ramp" and tool.name == "octave":
        return "trapmf", _closed_ramp(params, variable, behaviour)
    kind = ("linsmf" if params[0] < params[1] else "linzmf") if term.kind == "Ramp" else \
        next(fis for fis, cls in MF_CLASSES.items() if cls == term.kind and fis in tool.mfs)
    order = MF_ORDER.get(kind, range(len(params)))
    written = list(params)
    for ours, theirs in enumerate(order):
        written[theirs] = params[ours]
    if tool.name == "octave" and not _octave_accepts(kind, written):
        raise cannot(variable.loc, f"the {kind} '{term.name}' [{' '.join(map(number, written))}]: "
                     "Octave's readfis refuses it (trimf needs a < b < c; trapmf and pimf "
                     "a < b <= c < d; smf, zmf a < b; gbellmf a whole slope)")
    return kind, written


def _closed_ramp(params: list[float], variable: Variable, behaviour: Behaviour) -> list[float]:
    """A ramp as a trapmf whose far side lies one range's width beyond the range."""
    if behaviour.out_of_range.action == "evaluate":
        raise cannot(variable.loc, f"a ramp or shoulder of '{variable.name}' with out_of_range "
                     "evaluate: Octave has no linsmf/linzmf, and a trapmf is the ramp only on "
                     "the range (use clamp or error, or export with dialect matlab)")
    low, high = variable.universe
    width = high - low
    start, end = params
    if start < end:
        far = max(high, end) + width
        return [start, end, far, far + width]
    near = min(low, end) - width
    return [near - width, near, end, start]


def _octave_accepts(kind: str, p: list[float]) -> bool:
    """Whether the toolkit's readfis takes these parameters (its are_mf_params.m checks)."""
    if kind == "trimf":
        return p[0] < p[1] < p[2]
    if kind in ("trapmf", "pimf"):
        return p[0] < p[1] <= p[2] < p[3]
    if kind in ("smf", "zmf"):
        return p[0] < p[1]
    return kind != "gbellmf" or float(p[1]).is_integer()


def _written(name: str, label: str | None, where: Location, tool: Dialect) -> str:
    """The name to write (the label if any), refused if the readers would split it."""
    text = label or name
    bad = sorted({c for c in text if c in _UNREADABLE[tool.name]}) + ["//"] * ("//" in text)
    if bad:
        raise cannot(where, f"the name '{text}' holds {' '.join(repr(c) for c in bad)}, which "
                     f"{tool.name}'s readfis or fuzzyengine's FIS reader would split")
    return text


def _rule(rule: Rule, r: int, behaviour: Behaviour, plans: list[OutputOut], tool: Dialect,
          sugeno: bool) -> str:
    """``in codes, out codes (weight) : 1|2``."""
    atoms, connector = _atoms(rule.premise)
    codes = {v.name: "0" for v in behaviour.inputs}
    for atom, negated in atoms:
        if codes[atom.variable] != "0":
            raise cannot(atom.loc, f"'{atom.variable}' twice in one premise: a FIS rule has "
                         "one code per input")
        variable = behaviour.input(atom.variable)
        assert variable is not None
        index = [t.name for t in variable.terms].index(atom.term) + 1
        codes[atom.variable] = _code(index, negated, atom.hedges, tool, None, atom.loc)
    outputs = {plan.variable.name: (k, plan) for k, plan in enumerate(plans)}
    out_codes = ["0"] * len(plans)
    for c, consequent in enumerate(rule.consequents):
        k, plan = outputs[consequent.variable]
        term = consequent.term or plan.rule_terms[(r, c)]
        index = [t.name for t in plan.terms].index(term) + 1
        out_codes[k] = _code(index, False, consequent.hedges, tool, sugeno, consequent.loc)
    return (f"{' '.join(codes.values())}, {' '.join(out_codes)} ({number(rule.weight)}) : "
            f"{connector}")


def _atoms(premise: Premise) -> tuple[list[tuple[Atom, bool]], int]:
    """The premise's atoms, each with whether it is negated, and 1 (and) or 2 (or)."""
    operands = premise.operands if isinstance(premise, And | Or) else (premise,)
    atoms = []
    for operand in operands:
        negated = isinstance(operand, Not)
        atom = operand.operand if isinstance(operand, Not) else operand
        if not isinstance(atom, Atom):
            raise cannot(operand.loc, "a nested premise: a FIS rule is one 'and' or one 'or' "
                         "of atoms, each possibly negated")
        atoms.append((atom, negated))
    return atoms, 2 if isinstance(premise, Or) else 1


def _code(index: int, negated: bool, hedges: tuple[str, ...], tool: Dialect,
          sugeno: bool | None, at: Location) -> str:
    """A term code: the index, its sign (not) and Octave's hedge fraction f, whose
    h = 10 f is the exponent of the membership (``sugeno`` None: a premise) or 1/h that of
    a Sugeno rule's degree (get_mf_index_and_hedge.m; :meth:`.fis._Reader.octave_hedges`)."""
    if hedges[:1] == ("not",):
        if negated or sugeno is not None:
            raise cannot(at, "'not' here: a FIS code negates an input's membership once")
        negated, hedges = True, hedges[1:]
    if not hedges:
        return f"{'-' if negated else ''}{index}"
    power = _power(hedges)
    if tool.hedges == "none" or sugeno is False or power is None:
        what = ("MATLAB's codes have no hedges (export with dialect octave)"
                if tool.hedges == "none" else "Octave hedges a Mamdani output set, not the "
                "degree" if sugeno is False else "Octave's codes give powers of a membership: "
                "very or somewhat, repeated, or one ^h")
        raise cannot(at, f"the hedges '{' '.join(hedges)}': {what}")
    wanted = 1.0 / power if sugeno else power
    # A Sugeno degree's power p is 1/h: the tenths h whose 1/h is p (1/(1/0.9) is not 0.9).
    exponent = round(10.0 * wanted) / 10 if sugeno and wanted < 10 else wanted
    fraction = exponent / 10
    code = index + fraction
    if not 0 < fraction < 1 or octave_exponent(code) != exponent or \
            (sugeno and 1.0 / exponent != power):
        raise cannot(at, f"the hedges '{' '.join(hedges)}' (the power {wanted:g}): an "
                     "Octave code's fraction f gives round(100 f) / 10, 0.1 to 9.9")
    return f"{'-' if negated else ''}{number(code)}"


def _power(hedges: tuple[str, ...]) -> float | None:
    """The power of a membership that ``hedges`` are: very or somewhat repeated, or one ``^h``;
    None for other hedges."""
    words = set(hedges)
    if words in ({"very"}, {"somewhat"}):
        return 2.0 ** (len(hedges) if "very" in words else -len(hedges))
    return hedge_power(hedges[0]) if len(hedges) == 1 else None


def _number(value: float) -> str:
    """A number as MATLAB writes it (``Inf``, ``-Inf``), read back exactly."""
    return number(value).replace("inf", "Inf")
