"""Export a compiled behaviour as dependency-free C99: ``NAME.h`` and ``NAME.c``.

    header, source = export_c(load("learned.yaml"), behaviour="avoidance")

The behaviour's compiled tables (:mod:`fuzzyengine.compiler.tables`) become ``static const``
arrays and one function ``int NAME_infer(const double in[], double out[])`` evaluates them in
the engine's order: the ``out_of_range`` policy, the membership columns (base terms, hedged
atoms, a column of ones), every rule's degree (the conjunction folded over its premise row, or
its premise program; times its weight; kept from the activation threshold on), then each
output: Mamdani outputs clip (implication) each fired rule's set on the output's grid, only
over the set's support, aggregate and defuzzify; weighted outputs (Takagi-Sugeno, singletons,
per-rule sets, Tsukamoto) take the weighted mean or sum of the fired values.  A rule skips the rest of
its premise at the first zero degree (min and product: the partitions overlap in pairs, so a
few rules fire), which is what keeps a 243-rule system to microseconds.  Learned rule centres
are in the compiled sets already: a learned ruleset exports as it was learned.

The function returns a status (``NAME_OK``; ``NAME_OUT_OF_RANGE`` or ``NAME_NAN_INPUT`` under
``out_of_range: error``, outputs NaN; ``NAME_NO_RULE_FIRED`` for an output under
``no_rule_fired: error``, that output NaN; an output with a declared default gets it, status
OK).  Warnings the engine would print are not (a controller has no stderr); the header says so.
No heap, no global mutable state, nothing but ``<math.h>``.  Every input shape, norm, hedge and
defuzzifier of the engine is generated (Tsukamoto by the inverses of its monotonic sets) but
``centroid_exact``, which is refused with a located E084 naming it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from ..compiler.behaviour import compile_behaviour
from ..compiler.tables import (
    AND,
    NOT,
    PUSH,
    RULE_SET,
    BehaviourTables,
    PremiseTables,
    ShapeGroup,
)
from ..dsl.statements import hedge_power
from ..model.declarations import Behaviour, Ruleset
from .c_shapes import HEDGES, INVERSES, SHAPES, SNORMS, TNORMS
from .plan import cannot, selected

__all__ = ["C_KEYWORDS", "STATUSES", "BehaviourC", "behaviour_c", "c_name", "export_c",
           "header_file", "source_file"]

GRID_METHODS = ("centroid", "centroid_midpoint", "centroid_trapezoidal", "mean_of_maximum",
                "smallest_of_maximum", "largest_of_maximum", "bisector")
WEIGHTED_METHODS = ("weighted_average", "weighted_sum", "tsukamoto")
C_KEYWORDS = frozenset((
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else",
    "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long", "register",
    "restrict", "return", "short", "signed", "sizeof", "static", "struct", "switch", "typedef",
    "union", "unsigned", "void", "volatile", "while", "_Bool", "_Complex", "_Imaginary"))
STATUSES = ("OK", "NO_RULE_FIRED", "OUT_OF_RANGE", "NAN_INPUT")


def export_c(ruleset: Ruleset, behaviour: str | None = None, prefix: str | None = None
             ) -> tuple[str, str]:
    """The header and source text of ``behaviour`` (None: the ruleset's only one) as C99,
    its names prefixed by ``prefix`` (default: the behaviour's name); ConfigError E084 at the
    place of a feature with no C counterpart."""
    chosen = _behaviour(ruleset, behaviour)
    name = c_name(prefix or chosen.name)
    unit = behaviour_c(ruleset, chosen, name)
    title = (f"behaviour '{c_comment(chosen.name)}' of ruleset '{c_comment(ruleset.name)}'")
    return header_file(name, title, unit.declarations), source_file(name, unit.shared, unit.code)


def c_name(name: str) -> str:
    """``name``, if it can prefix C identifiers (ValueError otherwise)."""
    if not name.isidentifier() or not name.isascii() or name in C_KEYWORDS:
        raise ValueError(f"the prefix must be a C identifier, not a keyword; found '{name}'")
    return name


@dataclass(frozen=True)
class BehaviourC:
    """A behaviour's C, alone (:func:`export_c`) or beside others in one translation unit
    (a selector's, :mod:`fuzzyengine.interop.c_controllers`): its header's declarations, the
    functions it shares with any behaviour (shapes, hedges, inverses: by name, the same C for
    all) and its own code (norms, tables and ``NAME_infer``)."""

    declarations: list[str]
    shared: dict[str, str]
    code: str


def behaviour_c(ruleset: Ruleset, behaviour: Behaviour, name: str, scope: str = "") -> BehaviourC:
    """``behaviour`` as C named ``name``; ``scope`` starts the names of its norms and tables
    (needed when several behaviours share a translation unit).  E084 as :func:`export_c`."""
    _check(behaviour)
    tables = compile_behaviour(behaviour)
    shared, code = _source(tables, name)
    return BehaviourC(_declarations(behaviour, tables, name), shared, _scoped(code, scope))


def header_file(name: str, title: str, declarations: Sequence[str]) -> str:
    """``NAME.h``: ``declarations`` inside an include guard, under a first line on ``title``."""
    guard = f"{name.upper()}_H"
    return "\n".join([f"/* {name}.h: {title}, exported by fuzzyengine (C99, <math.h> only). */",
                      f"#ifndef {guard}", f"#define {guard}", "", *declarations,
                      f"#endif /* {guard} */", ""])


def source_file(name: str, shared: dict[str, str], code: str) -> str:
    """``NAME.c``: the includes, the shared functions, then ``code``."""
    return "\n".join([f"/* {name}.c: exported by fuzzyengine; see {name}.h. */",
                      "#include <math.h>", f'#include "{name}.h"', "",
                      "/* No fused multiply-adds: the engine rounds every product (gcc's ISO modes "
                      "do not",
                      " * fuse; clang would, by default, moving some memberships by ~1e-8). */",
                      "#if defined(__clang__)", "#pragma STDC FP_CONTRACT OFF", "#endif", "",
                      *shared.values(), code])


def _scoped(code: str, scope: str) -> str:
    """``code`` with ``scope`` before the names of its norms, tables and sizes."""
    if not scope:
        return code
    names = {*re.findall(r"^static const \w+ (\w+)\[", code, re.MULTILINE), "N_RULES",
             "N_COLUMNS", "conjunction", "disjunction", "implication", "aggregation"}
    pattern = r"\b(" + "|".join(sorted(names)) + r")\b"
    return re.sub(pattern, lambda m: scope + m.group(1), code)


def _behaviour(ruleset: Ruleset, name: str | None) -> Behaviour:
    """The behaviour ``name``, or the ruleset's only one."""
    if name is not None:
        return selected(ruleset, name)[0]
    if len(ruleset.behaviours) != 1:
        raise cannot(ruleset.loc, (
            f"to C: one behaviour at a time; ruleset '{ruleset.name}' has "
            f"{', '.join(b.name for b in ruleset.behaviours)} (give --behaviour, or --controller "
            "for a selector with its behaviours)"))
    return ruleset.behaviours[0]


def _check(behaviour: Behaviour) -> None:
    """E084 for the first feature with no C counterpart, at its place."""
    for variable in behaviour.inputs:
        for term in variable.terms:
            if term.shape not in SHAPES:
                raise cannot(term.loc, (
                    f"to C: input term '{variable.name}.{term.name}' is a '{term.shape}' (C "
                    f"export has the input shapes {', '.join(SHAPES)})"))
    for output in behaviour.outputs:
        method = output.defuzzifier.method
        if method not in GRID_METHODS + WEIGHTED_METHODS:
            raise cannot(output.defuzzifier.loc, (
                f"to C: output '{output.name}' is defuzzified by '{method}' (C export has "
                f"{', '.join(GRID_METHODS + WEIGHTED_METHODS)})"))


def c_number(value: float) -> str:
    """A double as C reads it back exactly (Python's repr is the shortest round trip)."""
    if math.isnan(value):
        return "NAN"
    if math.isinf(value):
        return "INFINITY" if value > 0 else "-INFINITY"
    text = repr(float(value))
    return text if any(c in text for c in ".en") else text + ".0"


def _array(ctype: str, name: str, values: Iterable[float], per_line: int = 6) -> str:
    """``static const CTYPE NAME[] = {...};`` (a dummy 0 for an empty table: C has no empty
    arrays)."""
    items = [c_number(v) if ctype == "double" else str(int(v)) for v in values] or ["0"]
    lines = [", ".join(items[k:k + per_line]) for k in range(0, len(items), per_line)]
    body = ",\n    ".join(lines)
    return f"static const {ctype} {name}[{len(items)}] = {{\n    {body}\n}};\n"


def c_comment(text: str) -> str:
    """``text`` safe inside a C block comment."""
    return text.replace("*/", "* /").replace("\n", " ")


def _declarations(behaviour: Behaviour, tables: BehaviourTables, name: str) -> list[str]:
    """The header's sizes, statuses, the inputs and outputs documented, and the prototype."""
    lines = [f"#define {name.upper()}_INPUTS {len(behaviour.inputs)}",
             f"#define {name.upper()}_OUTPUTS {len(behaviour.outputs)}", "",
             "/* Statuses of " + f"{name}_infer. */",
             *(f"#define {name.upper()}_{s} {k}" for k, s in enumerate(STATUSES)), "",
             f"/* in[], in this order (out_of_range: {behaviour.out_of_range.action}):"]
    for k, variable in enumerate(behaviour.inputs):
        low, high = variable.universe
        about = f" - {c_comment(variable.description)}" if variable.description else ""
        lines.append(f" *   in[{k}] {variable.name} in [{low:g}, {high:g}]{about}")
    lines.append(" * out[], in this order:")
    for k, output in enumerate(behaviour.outputs):
        low, high = output.universe
        policy = output.no_rule_fired
        fired = (f"default {policy.value:g}" if policy.action == "default" else "error")
        about = f" - {c_comment(output.description)}" if output.description else ""
        lines.append(f" *   out[{k}] {output.name} in [{low:g}, {high:g}], "
                     f"{output.defuzzifier.method}, no rule fired: {fired}{about}")
    return [*lines,
            " * Returns OK, or: OUT_OF_RANGE / NAN_INPUT (out_of_range: error; every out[] NaN),",
            " * NO_RULE_FIRED (an output under no_rule_fired: error; that out[] NaN).",
            " * The engine's warnings (warn: true) are not given: check the status. */",
            f"int {name}_infer(const double in[{name.upper()}_INPUTS], "
            f"double out[{name.upper()}_OUTPUTS]);", ""]


def _source(tables: BehaviourTables, name: str) -> tuple[dict[str, str], str]:
    """The shared functions (by name) and the behaviour's own code: norms, tables, infer."""
    upper = name.upper()
    inputs, premises = tables.inputs, tables.premises
    n_cols, n_rules = inputs.ones_column + 1, tables.n_rules
    shared = {f"mf_{shape}": f"static double mf_{shape}(double x, const double *p, double h) "
                             f"{{{SHAPES[shape]}\n}}\n"
              for shape in sorted({g.shape for g in inputs.groups})}
    used_hedges = sorted(h for h in {h for hs in inputs.derived_hedges for h in hs}
                         | {h for out in tables.outputs for _, hs in out.rule_hedges for h in hs}
                         if hedge_power(h) is None)
    shared.update({f"hedge_{hedge}": f"static double hedge_{hedge}(double x) "
                                     f"{{ {HEDGES[hedge]} }}\n" for hedge in used_hedges})
    shared.update({f"inverse_{shape}": f"static double inverse_{shape}(double y, const double *p, "
                                       f"double h) {{\n    {INVERSES[shape]}\n}}\n"
                   for shape in sorted({t for out in tables.outputs if out.method == "tsukamoto"
                                        for t in out.term_shapes})})
    parts = [f"#define N_RULES {n_rules}", f"#define N_COLUMNS {n_cols}", ""]
    infer = _infer(tables, name, upper)
    norms = {"conjunction": (premises.conjunction, TNORMS),
             "disjunction": (premises.disjunction, SNORMS),
             "implication": (tables.consequents.implication, TNORMS),
             "aggregation": (tables.consequents.aggregation, SNORMS)}
    for role, (norm, table) in norms.items():
        if f"{role}(" in infer:  # C warns of unused functions
            parts.append(f"static double {role}(double a, double b) {{ /* {norm} */\n"
                         f"    {table[norm]}\n}}\n")
    tables_c = [_array("double", "UNIVERSE", inputs.universes.ravel()),
                *_membership_tables(tables), *_premise_tables(tables)]
    for o in range(len(tables.outputs)):
        tables_c += _output_tables(tables, o)
    parts += [text for text in tables_c  # the tables the function reads (C warns of others)
              if re.search(rf"\b{text.split()[3].partition('[')[0]}\b", infer)]
    parts.append(infer)
    return shared, "\n".join(parts)


def _membership_tables(tables: BehaviourTables) -> list[str]:
    """Per shape group: its columns, inputs, parameters and heights."""
    parts = []
    for k, group in enumerate(tables.inputs.groups):
        parts += [_array("int", f"G{k}_COLUMN", group.columns),
                  _array("int", f"G{k}_INPUT", group.inputs),
                  _array("double", f"G{k}_PARAMS", _params(group).ravel()),
                  _array("double", f"G{k}_HEIGHT", group.heights)]
    return parts


def _params(group: ShapeGroup) -> np.ndarray:
    """A group's parameters (k, arity), a discrete group's with a column of NaN after its
    points (the end of the longest list; c_shapes.py)."""
    params = np.asarray(group.params, dtype=float)
    if group.shape != "discrete":
        return params
    return np.hstack([params, np.full((len(params), 1), np.nan)])


def _premise_tables(tables: BehaviourTables) -> list[str]:
    """The conjunctive rules' premise rows (columns, ones left out), the programs, weights."""
    premises, ones = tables.premises, tables.inputs.ones_column
    conjunctive = np.flatnonzero(premises.conjunctive)
    columns, starts = [], [0]
    for rule in conjunctive:
        columns += [int(c) for c in premises.premise[rule] if c != ones]
        starts.append(len(columns))
    parts = [_array("int", "CONJ_RULE", conjunctive, 12), _array("int", "CONJ_START", starts, 12),
             _array("int", "CONJ_COLUMN", columns, 12), _array("double", "WEIGHT", premises.weights)]
    if len(premises.program_rules):  # (C warns of unused tables)
        program = np.asarray(premises.program).reshape(-1, 2)
        parts += [_array("int", "PROG_RULE", premises.program_rules, 12),
                  _array("int", "PROG_START", premises.program_starts, 12),
                  _array("int", "PROG_OP", program[:, 0], 12),
                  _array("int", "PROG_ARG", program[:, 1], 12)]
    return parts


def _output_tables(tables: BehaviourTables, o: int) -> list[str]:
    """One output's tables: grid, each rule's set window (or the whole row for the folds of
    S-norms other than max and sum), or the weighted method's values."""
    out = tables.outputs[o]
    parts = [_array("int", f"O{o}_RULE_TERM", out.rule_term, 12)]
    if out.method in GRID_METHODS:
        parts.append(_array("double", f"O{o}_GRID", out.grid))
        if tables.consequents.aggregation in ("max", "unbounded_sum"):
            parts += [_array("int", f"O{o}_WSTART", out.window_start, 12),
                      _array("double", f"O{o}_WINDOW", np.asarray(out.window).ravel())]
        else:
            lo, hi = tables.consequents.grid_offsets[o], tables.consequents.grid_offsets[o + 1]
            parts.append(_array("double", f"O{o}_SET",
                                np.asarray(tables.consequents.rule_grid[:, lo:hi]).ravel()))
    else:
        parts.append(_array("double", f"O{o}_CENTRE", out.term_centres))
        parts.append(_array("double", f"O{o}_OWN", tables.consequents.centres[:, o]))
        if tables.kind == "takagi_sugeno":
            parts.append(_array("double", f"O{o}_VALUES", np.asarray(out.term_values).ravel()))
        if out.method == "tsukamoto":
            parts += [_array("double", f"O{o}_TERM_PARAMS", [v for p in out.term_params for v in p]),
                      _array("double", f"O{o}_TERM_HEIGHT", out.term_heights)]
    return parts


def _hedged(hedges: Sequence[str], value: str) -> str:
    """``value`` under ``hedges`` applied right to left (a power hedge ``^h``: ``pow``)."""
    for hedge in reversed(hedges):
        exponent = hedge_power(hedge)
        value = f"hedge_{hedge}({value})" if exponent is None else \
            f"pow({value}, {c_number(exponent)})"
    return value


def _infer(tables: BehaviourTables, name: str, upper: str) -> str:
    """The infer function: policies, memberships, degrees, every output."""
    action = tables.inputs.range_action
    lines = [f"int {name}_infer(const double in[{upper}_INPUTS], double out[{upper}_OUTPUTS]) {{",
             f"    double x[{upper}_INPUTS], m[N_COLUMNS], d[N_RULES];",
             "    int i, k, r, any_nan = 0, status = " + f"{upper}_OK;",
             f"    for (i = 0; i < {upper}_INPUTS; i++) if (isnan(in[i])) any_nan = 1;"]
    if action != "evaluate":  # a NaN anywhere first, as the engine checks the whole row
        lines += ["    if (any_nan) {",
                  f"        for (k = 0; k < {upper}_OUTPUTS; k++) out[k] = NAN;",
                  f"        return {upper}_NAN_INPUT;", "    }"]
    lines += [f"    for (i = 0; i < {upper}_INPUTS; i++) {{", "        double v = in[i];"]
    if action == "error":
        lines += ["        if (v < UNIVERSE[2 * i] || v > UNIVERSE[2 * i + 1]) {",
                  f"            for (k = 0; k < {upper}_OUTPUTS; k++) out[k] = NAN;",
                  f"            return {upper}_OUT_OF_RANGE;", "        }"]
    elif action == "clamp":
        lines += ["        if (v < UNIVERSE[2 * i]) v = UNIVERSE[2 * i];",
                  "        if (v > UNIVERSE[2 * i + 1]) v = UNIVERSE[2 * i + 1];"]
    lines += ["        x[i] = v;", "    }"]
    if action == "evaluate":
        lines += ["    if (any_nan) {",
                  *_no_fire_all(tables, upper),
                  "        return status;", "    }"]
    lines += _membership_code(tables)
    lines += _premise_code(tables)
    for o in range(len(tables.outputs)):
        lines += _output_code(tables, o, upper)
    lines += ["    (void)any_nan; (void)r;", "    return status;", "}", ""]
    return "\n".join(lines)


def _membership_code(tables: BehaviourTables) -> list[str]:
    inputs = tables.inputs
    lines = []
    for k, group in enumerate(inputs.groups):
        arity = _params(group).shape[1]
        lines += [f"    for (k = 0; k < {len(group.columns)}; k++)",
                  f"        m[G{k}_COLUMN[k]] = mf_{group.shape}(x[G{k}_INPUT[k]], "
                  f"G{k}_PARAMS + {arity} * k, G{k}_HEIGHT[k]);"]
    first = int(inputs.term_offsets[-1])
    for j, (base, hedges) in enumerate(zip(inputs.derived_base, inputs.derived_hedges,
                                           strict=True)):
        lines.append(f"    m[{first + j}] = {_hedged(hedges, f'm[{int(base)}]')};")
    lines.append(f"    m[{inputs.ones_column}] = 1.0;")
    return lines


def _premise_code(tables: BehaviourTables) -> list[str]:
    premises = tables.premises
    skips = premises.conjunction in ("min", "product")  # T(0, b) = 0 for these, exactly
    lines = ["    for (r = 0; r < N_RULES; r++) d[r] = 0.0;",
             f"    for (k = 0; k < {int(premises.conjunctive.sum())}; k++) {{",
             "        double v = CONJ_START[k] < CONJ_START[k + 1] ? m[CONJ_COLUMN[CONJ_START[k]]] "
             ": 1.0;",
             "        for (i = CONJ_START[k] + 1; i < CONJ_START[k + 1]"
             + (" && v > 0.0" if skips else "") + "; i++)",
             "            v = conjunction(v, m[CONJ_COLUMN[i]]);",
             "        d[CONJ_RULE[k]] = v;", "    }"]
    if len(premises.program_rules):
        depth = _stack_depth(premises)
        lines += [f"    for (k = 0; k < {len(premises.program_rules)}; k++) {{",
                  f"        double stack[{depth}]; int top = 0;",
                  "        for (i = PROG_START[k]; i < PROG_START[k + 1]; i++) {",
                  "            int op = PROG_OP[i], arg = PROG_ARG[i];",
                  f"            if (op == {PUSH}) stack[top++] = m[arg];",
                  f"            else if (op == {NOT}) stack[top - 1] = 1.0 - stack[top - 1];",
                  "            else {",
                  "                double v = stack[top - arg]; int j;",
                  "                for (j = top - arg + 1; j < top; j++)",
                  f"                    v = op == {AND} ? conjunction(v, stack[j]) "
                  ": disjunction(v, stack[j]);",
                  "                top -= arg; stack[top++] = v;", "            }", "        }",
                  "        d[PROG_RULE[k]] = stack[0];", "    }"]
    threshold = c_number(premises.threshold)
    lines += ["    for (r = 0; r < N_RULES; r++) {",
              "        double w = d[r] > 0.0 ? d[r] * WEIGHT[r] : 0.0;",
              f"        d[r] = (w > 0.0 && w >= {threshold}) ? w : 0.0;", "    }"]
    return lines


def _stack_depth(premises: PremiseTables) -> int:
    """The deepest any rule's premise program takes the stack (each starts empty)."""
    program = np.asarray(premises.program).reshape(-1, 2)
    deepest = 1
    for start, end in pairwise(premises.program_starts):
        top = 0
        for op, arg in program[start:end]:
            top += 1 if op == PUSH else 0 if op == NOT else 1 - int(arg)
            deepest = max(deepest, top)
    return deepest


def _degree(tables: BehaviourTables, o: int) -> list[str]:
    """``double g``: rule r's degree with the output's consequent hedges, in a switch."""
    hedged = tables.outputs[o].rule_hedges
    if not hedged:
        return ["            double g = d[r];"]
    lines = ["            double g = d[r];", "            switch (r) {"]
    lines += [f"            case {rule}: g = {_hedged(hedges, 'g')}; break;"
              for rule, hedges in hedged]
    return [*lines, "            default: break;", "            }"]


def _output_code(tables: BehaviourTables, o: int, upper: str) -> list[str]:
    out = tables.outputs[o]
    lines = [f"    {{ /* output {o}: {out.name}, {out.method} */", "        double raw = NAN;"]
    if out.method in GRID_METHODS:
        lines += _grid_code(tables, o)
    else:
        lines += _weighted_code(tables, o)
    if out.no_fire_action == "error":
        lines += [f"        if (isnan(raw)) status = {upper}_NO_RULE_FIRED;"]
    else:
        lines += [f"        if (isnan(raw)) raw = {c_number(out.no_fire_value)};"]
    return [*lines, f"        out[{o}] = raw;", "    }"]


def _no_fire_all(tables: BehaviourTables, upper: str) -> list[str]:
    """Every output as when no rule fired (a NaN input under ``evaluate``)."""
    lines = []
    for o, out in enumerate(tables.outputs):
        if out.no_fire_action == "error":
            lines += [f"        out[{o}] = NAN; status = {upper}_NO_RULE_FIRED;"]
        else:
            lines += [f"        out[{o}] = {c_number(out.no_fire_value)};"]
    return lines


def _grid_code(tables: BehaviourTables, o: int) -> list[str]:
    out = tables.outputs[o]
    points = len(out.grid)
    lines = [f"        double acc[{points}];", "        int p;",
             f"        for (p = 0; p < {points}; p++) acc[p] = 0.0;",
             "        for (r = 0; r < N_RULES; r++) {",
             f"            if (!(d[r] > 0.0) || O{o}_RULE_TERM[r] < {RULE_SET}) continue;",
             "            {", *_degree(tables, o)]
    if tables.consequents.aggregation in ("max", "unbounded_sum"):
        width = np.asarray(out.window).shape[1]
        lines += [f"            const double *set = O{o}_WINDOW + {width} * r;",
                  f"            for (p = 0; p < {width} && O{o}_WSTART[r] + p < {points}; p++)",
                  f"                acc[O{o}_WSTART[r] + p] = aggregation(acc[O{o}_WSTART[r] + p], "
                  "implication(g, set[p]));"]
    else:
        lines += [f"            const double *set = O{o}_SET + {points} * r;",
                  f"            for (p = 0; p < {points}; p++)",
                  "                acc[p] = aggregation(acc[p], implication(g, set[p]));"]
    lines += ["            }", "        }"]
    grid = f"O{o}_GRID"
    if out.method in ("centroid", "centroid_midpoint", "centroid_trapezoidal"):
        moments = (f"num += acc[p] * {grid}[p]; den += acc[p];"
                   if out.method != "centroid_trapezoidal" else  # the ends weigh half
                   f"double w = (p == 0 || p == {points - 1}) ? 0.5 : 1.0; "
                   f"num += acc[p] * (w * {grid}[p]); den += acc[p] * w;")
        lines += ["        { double num = 0.0, den = 0.0;",
                  f"          for (p = 0; p < {points}; p++) {{ {moments} }}",
                  "          if (den != 0.0) raw = num / den; }"]
    elif out.method == "bisector":
        lines += _bisector_code(grid, points)
    else:
        pick = {"mean_of_maximum": "mean", "smallest_of_maximum": "first",
                "largest_of_maximum": "last"}[out.method]
        lines += ["        { double top = 0.0, sum = 0.0; int count = 0;",
                  f"          for (p = 0; p < {points}; p++) if (acc[p] > top) top = acc[p];",
                  f"          for (p = 0; p < {points}; p++) if (top > 0.0 && acc[p] == top) {{",
                  *({"mean": ["              sum += " + grid + "[p]; count++;"],
                     "first": ["              if (count == 0) sum = " + grid + "[p];",
                               "              count++;"],
                     "last": ["              sum = " + grid + "[p]; count = 1;"]}[pick]),
                  "          }",
                  "          if (count > 0) raw = " + ("sum / count" if pick == "mean" else "sum")
                  + "; }"]
    return lines


def _bisector_code(grid: str, points: int) -> list[str]:
    """The bisector (fuzzylite's) as :func:`~fuzzyengine.fuzzy.defuzzifiers.bisector` computes it:
    the mean of the grid points where |cumsum / total - 1/2| is smallest (with mu > 0 when
    that gap is 1/2: a spike is its one point)."""
    return ["        { double area[" + str(points) + "], total = 0.0, best = INFINITY, "
            "sum = 0.0; int count = 0;",
            f"          for (p = 0; p < {points}; p++) {{ total += acc[p]; area[p] = total; }}",
            "          if (total != 0.0) {",
            f"            for (p = 0; p < {points}; p++) {{",
            "              double gap = fabs(area[p] / total - 0.5);",
            "              if (gap < best) best = gap; }",
            f"            for (p = 0; p < {points}; p++) {{",
            "              double gap = fabs(area[p] / total - 0.5);",
            "              if (gap == best && (best < 0.5 || acc[p] > 0.0)) "
            f"{{ sum += {grid}[p]; count++; }} }}",
            "            if (count > 0) raw = sum / count; } }"]


def _weighted_code(tables: BehaviourTables, o: int) -> list[str]:
    out = tables.outputs[o]
    terms = max(len(out.term_names), 1)
    slot = f"merged[O{o}_RULE_TERM[r]]"  # a named term's firings merge by the aggregation
    merge = f"{slot} + g" if tables.consequents.aggregation == "unbounded_sum" \
        else f"aggregation({slot}, g)"
    lines = [f"        double merged[{terms}], num = 0.0, den = 0.0; int t;",
             f"        for (t = 0; t < {terms}; t++) merged[t] = 0.0;",
             "        for (r = 0; r < N_RULES; r++) {",
             f"            if (!(d[r] > 0.0) || O{o}_RULE_TERM[r] < 0) continue;",
             "            {", *_degree(tables, o),
             f"            {slot} = {merge};",
             "            }", "        }",
             f"        for (t = 0; t < {len(out.term_names)}; t++) {{",
             "            if (!(merged[t] > 0.0)) continue;"]
    if tables.kind == "takagi_sugeno":
        width = len(tables.input_names) + 1
        lines += ["            { double z = 0.0;",
                  f"              for (i = 0; i < {width - 1}; i++)",
                  f"                  z += x[i] * O{o}_VALUES[{width} * t + i];",
                  f"              z += O{o}_VALUES[{width} * t + {width - 1}];",
                  "              num += merged[t] * z; den += merged[t]; }", "        }"]
    elif out.method == "tsukamoto":  # z: where the term reaches its degree
        lines += ["            { double z = NAN;", "              switch (t) {"]
        offset = 0
        for t, (shape, params) in enumerate(zip(out.term_shapes, out.term_params, strict=True)):
            lines.append(f"              case {t}: z = inverse_{shape}(merged[t], "
                         f"O{o}_TERM_PARAMS + {offset}, O{o}_TERM_HEIGHT[t]); break;")
            offset += len(params)
        lines += ["              default: break;", "              }",
                  "              num += merged[t] * z; den += merged[t]; }", "        }"]
    else:
        lines += [f"            num += merged[t] * O{o}_CENTRE[t]; den += merged[t];", "        }"]
    lines += ["        for (r = 0; r < N_RULES; r++) {",
              f"            if (!(d[r] > 0.0) || O{o}_RULE_TERM[r] != {RULE_SET}) continue;",
              "            {", *_degree(tables, o),
              f"            num += g * O{o}_OWN[r]; den += g;", "            }", "        }",
              "        if (den != 0.0) raw = "
              + ("num;" if out.method == "weighted_sum" else "num / den;")]
    return lines
