"""The declared learning model: a ruleset's ``learning:`` section, checked and frozen.

The schema (``schemas/learning.schema.json``) has checked types and keys; this pass checks what
needs the ruleset: behaviour and output names, per-rule output sets, seed tags, and the
reinforcement and failure expressions (parsed with :mod:`fuzzyengine.expressions.expression`, their names
checked against the behaviour's inputs and the ruleset's constants), and that every number is
finite and not absurdly large (JSON Schema's ``minimum`` lets NaN through, and a rate of 1e200
can only overflow the weights; training checks the weights it computes, :mod:`.loop`).  Codes
E5xx / W5xx.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..config.source import Document, JsonPath
from ..errors import ConfigError, Diagnostic, Location, located, suggest
from ..expressions.expression import Expression, check_names, parse_expression
from ..limits import MAX_MAGNITUDE
from ..model.declarations import Behaviour, Ruleset

ROOT: JsonPath = ("learning", "behaviours")


@dataclass(frozen=True)
class ExplorationSchedule:
    """How an action's exploration σ goes from its declared value to ``final`` over an agent's
    first ``over_steps`` learning steps (``kind``: a curve of :data:`~.updates.SCHEDULES`)."""

    kind: str
    final: float
    over_steps: int


@dataclass(frozen=True)
class ActionSpec:
    """One learned output: eq. 26's F, K, g, the exploration noise σ (0: none) at the first
    step and its schedule (None: constant), and r_m."""

    output: str
    F: float
    K: float
    g: float
    sigma: float
    reinforcement: Expression
    loc: Location = located()
    schedule: ExplorationSchedule | None = None


@dataclass(frozen=True)
class FailureSpec:
    """A named condition that ends a trial as a failure."""

    name: str
    condition: Expression
    loc: Location = located()


@dataclass(frozen=True)
class BehaviourLearning:
    """How one behaviour learns (every field declared in the ruleset; see the schema)."""

    behaviour: str
    mapping: str
    prediction: str
    xi: float
    alpha: float
    beta: float
    gamma: float
    rho: float
    lam: float
    critic_init: tuple[float, float]
    failure_prediction: str
    previous_prediction: str
    zero_tolerance: float
    seeds: tuple[tuple[str, str], ...]
    actions: tuple[ActionSpec, ...]
    failures: tuple[FailureSpec, ...]
    loc: Location = located()


@dataclass(frozen=True)
class LearningSpec:
    """The learning section: per-behaviour specs and the constants their expressions read."""

    behaviours: tuple[BehaviourLearning, ...]
    constants: tuple[tuple[str, float], ...] = ()

    def behaviour(self, name: str) -> BehaviourLearning | None:
        """The learning of behaviour ``name``, or None."""
        return next((b for b in self.behaviours if b.behaviour == name), None)


def check_learning(document: Document, ruleset: Ruleset) -> list[Diagnostic]:
    """Every problem of the (schema-valid) ``learning`` section that needs the ruleset."""
    return _Reader(document, ruleset).read()[1]


def build_learning(document: Document, ruleset: Ruleset) -> LearningSpec:
    """The frozen learning spec of ``document``; ConfigError if it has errors."""
    spec, problems = _Reader(document, ruleset).read()
    if any(p.severity == "error" for p in problems):
        raise ConfigError(problems)
    return spec


class _Reader:
    """Reads the learning section, collecting every problem."""

    def __init__(self, document: Document, ruleset: Ruleset) -> None:
        self.document = document
        self.ruleset = ruleset
        self.constants = [name for name, _ in ruleset.constants]
        self.problems: list[Diagnostic] = []

    def report(self, path: JsonPath | Location, code: str, message: str, *, key: bool = True,
               severity: str = "error") -> None:
        where = path if isinstance(path, Location) else self.document.locate(path, key=key)
        self.problems.append(Diagnostic(where, code, message, severity))

    def read(self) -> tuple[LearningSpec, list[Diagnostic]]:
        data = self.document.data.get("learning") if isinstance(self.document.data, dict) else None
        sections = data.get("behaviours", {}) if isinstance(data, dict) else {}
        specs = []
        for name, section in sections.items():
            behaviour = self.ruleset.behaviour(name)
            if behaviour is None:
                self.report((*ROOT, name), "E501", f"no behaviour '{name}' in the ruleset"
                            + suggest(name, [b.name for b in self.ruleset.behaviours],
                                      "its behaviours"))
                continue
            specs.append(self.behaviour((*ROOT, name), behaviour, section))
        return LearningSpec(tuple(specs), self.ruleset.constants), self.problems

    def behaviour(self, path: JsonPath, behaviour: Behaviour, data: dict[str, Any]
                  ) -> BehaviourLearning:
        self.check_numbers(path, data)
        mapping = data["actor"]["mapping"]
        critic, params, td = data["critic"], data["parameters"], data["td"]
        seeds = tuple((tag, policy) for tag, policy in data.get("seeds", {}).items())
        critic_init = self.check_choices(path, data, mapping, bool(seeds))
        actions = tuple(a for a in (self.action((*path, "outputs", out), behaviour, mapping, spec)
                                    for out, spec in data["outputs"].items()) if a is not None)
        for action in actions:
            self.check_rules(path, behaviour, action.output, dict(seeds))
        self.check_seed_tags(path, behaviour, dict(seeds))
        failures = tuple(FailureSpec(name, expr, self.document.locate((*path, "failures", name)))
                         for name, text in data.get("failures", {}).items()
                         if (expr := self.expression((*path, "failures", name), text, behaviour,
                                                     "boolean")) is not None)
        return BehaviourLearning(
            behaviour=behaviour.name, mapping=mapping, prediction=critic["prediction"],
            xi=float(critic.get("xi", 1.0)), alpha=float(params["alpha"]),
            beta=float(params["beta"]), gamma=float(params["gamma"]), rho=float(params["rho"]),
            lam=float(params["lambda"]), critic_init=critic_init,
            failure_prediction=td["failure_prediction"],
            previous_prediction=td["previous_prediction"],
            zero_tolerance=float(data["zero_tolerance"]), seeds=seeds, actions=actions,
            failures=failures, loc=self.document.locate(path, key=True))

    def check_numbers(self, path: JsonPath, data: Any) -> None:
        """E511: every number of a behaviour's learning (rates, decays, F, K, g, σ, ξ, the
        critic's initial range, the zero tolerance) is finite; E512: and within
        ±:data:`~fuzzyengine.limits.MAX_MAGNITUDE`, beyond which eqs. 21-26 overflow."""
        if isinstance(data, dict):
            for key, value in data.items():
                self.check_numbers((*path, key), value)
            return
        if isinstance(data, bool) or not isinstance(data, (int, float)):
            return
        where = ".".join(str(p) for p in path)
        if not math.isfinite(data):
            found = ".nan" if math.isnan(data) else ("-.inf" if data < 0 else ".inf")
            self.report(path, "E511", f"'{where}' must be a finite number; found {found}",
                        key=False)
        elif abs(data) > MAX_MAGNITUDE:
            self.report(path, "E512", f"'{where}' must lie within +-{MAX_MAGNITUDE:g} (a larger "
                        f"one overflows the learned weights); found {data:g}", key=False)

    def check_choices(self, path: JsonPath, data: dict[str, Any], mapping: str, seeds: bool
                      ) -> tuple[float, float]:
        """E508: the critic's initial range; E509: seeds only with centres.  The range."""
        low, high = (float(data["initial"]["critic"][k]) for k in ("low", "high"))
        if low > high:
            self.report((*path, "initial", "critic"), "E508", "the critic's initial range must "
                        f"have low <= high; found [{low}, {high}]", key=False)
        if seeds and mapping == "threshold":
            self.report((*path, "seeds"), "E509", "expert seeds give rules centres, which "
                        "only the 'centres' mapping uses; the 'threshold' mapping has none")
        return low, high

    def action(self, path: JsonPath, behaviour: Behaviour, mapping: str, data: dict[str, Any]
               ) -> ActionSpec | None:
        name = path[-1]
        output = behaviour.output(str(name))
        if output is None:
            self.report(path, "E502", f"no output '{name}' in behaviour '{behaviour.name}'"
                        + suggest(str(name), [o.name for o in behaviour.outputs],
                                  "its outputs"))
            return None
        if output.rule_sets is None:
            self.report(path, "E503", f"output '{name}' of behaviour '{behaviour.name}' is "
                        "learned, so it needs 'rule_sets' (per-rule output sets whose centres "
                        "learning moves)")
        if mapping == "centres" and "K" not in data:
            self.report(path, "E504", f"'{name}' needs 'K' (eq. 26's K_m) for the 'centres' "
                        "mapping")
        if mapping == "threshold" and "K" in data:
            self.report((*path, "K"), "E504", "'K' is eq. 26's constant, which the "
                        "'threshold' mapping does not use; remove it")
        self.check_reach(path, output.universe, data, mapping)
        reinforcement = self.expression((*path, "reinforcement"), data["reinforcement"],
                                        behaviour, "number")
        if reinforcement is None:
            return None
        exploration = data["exploration"]
        sigma = float(exploration["sigma"]) if exploration["noise"] == "gaussian" else 0.0
        return ActionSpec(output.name, float(data["F"]), float(data.get("K", 0.0)),
                          float(data["g"]), sigma, reinforcement,
                          loc=self.document.locate(path, key=True),
                          schedule=self.schedule((*path, "exploration", "schedule"),
                                                 exploration.get("schedule")))

    def schedule(self, path: JsonPath, data: dict[str, Any] | None
                 ) -> ExplorationSchedule | None:
        """E514: an exponential schedule never reaches 0 (the schema has checked the keys and
        bounds).  A schedule on σ = 0 is allowed and has no effect: σ = 0 switches the noise
        off, so an ablation can do that by merging ``sigma: 0`` over a scheduled action."""
        if data is None:
            return None
        schedule = ExplorationSchedule(data["kind"], float(data["final"]),
                                       int(data["over_steps"]))
        if schedule.kind == "exponential" and schedule.final <= 0.0:
            self.report((*path, "final"), "E514", "an 'exponential' schedule multiplies sigma "
                        "by a constant factor per step, so it never reaches 0; give final > 0 "
                        f"or use kind 'linear'; found final {data['final']!r}", key=False)
        return schedule

    def check_reach(self, path: JsonPath, universe: tuple[float, float], data: dict[str, Any],
                    mapping: str) -> None:
        """W501: the actions the mapping can give should lie in the output's universe."""
        width, g = float(data["F"]), float(data["g"])  # the paper's F and g
        half = width if mapping == "threshold" else width / (float(data.get("K", 0.0)) + 1.0)
        low, high = g - half, g + half
        if low < universe[0] or high > universe[1]:
            self.report(path, "W501", f"the '{mapping}' mapping reaches [{low:g}, {high:g}], "
                        f"outside the universe [{universe[0]:g}, {universe[1]:g}] of "
                        f"'{path[-1]}'", severity="warning")

    def check_rules(self, path: JsonPath, behaviour: Behaviour, output: str,
                    seeds: dict[str, str]) -> None:
        """E505/E506: a learned output's rules give '?' or (seeds) a centre, never a term.
        Reported once per place (the rules of a grid share its location)."""
        places = set()
        for rule in behaviour.rules:
            for consequent in rule.consequents:
                if consequent.variable != output or consequent.learned or rule.loc in places:
                    continue
                places.add(rule.loc)
                if consequent.term is not None:
                    self.report(rule.loc, "E505", f"this rule sets the learned output "
                                f"'{output}' to the term '{consequent.term}'; learned outputs "
                                "take per-rule sets: write a centre or '?'")
                elif rule.tag not in seeds:
                    where = ".".join(map(str, (*path, "seeds")))
                    why = (f"its tag '{rule.tag}' is not one of {where}" if rule.tag else
                           f"it has no tag (only rules tagged in {where} may fix it)")
                    self.report(rule.loc, "E506", f"this rule fixes the learned output "
                                f"'{output}' at {consequent.centre!r} but {why}; write "
                                f"'{output} is ?' or declare the tag frozen or initial")

    def check_seed_tags(self, path: JsonPath, behaviour: Behaviour, seeds: dict[str, str]
                        ) -> None:
        """W502: a declared seed tag that no rule of the behaviour carries (a rules item with
        that tag switched off by ``enabled: false`` is not a mistake: the seeds are off)."""
        tags = {rule.tag for rule in behaviour.rules} | self.disabled_tags(behaviour.name)
        for tag in seeds:
            if tag not in tags:
                self.report((*path, "seeds", tag), "W502", f"no rule of behaviour "
                            f"'{behaviour.name}' is tagged '{tag}'", severity="warning")

    def disabled_tags(self, behaviour: str) -> set[str]:
        """Tags of the behaviour's rules items that are switched off (``enabled: false``)."""
        rules = self.document.data["behaviours"][behaviour].get("rules")
        return {str(item["tag"]) for item in (rules if isinstance(rules, list) else [])
                if isinstance(item, dict) and item.get("enabled") is False and "tag" in item}

    def expression(self, path: JsonPath, text: str, behaviour: Behaviour, kind: str
                   ) -> Expression | None:
        """Parse a signal or condition, checking its names and that it is of ``kind``."""
        def locate(line: int, column: int) -> Location:
            return self.document.text_location(path, line, column)
        try:
            expr = parse_expression(text, locate)
        except ConfigError as exc:
            self.problems.extend(exc.diagnostics)
            return None
        names = check_names(expr, [v.name for v in behaviour.inputs], self.constants)
        self.problems.extend(names)
        if expr.kind != kind:
            wanted = {"number": "a number (a reinforcement signal)",
                      "boolean": "a condition (a failure)"}
            self.report(path, "E507", f"'{text}' must be {wanted[kind]}; it is "
                        f"{wanted[expr.kind].split(' (')[0]}", key=False)
            return None
        return None if names else expr

