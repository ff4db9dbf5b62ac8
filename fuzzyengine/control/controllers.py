"""Controllers: what turns a robot's inputs into actions, made from a ruleset by name.

A controller is one of three things a ruleset declares:

- a fuzzy behaviour of ``behaviours:`` (:class:`BehaviourController`; one robot takes the
  single-sample fast path :func:`~fuzzyengine.inference.evaluation.infer_one`);
- an expression behaviour of the ``controllers:`` section (:class:`ExpressionController`):
  declared inputs, ordered named terms and one expression per output, e.g. a virtual force
  field (schemas/controller.schema.json);
- the ``selector:`` over behaviours of either kind (:class:`SelectorController`,
  :mod:`fuzzyengine.control.selector`).

:func:`load_controller` loads a ruleset (validated as usual, including these sections) and
builds the one asked for.  Every controller is used the same way: ``state = c.start(N)``, then
``decision = c.act(inputs, state)`` per step, inputs by name, each (N,) or (N, K).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray
from ..compiler.behaviour import compile_behaviour
from ..compiler.tables import BehaviourTables
from ..config.source import Document, JsonPath, load_document
from ..config.validation import load
from ..errors import ConfigError, Diagnostic, InputError, Location, located
from ..expressions.expression import Expression
from ..inference.evaluation import infer_batch, infer_one
from ..model.declarations import Ruleset
from .selector import RobotRows, Selector, State, broadcast_rows, evaluate_expression, guarded
from .selector_reader import ExpressionReader
from .selector_spec import SelectorSpec, build_selector

__all__ = ["BehaviourController", "Controller", "Decision", "ExpressionBehaviour",
           "ExpressionController", "SelectorController", "build_controllers",
           "check_controllers", "controller_names", "declared_behaviours", "load_controller"]

ROOT: JsonPath = ("controllers",)


@dataclass(frozen=True)
class ExpressionBehaviour:
    """An expression behaviour: inputs (name, is a vector), ordered terms, one expression per
    output, and the ruleset's constants they read."""

    name: str
    inputs: tuple[tuple[str, bool], ...]
    terms: tuple[tuple[str, Expression], ...]
    outputs: tuple[tuple[str, Expression], ...]
    constants: tuple[tuple[str, float], ...] = ()
    description: str = ""
    loc: Location = located()


def check_controllers(document: Document, ruleset: Ruleset) -> list[Diagnostic]:
    """Every problem of the (schema-valid) ``controllers`` section that needs the ruleset."""
    return _read(document, ruleset)[1]


def build_controllers(document: Document, ruleset: Ruleset) -> tuple[ExpressionBehaviour, ...]:
    """The expression behaviours of ``document``; ConfigError if the section has errors."""
    specs, problems = _read(document, ruleset)
    if problems:
        raise ConfigError(problems)
    return specs


def _read(document: Document, ruleset: Ruleset
          ) -> tuple[tuple[ExpressionBehaviour, ...], list[Diagnostic]]:
    reader = ExpressionReader(document, [name for name, _ in ruleset.constants])
    specs = []
    for name, data in document.data.get("controllers", {}).items():
        path = (*ROOT, name)
        if ruleset.behaviour(name) is not None:
            reader.report(path, "E702", f"controller '{name}' has the name of a behaviour; "
                          "controllers and behaviours are chosen by name, so rename one")
        inputs = reader.inputs((*path, "inputs"))
        scope = dict(inputs)
        taken = dict.fromkeys(inputs, f"an input of controller '{name}'")
        terms = reader.bindings((*path, "terms"), scope, taken, "a term") \
            if "terms" in data else []
        outputs = []
        for output in data["outputs"]:
            where = (*path, "outputs", output)
            if reader.define(where, output, taken):
                expr = reader.expression(where, scope)
                outputs += [(output, expr)] if expr is not None else []
        specs.append(ExpressionBehaviour(
            name, tuple(inputs.items()), tuple(terms), tuple(outputs), ruleset.constants,
            data.get("description", ""), document.locate(path, key=True)))
    return tuple(specs), reader.problems


