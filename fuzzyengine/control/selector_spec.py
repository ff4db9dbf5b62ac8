"""The declared behaviour selector: a ruleset's ``selector:`` section, checked and frozen.

The schema (``schemas/selector.schema.json``) has checked types and keys; this pass checks
what needs the ruleset: behaviour names, the expressions (:mod:`fuzzyengine.control.selector_reader`:
names, kinds, ranks), and that the selected behaviours give the same actions.  Codes E70x.

A selector reads world ``inputs`` and per-robot ``state``; it may compare its ``candidates``
(behaviours) by the change of a declared ``potential`` under each one's action over one step
(the paper's c_a, c_g from eqs. 27-28), compute step ``terms`` (eq. 29's Π), ``choose`` a
behaviour by the first rule whose test holds, and update its state (eq. 29's Γ recursion).
What each part may read, besides the ruleset's constants:

- ``potential.variables``: inputs, state, earlier variables;
- ``potential.prediction``: inputs, state, the candidate's action, the variables' current
  values and earlier entries (each entry binds its name for the entries after it, so an entry
  named like a variable gives its predicted value; every variable must be predicted);
- ``potential.terms`` and ``potential.value``: the variables and earlier terms;
- ``terms``: inputs, state, candidates (their changes), earlier terms;
- ``choose[].when``: inputs, state, candidates, terms;
- ``state[].update``: inputs, state, candidates, terms and the chosen action.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..config.source import Document, JsonPath
from ..errors import ConfigError, Diagnostic, Location, located, suggest
from ..expressions.expression import Expression
from ..model.declarations import Ruleset
from .selector_reader import ExpressionReader, Scope, data_at

ROOT: JsonPath = ("selector",)
Bindings = tuple[tuple[str, Expression], ...]


@dataclass(frozen=True)
class StateVariable:
    """Per-robot state: its value at a run's start, and its value at the next step."""

    name: str
    initial: float
    update: Expression
    loc: Location = located()


@dataclass(frozen=True)
class ChoiceRule:
    """``behaviour`` is chosen where ``when`` holds (None: always; only the last rule)."""

    behaviour: str
    when: Expression | None
    loc: Location = located()


@dataclass(frozen=True)
class Potential:
    """A potential over declared variables, their one-step prediction under an action, and
    its value: candidate k's change is value(predicted variables) - value(variables now)."""

    variables: Bindings
    prediction: Bindings
    terms: Bindings
    value: Expression


@dataclass(frozen=True)
class SelectorSpec:
    """The selector section (what each part may read: the module docstring)."""

    name: str
    inputs: tuple[tuple[str, bool], ...]
    actions: tuple[str, ...]
    candidates: tuple[tuple[str, str], ...]
    potential: Potential | None
    state: tuple[StateVariable, ...]
    terms: Bindings
    choose: tuple[ChoiceRule, ...]
    constants: tuple[tuple[str, float], ...] = ()
    loc: Location = located()

    @property
    def behaviours(self) -> tuple[str, ...]:
        """Every behaviour the selector runs, candidates first, each once."""
        names = [b for _, b in self.candidates] + [rule.behaviour for rule in self.choose]
        return tuple(dict.fromkeys(names))


def behaviour_outputs(document: Document, ruleset: Ruleset) -> dict[str, tuple[str, ...]]:
    """The output names of every behaviour a selector may run: the fuzzy behaviours and the
    expression controllers of the ``controllers`` section."""
    outputs = {b.name: tuple(o.name for o in b.outputs) for b in ruleset.behaviours}
    for name, spec in document.data.get("controllers", {}).items():
        outputs.setdefault(name, tuple(spec["outputs"]))
    return outputs


def check_selector(document: Document, ruleset: Ruleset) -> list[Diagnostic]:
    """Every problem of the (schema-valid) ``selector`` section that needs the ruleset."""
    return _Reader(document, ruleset).read()[1]


def build_selector(document: Document, ruleset: Ruleset) -> SelectorSpec:
    """The frozen selector of ``document``; ConfigError if it has errors."""
    spec, problems = _Reader(document, ruleset).read()
    if any(problem.severity == "error" for problem in problems):
        raise ConfigError(problems)
    return spec


