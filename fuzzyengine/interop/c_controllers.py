"""Export a ruleset's controller as dependency-free C99: a selector (the whole navigator), an
expression controller (the force field) or a fuzzy behaviour, by the names ``run`` knows.

    unit = export_controller("rulesets/navigator/selector.yaml", "navigator")
    unit.header, unit.source   # navigator.h, navigator.c

Inputs come in one array, ``in[]``: the scalars in declared order, then each vector's ``n``
elements (``n``, the sensors' count, is an argument: nothing is sized by it).  An expression
controller is ``void NAME_act(int n, const double in[], double out[])``
(:mod:`fuzzyengine.interop.c_expressions` writes its terms and outputs).  A selector keeps its
state in a caller-owned ``NAME_state`` (its declared state variables and the behaviour chosen
last), set by ``NAME_start``; ``int NAME_step(NAME_state *s, int n, const double in[], double
out[])`` is :meth:`~fuzzyengine.control.selector.Selector.step` for one robot: the candidates'
actions, the potential now and predicted under each, the terms, the first choice rule that
holds, the chosen behaviour's action, the state's update.  Its fuzzy behaviours are their
:func:`~fuzzyengine.interop.c_export.behaviour_c` in the same translation unit, named
``NAME_BEHAVIOUR_infer`` and declared in ``NAME.h``; its expression controllers are static
functions over the selector's ``in[]``.  A behaviour that refuses its inputs (its status not
OK) makes the step return that status, ``out[]`` NaN and the state unchanged, where the engine
raises.  What has no C counterpart is refused with a located E086 (E084 inside a behaviour).
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path

from ..config.source import load_document
from ..config.validation import load
from ..control.controllers import ExpressionBehaviour, build_controllers, controller_names
from ..control.selector_spec import SelectorSpec, build_selector
from ..errors import ConfigError, Diagnostic, InputError, Location
from ..model.declarations import Ruleset
from .c_export import (
    C_KEYWORDS,
    STATUSES,
    behaviour_c,
    c_comment,
    c_name,
    c_number,
    export_c,
    header_file,
    source_file,
)
from .c_expressions import (
    CANNOT_C,
    Binding,
    Emitter,
    Lazy,
    Scalar,
    Scope,
    VectorInput,
    expression_binding,
    support_functions,
)

__all__ = ["ControllerC", "export_controller"]


@dataclass(frozen=True)
class ControllerC:
    """A controller as C: ``NAME.h`` and ``NAME.c``, and the layout they document: the
    scalar inputs, then the vectors, in ``in[]``; the outputs; the behaviours it may choose."""

    name: str
    header: str
    source: str
    scalars: tuple[str, ...]
    vectors: tuple[str, ...]
    outputs: tuple[str, ...]
    behaviours: tuple[str, ...]


def export_controller(path: str | Path, name: str | None = None, prefix: str | None = None
                      ) -> ControllerC:
    """The controller ``name`` of the ruleset at ``path`` (None: its only behaviour, as
    :func:`export_c`) as C99, its names prefixed by ``prefix`` (default: the controller's).

    ConfigError for an invalid ruleset or what C cannot do (E084, E086); InputError if there
    is no such controller; ValueError for a prefix that is no C identifier."""
    ruleset = load(path)
    document = load_document(path)
    expressions = {e.name: e for e in build_controllers(document, ruleset)}
    selector = build_selector(document, ruleset) if "selector" in document.data else None
    names = controller_names(ruleset, tuple(expressions.values()), selector)
    if name is not None and name not in names:
        raise InputError(f"ruleset '{ruleset.name}' has no controller '{name}'; it has "
                         + ", ".join(f"{n} ({kind})" for n, kind in names.items()))
    if name is None or names[name] == "behaviour":
        header, source = export_c(ruleset, name, prefix)
        behaviour = ruleset.behaviour(name) if name else ruleset.behaviours[0]
        assert behaviour is not None
        return ControllerC(prefix or behaviour.name, header, source,
                           tuple(v.name for v in behaviour.inputs), (),
                           tuple(o.name for o in behaviour.outputs), (behaviour.name,))
    cname = c_name(prefix or name)
    if names[name] == "expression":
        return _expression_c(ruleset, expressions[name], cname)
    assert selector is not None
    return _selector_c(ruleset, selector, expressions, cname)


@dataclass(frozen=True)
class _Layout:
    """``in[]``: the scalars by name, then each vector's ``n`` elements."""

    scalars: tuple[str, ...]
    vectors: tuple[str, ...]

    def scope(self) -> dict[str, Binding]:
        """Every input as the emitter reads it."""
        scope: dict[str, Binding] = {name: Scalar(f"in[{k}]")
                                     for k, name in enumerate(self.scalars)}
        for v, name in enumerate(self.vectors):
            scope[name] = VectorInput(self._offset(v))
        return scope

    def _offset(self, v: int) -> str:
        count = len(self.scalars)
        return str(count) if v == 0 else f"{count} + n" if v == 1 else f"{count} + {v} * n"

    def sizes(self, upper: str, outputs: int) -> list[str]:
        """The sizes of ``in[]`` and ``out[]``, as macros."""
        return [f"#define {upper}_SCALARS {len(self.scalars)}",
                f"#define {upper}_VECTORS {len(self.vectors)}",
                f"#define {upper}_INPUTS(n) ({upper}_SCALARS + {upper}_VECTORS * (n))",
                f"#define {upper}_OUTPUTS {outputs}", ""]

    def documented(self, notes: dict[str, str]) -> list[str]:
        """``in[]`` in a comment's lines (``notes``: what to say of an input)."""
        return [" * in[], for vectors of n elements (n >= 0; the world's sensors):",
                *(f" *   in[{k}] {name}{notes.get(name, '')}"
                  for k, name in enumerate(self.scalars)),
                *(f" *   in[{self._offset(v)} + i] {name}[i], i < n{notes.get(name, '')}"
                  for v, name in enumerate(self.vectors))]


def _refuse(loc: Location, message: str) -> ConfigError:
    return ConfigError([Diagnostic(loc, CANNOT_C, f"cannot export to C: {message}")])


def _act_function(spec: ExpressionBehaviour, fname: str, layout: _Layout,
                  outputs: tuple[str, ...], size: str = "") -> str:
    """``void FNAME(int n, const double in[], double out[SIZE])``: the controller's terms and
    ``outputs`` (in that order) over ``layout``; static, without a ``size``."""
    emitter = Emitter(dict(spec.constants))
    scope: Scope = layout.scope()
    for name, expr in spec.terms:
        scope = {**scope, name: expression_binding(emitter, name, expr, scope)}
    given = dict(spec.outputs)
    results = [emitter.expression(given[name], scope) for name in outputs]
    return "\n".join([f"{'' if size else 'static '}void {fname}(int n, const double in[], "
                      f"double out[{size}]) {{", *emitter.lines,
                      *(f"    out[{k}] = {code};" for k, code in enumerate(results)),
                      "    (void)n; (void)in;", "}", ""])


def _about(description: str) -> list[str]:
    """A description in a comment's lines."""
    return [f" * {line}" for line in textwrap.wrap(c_comment(description), 92)]


def _expression_c(ruleset: Ruleset, spec: ExpressionBehaviour, name: str) -> ControllerC:
    inputs = dict(spec.inputs)
    layout = _Layout(tuple(n for n, v in inputs.items() if not v),
                     tuple(n for n, v in inputs.items() if v))
    upper = name.upper()
    outputs = tuple(output for output, _ in spec.outputs)
    declarations = [
        *layout.sizes(upper, len(outputs)),
        f"/* Controller '{c_comment(spec.name)}'.", *_about(spec.description),
        *layout.documented({}), " * out[], in this order:",
        *(f" *   out[{k}] {output} = {c_comment(str(expr))}"
          for k, (output, expr) in enumerate(spec.outputs)),
        " * NaN and infinities propagate as in the engine. */",
        f"void {name}_act(int n, const double in[], double out[{upper}_OUTPUTS]);", ""]
    code = _act_function(spec, f"{name}_act", layout, outputs, f"{upper}_OUTPUTS")
    header = header_file(name, f"controller '{c_comment(spec.name)}' of ruleset "
                               f"'{c_comment(ruleset.name)}'", declarations)
    return ControllerC(name, header, source_file(name, support_functions(code), code),
                       layout.scalars, layout.vectors, outputs, (spec.name,))


def _selector_c(ruleset: Ruleset, spec: SelectorSpec,
                expressions: dict[str, ExpressionBehaviour], name: str) -> ControllerC:
    """The selector, with its behaviours, in one translation unit."""
    upper = name.upper()
    layout, notes = _selector_layout(ruleset, spec, expressions)
    _check_names(spec)
    shared: dict[str, str] = {}
    members, member_declarations = [], []
    for behaviour in spec.behaviours:
        member = f"{name}_{behaviour}"
        if behaviour in expressions:
            members.append(_act_function(expressions[behaviour], f"{member}_act", layout,
                                         spec.actions))
            continue
        model = ruleset.behaviour(behaviour)
        assert model is not None  # the selector's names were checked
        unit = behaviour_c(ruleset, model, member, scope=f"{member}_")
        member_declarations += [f"/* Behaviour '{c_comment(behaviour)}', which {name}_step "
                                "calls (callable on its own too). */", *unit.declarations]
        shared.update(unit.shared)
        members.append(unit.code)
    code = "\n".join([*members, _start(spec, name), _step(ruleset, spec, expressions, name,
                                                            layout)])
    declarations = [
        *layout.sizes(upper, len(spec.actions)),
        f"/* Statuses of {name}_step: OK, or the status of a behaviour that refused its",
        " * inputs (then every out[] is NaN and the state unchanged). */",
        *(f"#define {upper}_{status} {k}" for k, status in enumerate(STATUSES)), "",
        f"/* The behaviours {name}_step chooses from, as {name}_state.active numbers them. */",
        *(f"#define {upper}_BEHAVIOUR_{b.upper()} {i}" for i, b in enumerate(spec.behaviours)),
        f"#define {upper}_BEHAVIOURS {len(spec.behaviours)}", "",
        f"/* Selector '{c_comment(spec.name)}'.", *layout.documented(notes),
        " * out[], in this order: " + ", ".join(spec.actions) + ".",
        " * NaN and infinities propagate as in the engine. */", "",
        f"/* One robot's state: {name}_start sets it, {name}_step updates it. */",
        "typedef struct {",
        *(f"    double {v.name}; /* {c_number(v.initial)} at the start, then "
          f"{c_comment(str(v.update))} */" for v in spec.state),
        "    int active; /* the behaviour chosen at the last step, -1 before the first */",
        f"}} {name}_state;", "",
        f"void {name}_start({name}_state *s);",
        "/* One decision: the chosen behaviour's action in out[], the state updated. */",
        f"int {name}_step({name}_state *s, int n, const double in[], "
        f"double out[{upper}_OUTPUTS]);", "", *member_declarations]
    title = f"selector '{c_comment(spec.name)}' of ruleset '{c_comment(ruleset.name)}'"
    return ControllerC(name, header_file(name, title, declarations),
                       source_file(name, {**shared, **support_functions(code)}, code),
                       layout.scalars, layout.vectors, spec.actions, spec.behaviours)


def _selector_layout(ruleset: Ruleset, spec: SelectorSpec,
                     expressions: dict[str, ExpressionBehaviour]) -> tuple[_Layout, dict[str, str]]:
    """The inputs of the selector and its behaviours (as :class:`SelectorController` orders
    them), and a note on each fuzzy input (the first behaviour reading it, its universe)."""
    declared = dict(spec.inputs)
    notes: dict[str, str] = {}
    for behaviour in spec.behaviours:
        if behaviour in expressions:
            for input_name, vector in expressions[behaviour].inputs:
                if declared.setdefault(input_name, vector) != vector:
                    raise _refuse(expressions[behaviour].loc, (
                        f"controller '{behaviour}' reads '{input_name}' as a "
                        f"{'vector' if vector else 'scalar'}, the selector does not"))
            continue
        model = ruleset.behaviour(behaviour)
        assert model is not None
        for variable in model.inputs:
            if declared.setdefault(variable.name, False):
                raise _refuse(variable.loc, (
                    f"behaviour '{behaviour}' reads '{variable.name}', which the selector "
                    "declares a vector, as one fuzzy input"))
            low, high = variable.universe
            notes.setdefault(variable.name, f" ({behaviour}'s, in [{low:g}, {high:g}])")
    layout = _Layout(tuple(n for n, v in declared.items() if not v),
                     tuple(n for n, v in declared.items() if v))
    return layout, notes


def _check_names(spec: SelectorSpec) -> None:
    """E086 for a state variable that cannot be a field of the state, or behaviours whose
    names are one macro."""
    for variable in spec.state:
        if variable.name in C_KEYWORDS or variable.name == "active":
            raise _refuse(variable.loc, (
                f"state variable '{variable.name}' would be a field of the C state, where "
                f"'{variable.name}' is " + ("a C keyword" if variable.name != "active" else
                                            "the behaviour chosen last") + "; rename it"))
    macros = [b.upper() for b in spec.behaviours]
    if len(set(macros)) < len(macros):
        raise _refuse(spec.loc, "behaviours whose names differ only in case ("
                      + ", ".join(spec.behaviours) + ") would be the same C macro")


def _start(spec: SelectorSpec, name: str) -> str:
    return "\n".join([f"void {name}_start({name}_state *s) {{",
                      *(f"    s->{v.name} = {c_number(v.initial)};" for v in spec.state),
                      "    s->active = -1;", "}", ""])


def _step(ruleset: Ruleset, spec: SelectorSpec, expressions: dict[str, ExpressionBehaviour],
          name: str, layout: _Layout) -> str:
    """``NAME_step``: :meth:`Selector.step` for one robot (the module docstring)."""
    upper = name.upper()
    index = {b: i for i, b in enumerate(spec.behaviours)}
    emitter = Emitter(dict(spec.constants))
    lines = emitter.lines
    scope: Scope = {**layout.scope(), **{v.name: Scalar(f"s->{v.name}") for v in spec.state}}

    def call(behaviour: str, pad: str = "    ") -> list[str]:
        """The statements putting ``behaviour``'s action in ``act[its index]``."""
        member, row = f"{name}_{behaviour}", f"act[{index[behaviour]}]"
        if behaviour in expressions:
            return [f"{pad}{member}_act(n, in, {row});"]
        model = ruleset.behaviour(behaviour)
        assert model is not None
        given = layout.scope()
        values = ", ".join(emitter.read(given[v.name]) for v in model.inputs)
        outputs = [o.name for o in model.outputs]
        prefix = member.upper()
        return [f"{pad}{{", f"{pad}    double x[{prefix}_INPUTS] = {{{values}}}, "
                f"y[{prefix}_OUTPUTS];",
                f"{pad}    int status = {member}_infer(x, y);",
                f"{pad}    if (status != {prefix}_OK) {{",
                f"{pad}        for (int k = 0; k < {upper}_OUTPUTS; k++) out[k] = NAN;",
                f"{pad}        return status;", f"{pad}    }}",
                *(f"{pad}    {row}[{k}] = y[{outputs.index(a)}];"
                  for k, a in enumerate(spec.actions)), f"{pad}}}"]

    candidates = list(dict.fromkeys(b for _, b in spec.candidates))
    for behaviour in candidates:
        lines += call(behaviour)
    if spec.potential is not None:
        scope = _potential(emitter, spec, scope, index)
    for term, expr in spec.terms:
        scope = {**scope, term: expression_binding(emitter, term, expr, scope)}
    rules = [(index[rule.behaviour], None if rule.when is None else
              emitter.expression(rule.when, scope)) for rule in spec.choose]
    for k, (chosen, test) in enumerate(rules):
        otherwise = "else " if k else ""
        lines.append(f"    {otherwise}chosen = {chosen};" if test is None else
                     f"    {otherwise}if ({test}) chosen = {chosen};")
    for behaviour in spec.behaviours:
        if behaviour not in candidates:
            lines += [f"    if (chosen == {index[behaviour]}) {{", *call(behaviour, " " * 8),
                      "    }"]
    lines.append(f"    for (int k = 0; k < {upper}_OUTPUTS; k++) out[k] = act[chosen][k];")
    after = {**scope, **{a: Scalar(f"out[{k}]") for k, a in enumerate(spec.actions)}}
    following = [emitter.local(f"next_{v.name}", emitter.expression(v.update, after))
                 for v in spec.state]
    lines += [f"    s->{v.name} = {value};" for v, value in zip(spec.state, following,
                                                                 strict=True)]
    return "\n".join([f"int {name}_step({name}_state *s, int n, const double in[], "
                      f"double out[{upper}_OUTPUTS]) {{",
                      f"    double act[{len(spec.behaviours)}][{upper}_OUTPUTS];",
                      "    int chosen;", *lines, "    s->active = chosen;", "    (void)n;",
                      f"    return {upper}_OK;", "}", ""])


def _potential(emitter: Emitter, spec: SelectorSpec, scope: Scope, index: dict[str, int]
               ) -> Scope:
    """``scope`` with each candidate's change of the potential: value(predicted under its
    action) - value(now), the potential's variables, terms and value lazily bound."""
    potential = spec.potential
    assert potential is not None
    now = dict(scope)
    for variable, expr in potential.variables:
        now = {**now, variable: expression_binding(emitter, variable, expr, now)}

    def value(source: Scope) -> Lazy:
        rows: Scope = {variable: source[variable] for variable, _ in potential.variables}
        for term, expr in potential.terms:
            rows = {**rows, term: expression_binding(emitter, term, expr, rows)}
        return expression_binding(emitter, "value", potential.value, rows)

    value_now = value(now)
    changes = dict(scope)
    for candidate, behaviour in spec.candidates:
        ahead: Scope = {**now, **{a: Scalar(f"act[{index[behaviour]}][{k}]")
                                  for k, a in enumerate(spec.actions)}}
        for entry, expr in potential.prediction:
            ahead = {**ahead, entry: expression_binding(emitter, entry, expr, ahead)}
        changes[candidate] = _change(emitter, candidate, value(ahead), value_now)
    return changes


def _change(emitter: Emitter, label: str, predicted: Binding, now: Binding) -> Lazy:
    return Lazy(label, False, lambda loop: f"({emitter.read(predicted)} - {emitter.read(now)})")