@dataclass(frozen=True)
class Decision:
    """One step of a controller for N robots: actions (N, outputs), the behaviour each robot
    used (index into the controller's ``behaviours``), the next state, and a trace record."""

    actions: FloatArray
    active: NDArray[np.intp]
    state: State
    record: dict[str, FloatArray]


class Controller(Protocol):
    """What a run needs: declared inputs (name, is a vector), outputs, the names of the
    behaviours it may use, a fresh state, and one step."""

    @property
    def name(self) -> str:
        """The name a run chooses it by."""

    @property
    def inputs(self) -> tuple[tuple[str, bool], ...]:
        """The world names it reads, each with whether it is a vector."""

    @property
    def outputs(self) -> tuple[str, ...]:
        """The action names of its decisions' columns."""

    @property
    def behaviours(self) -> tuple[str, ...]:
        """The behaviours a decision's ``active`` indexes."""

    def start(self, count: int) -> State:
        """The state of ``count`` robots at a run's start."""

    def act(self, inputs: Mapping[str, FloatArray], state: State) -> Decision:
        """The actions for every robot."""


class _Stateless:
    """A controller that is one behaviour: no state, always behaviour 0.  Subclasses give
    ``actions``, which a selector also calls on some robots only."""

    name: str
    inputs: tuple[tuple[str, bool], ...]
    outputs: tuple[str, ...]

    @property
    def behaviours(self) -> tuple[str, ...]:
        """Itself."""
        return (self.name,)

    def start(self, count: int) -> State:
        """No state."""
        return {}

    def act(self, inputs: Mapping[str, FloatArray], state: State) -> Decision:
        """The actions of every robot."""
        actions = self.actions(inputs, None)
        return Decision(actions, np.zeros(len(actions), np.intp), state, {})

    def actions(self, inputs: Mapping[str, FloatArray], rows: RobotRows) -> FloatArray:
        """The actions (rows, outputs) on the robots ``rows`` (None: all)."""
        raise NotImplementedError


class BehaviourController(_Stateless):
    """A compiled fuzzy behaviour; its inputs are scalars named like its input variables."""

    def __init__(self, tables: BehaviourTables) -> None:
        self.tables = tables
        self.name = tables.name
        self.inputs = tuple((name, False) for name in tables.input_names)
        self.outputs = tables.output_names

    def actions(self, inputs: Mapping[str, FloatArray], rows: RobotRows) -> FloatArray:
        """Inference on the rows' inputs (one row: the single-sample fast path)."""
        columns = [np.asarray(inputs[name], float) for name in self.tables.input_names]
        x = np.stack(columns if rows is None else [c[rows] for c in columns], axis=1)
        if len(x) == 1:
            return infer_one(self.tables, x[0])[None, :]
        result: FloatArray = infer_batch(self.tables, x)
        return result


class ExpressionController(_Stateless):
    """An expression behaviour: terms in order, then the outputs."""

    def __init__(self, spec: ExpressionBehaviour) -> None:
        self.spec = spec
        self.name = spec.name
        self.inputs = spec.inputs
        self.outputs = tuple(name for name, _ in spec.outputs)
        self.constants = dict(spec.constants)

    def actions(self, inputs: Mapping[str, FloatArray], rows: RobotRows) -> FloatArray:
        """The terms, then the outputs, on the rows' inputs."""
        names = tuple(name for name, _ in self.inputs)
        result: FloatArray = guarded(f"controller '{self.name}'", names, inputs,
                                lambda: self._actions(inputs, names, rows))
        return result

    def _actions(self, inputs: Mapping[str, FloatArray], names: tuple[str, ...], rows: RobotRows
                 ) -> FloatArray:
        env: dict[str, Any] = {**self.constants, **{
            n: inputs[n] if rows is None else np.asarray(inputs[n])[rows] for n in names}}
        count = len(next(iter(inputs.values()))) if rows is None else len(rows)
        for name, expr in self.spec.terms:
            env[name] = evaluate_expression(expr, env)
        return np.stack([broadcast_rows(evaluate_expression(expr, env), count)
                         for _, expr in self.spec.outputs], axis=1)