class _Reader(ExpressionReader):
    """Reads the selector section in scope order, collecting every problem."""

    def __init__(self, document: Document, ruleset: Ruleset) -> None:
        super().__init__(document, [name for name, _ in ruleset.constants])
        self.ruleset = ruleset
        self.outputs = behaviour_outputs(document, ruleset)

    def read(self) -> tuple[SelectorSpec, list[Diagnostic]]:
        data = self.document.data["selector"]
        self.check_name(data["name"])
        inputs = self.inputs((*ROOT, "inputs"))
        taken = dict.fromkeys(inputs, "an input of the selector")
        candidates = tuple(data.get("candidates", {}).items())
        rules = self.chosen_by_name(data["choose"], dict(candidates))
        actions = self.actions(candidates, rules)
        taken.update(dict.fromkeys(actions, "an action (an output of its behaviours)"))
        state_names = [n for n in data.get("state", {})
                       if self.define((*ROOT, "state", n), n, taken)]
        taken.update(dict.fromkeys(state_names, "a state variable"))
        scope: Scope = {**inputs, **dict.fromkeys(state_names, False)}
        potential = self.potential(scope, actions, dict(taken), bool(candidates))
        for name, _ in candidates:
            if self.define((*ROOT, "candidates", name), name, taken):
                taken[name] = "a candidate"
                scope[name] = False
        terms = tuple(self.bindings((*ROOT, "terms"), scope, taken, "a selector term")) \
            if "terms" in data else ()
        choose = self.choose(rules, scope)
        self.unchosen(candidates, rules)
        scope.update(dict.fromkeys(actions, False))
        state = tuple(self.state_variable(name, scope) for name in state_names)
        spec = SelectorSpec(data["name"], tuple(inputs.items()), actions, candidates, potential,
                            tuple(s for s in state if s is not None), terms, choose,
                            self.ruleset.constants, self.document.locate(ROOT, key=True))
        return spec, self.problems

    def check_name(self, name: str) -> None:
        if name in self.outputs:
            self.report((*ROOT, "name"), "E702", f"the selector's name '{name}' is already the "
                        "name of a behaviour or controller; controllers are chosen by name, so "
                        "give it another", key=False)

    def behaviour(self, path: JsonPath, name: str) -> bool:
        if name in self.outputs:
            return True
        self.report(path, "E701", f"no behaviour or controller '{name}' in the ruleset"
                    + suggest(name, self.outputs, "its behaviours and controllers"), key=False)
        return False

    def chosen_by_name(self, rules: list[dict[str, Any]], candidates: dict[str, str]
                       ) -> list[dict[str, Any]]:
        """The choice rules, a rule naming a ``candidate`` given its behaviour (None, and E711,
        for no such candidate).  Naming the candidate makes swapping a behaviour one edit: an
        including file replaces the candidate, and the rule follows."""
        named = []
        for i, rule in enumerate(rules):
            if "candidate" not in rule:
                named.append(rule)
                continue
            named.append({**rule, "behaviour": candidates.get(rule["candidate"])})
            if rule["candidate"] not in candidates:
                self.report((*ROOT, "choose", i, "candidate"), "E711",
                            f"no candidate '{rule['candidate']}' in the selector"
                            + suggest(rule["candidate"], candidates, "its candidates"),
                            key=False)
        return named

    def actions(self, candidates: tuple[tuple[str, str], ...], choose: list[dict[str, Any]]
                ) -> tuple[str, ...]:
        """The outputs every selected behaviour gives (E706 if they differ)."""
        named = [((*ROOT, "candidates", key), name) for key, name in candidates]
        named += [((*ROOT, "choose", i, "candidate" if "candidate" in rule else "behaviour"),
                   rule["behaviour"]) for i, rule in enumerate(choose)
                  if rule["behaviour"] is not None]
        known = [(path, name) for path, name in named if self.behaviour(path, name)]
        if not known:
            return ()
        first = known[0][1]
        actions = self.outputs[first]
        for path, name in known[1:]:
            if set(self.outputs[name]) != set(actions):
                self.report(path, "E706", f"behaviour '{name}' gives "
                            f"{', '.join(self.outputs[name])}, but '{first}' gives "
                            f"{', '.join(actions)}: a selector's behaviours must give the same "
                            "actions", key=False)
        return actions

    def potential(self, scope: Scope, actions: tuple[str, ...], taken: dict[str, str],
                  wanted: bool) -> Potential | None:
        """The potential (E708 unless declared exactly when there are candidates)."""
        data = self.document.data["selector"]
        path = (*ROOT, "potential")
        if "potential" in data and not wanted:
            self.report(path, "E708", "a potential is declared, but there are no "
                        "'candidates' to compare by it")
            return None
        if wanted and "potential" not in data:
            self.report((*ROOT, "candidates"), "E708", "candidates are compared by the change "
                        "of a potential, but no 'potential' is declared")
            return None
        if not wanted:
            return None
        taken["value"] = "the name of the potential's value"
        variables = self.bindings((*path, "variables"), dict(scope), taken, "a potential variable")
        ranks = {name: expr.vector for name, expr in variables}
        prediction = self.prediction(path, {**scope, **dict.fromkeys(actions, False), **ranks},
                                     taken, ranks)
        inner: Scope = dict(ranks)
        terms = self.bindings((*path, "terms"), inner, taken, "a potential term") \
            if "terms" in data["potential"] else []
        value = self.expression((*path, "value"), inner)
        if value is None:
            return None
        return Potential(tuple(variables), prediction, tuple(terms), value)

    def prediction(self, path: JsonPath, scope: Scope, taken: dict[str, str],
                   ranks: dict[str, bool]) -> tuple[tuple[str, Expression], ...]:
        """Prediction entries in order; each variable predicted, with its own rank (E707)."""
        where = (*path, "prediction")
        helpers = {k: v for k, v in taken.items() if k not in ranks}
        entries = self.bindings(where, scope, helpers, "a prediction entry")
        given = dict(entries)
        for name, vector in ranks.items():
            if name not in data_at(self.document, where):
                self.report(where, "E707", f"potential variable '{name}' has no prediction: "
                            "declare how it changes over one step under a candidate action")
            elif name in given and given[name].vector != vector:
                rank = "a vector" if vector else "one value per robot"
                self.report((*where, name), "E704", f"the prediction of '{name}' must be "
                            f"{rank}, like its current value", key=False)
        taken.update({k: v for k, v in helpers.items() if k not in taken})
        return tuple(entries)

    def choose(self, rules: list[dict[str, Any]], scope: Scope) -> tuple[ChoiceRule, ...]:
        """The choice rules (E705: only the last, and the last must, have no 'when')."""
        result = []
        for i, rule in enumerate(rules):
            path = (*ROOT, "choose", i)
            last = i == len(rules) - 1
            if ("when" in rule) == last:
                self.report(path, "E705", "the last choice rule must have no 'when' (it is "
                            "chosen where no other holds)" if last else "only the last choice "
                            "rule may leave out 'when' (the rules after it could never hold)",
                            key=False)
            when = self.expression((*path, "when"), scope, condition=True) if "when" in rule \
                else None
            if "when" not in rule or when is not None:
                result.append(ChoiceRule(rule["behaviour"], when, self.document.locate(path)))
        return tuple(result)

    def unchosen(self, candidates: tuple[tuple[str, str], ...], rules: list[dict[str, Any]]
                 ) -> None:
        """W710 for a candidate that no choice rule chooses: its action is compared, another
        acts, a mismatch an include makes easily (a mapping such as ``candidates`` merges key
        by key, a list such as ``choose`` is replaced whole)."""
        chosen = [rule["behaviour"] for rule in rules if rule["behaviour"] is not None]
        for key, name in candidates:
            if name in self.outputs and name not in chosen:   # (an unknown one is E701)
                self.problems.append(self.document.diagnostic(
                    (*ROOT, "candidates", key), "W710",
                    f"candidate '{key}' is behaviour '{name}', which no choose: rule chooses "
                    f"(they choose {', '.join(dict.fromkeys(chosen))}): the potential compares "
                    f"the action of '{name}', but another behaviour acts; choose it in "
                    f"choose: as {{candidate: {key}}} (an included choose: list is replaced "
                    "whole, not merged)",
                    severity="warning"))

    def state_variable(self, name: str, scope: Scope) -> StateVariable | None:
        path = (*ROOT, "state", name)
        update = self.expression((*path, "update"), scope)
        if update is None:
            return None
        return StateVariable(name, float(data_at(self.document, (*path, "initial"))), update,
                             self.document.locate(path, key=True))