class SelectorController:
    """A selector over member controllers (behaviours or expression behaviours)."""

    def __init__(self, selector: Selector, members: Mapping[str, _Stateless]) -> None:
        self.selector = selector
        self.name = selector.name
        self.members = dict(members)
        self.outputs = selector.spec.actions
        self.behaviours = selector.behaviours
        declared = dict(selector.spec.inputs)
        for member in self.members.values():
            for name, vector in member.inputs:
                declared.setdefault(name, vector)
        self.inputs = tuple(declared.items())
        self._columns = {name: [m.outputs.index(o) for o in self.outputs]
                         for name, m in self.members.items()}

    def start(self, count: int) -> State:
        """The selector's state variables at their initial values."""
        return self.selector.start(count)

    def act(self, inputs: Mapping[str, FloatArray], state: State) -> Decision:
        """One selector step, asking the members for their actions."""
        def act(name: str, rows: RobotRows) -> FloatArray:
            return self.members[name].actions(inputs, rows)[:, self._columns[name]]
        choice = self.selector.step(inputs, state, act)
        return Decision(choice.actions, choice.chosen, choice.state, choice.record)


def controller_names(ruleset: Ruleset, expressions: tuple[ExpressionBehaviour, ...],
                     selector: SelectorSpec | None) -> dict[str, str]:
    """Every controller a ruleset offers, by name, with its kind (selector first)."""
    names = {selector.name: "selector"} if selector is not None else {}
    names.update({b.name: "behaviour" for b in ruleset.behaviours})
    names.update({e.name: "expression" for e in expressions})
    return names


def declared_behaviours(path: str | Path) -> tuple[str, ...]:
    """The behaviours and expression behaviours of the ruleset at ``path``, in declared
    order: figures colour a run's behaviours by their place here, so a behaviour has one colour
    in every figure of its ruleset's runs, whichever controller ran."""
    data = load_document(path).data
    sections = [data.get(key) for key in ("behaviours", "controllers")] if isinstance(
        data, dict) else []
    return tuple(str(name) for section in sections if isinstance(section, dict)
                 for name in section)


def load_controller(path: str | Path, name: str | None = None) -> Controller:
    """The controller ``name`` of the ruleset at ``path``: its selector, a behaviour or an
    expression behaviour (None: the selector if there is one, else the only controller).

    ConfigError if the ruleset is invalid; InputError if it has no such controller.
    """
    ruleset = load(path)
    document = load_document(path)
    expressions = build_controllers(document, ruleset)
    selector = build_selector(document, ruleset) if "selector" in document.data else None
    names = controller_names(ruleset, expressions, selector)
    chosen = name if name is not None else _default(names, ruleset)
    if chosen not in names:
        raise InputError(f"ruleset '{ruleset.name}' has no controller '{chosen}'; it has "
                         + ", ".join(f"{n} ({kind})" for n, kind in names.items()))
    members = {e.name: ExpressionController(e) for e in expressions}

    def member(member_name: str) -> _Stateless:
        if member_name in members:
            return members[member_name]
        model = ruleset.behaviour(member_name)
        assert model is not None  # the selector's names were checked
        return BehaviourController(compile_behaviour(model))

    if names[chosen] == "selector":
        assert selector is not None
        return SelectorController(Selector(selector),
                                  {b: member(b) for b in selector.behaviours})
    return member(chosen)


def _default(names: dict[str, str], ruleset: Ruleset) -> str:
    selectors = [n for n, kind in names.items() if kind == "selector"]
    if selectors:
        return selectors[0]
    if len(names) == 1:
        return next(iter(names))
    raise InputError(f"ruleset '{ruleset.name}' has several controllers and no selector; "
                     "name one: " + ", ".join(f"{n} ({kind})" for n, kind in names.items()))
