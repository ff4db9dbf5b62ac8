"""The sweep document (``kind: sweep``, schemas/sweep.schema.json), read and checked.

:func:`load_sweep` checks a sweep file in the usual passes (loading, the schema, then
:func:`check_sweep`: files that exist, each variant's ruleset valid with its overrides merged
and declaring the behaviours trained, training worlds that are worlds, controllers the
rulesets have, metrics an evaluation gives) and returns a frozen :class:`Sweep` of its tasks'
ingredients.  Every problem is a :class:`~fuzzyengine.errors.Diagnostic` at its place in the
file (codes E591-E594); an error in an override's value is located in the sweep file, where
the value was written.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import nullcontext
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..config.schema import check_kind_and_schema
from ..config.source import Document, JsonPath, load_document, overlaid, subdocument
from ..errors import ConfigError, Diagnostic
from ..reproduction.evaluations import EPISODE_METRICS, SUMMARY_METRICS
from ..runs.suite import OUTCOMES

KIND = "sweep"
DECLARED_WORLD = "declared"
"""The world name of the tasks of a sweep without ``worlds``: the rulesets' own worlds."""
TRAINING = "training"
"""The first part of a training metric's name (``training/BEHAVIOUR/METRIC``)."""
TRAINING_METRICS = ("trials", "failures", "steps", "failures_per_1000_steps", "reached",
                    "last_trial_steps", "longest_trial_steps")
SUITE_METRICS = ("episodes", *OUTCOMES, "reached_share", "path_ratio_median")
NOISE_FREE_METRICS = ("trials", "failures", "failures_per_1000_steps", "longest_trial_steps")
PATH_KEYS = ("ruleset", "world", "family", "overlay")
"""Keys whose string values are file paths relative to the sweep file."""


@dataclass(frozen=True)
class Variant:
    """A ruleset and the sections merged over it (None: none), located in the sweep file."""

    name: str
    ruleset: Path
    overrides: Document | None
    behaviours: tuple[str, ...] = ()
    """The behaviours trained, in order."""
    description: str = ""

    def applied(self) -> Any:
        """A context in which loading the ruleset gives it with the overrides merged."""
        return nullcontext() if self.overrides is None else overlaid(self.ruleset,
                                                                     self.overrides)


@dataclass(frozen=True)
class Sweep:
    """A checked sweep: its variants x worlds x seeds are the tasks; every task trains the
    same behaviours with the same budgets and runs every evaluation (paths made absolute)."""

    path: Path
    name: str
    description: str
    seeds: tuple[int, ...]
    variants: tuple[Variant, ...]
    worlds: tuple[tuple[str, Path | None], ...]
    steps: int | None
    trials: int | None
    evaluations: tuple[tuple[str, Mapping[str, Any]], ...]
    metrics: tuple[str, ...]
    figures: bool


def load_sweep(path: str | Path) -> Sweep:
    """The sweep at ``path``; ConfigError listing every problem."""
    document = load_document(path)
    problems = check_kind_and_schema(document, KIND)
    if not _errors(problems):
        problems += check_sweep(document)
    if _errors(problems):
        raise ConfigError(problems)
    return build_sweep(document)


def check_sweep(document: Document) -> list[Diagnostic]:
    """The problems of a schema-valid sweep document (the check of ``kind: sweep`` in
    :data:`fuzzyengine.config.kinds.KINDS`)."""
    base = Path(document.path).parent
    problems = _missing_files(document, base)
    if _errors(problems):
        return problems
    trained: dict[str, tuple[str, ...]] = {}
    for name in document.data["variants"]:
        found, behaviours = _variant_problems(document, base, name)
        problems += found
        if behaviours is not None:
            trained[name] = behaviours
    problems += _world_problems(document, base)
    if not _errors(problems):
        common = [b for b in next(iter(trained.values()), ())
                  if all(b in behaviours for behaviours in trained.values())]
        problems += _metric_problems(document, base, tuple(common))
    return problems


def _errors(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    return [d for d in diagnostics if d.severity == "error"]


def _unknown(what: str, name: str, known: list[str] | tuple[str, ...]) -> str:
    return f"no {what} '{name}'; expected one of {', '.join(known) or 'none'}"


def _paths(node: Any, path: JsonPath) -> Iterator[tuple[JsonPath, str]]:
    """Every (path, value) of a file path under ``node`` (overrides are the ruleset's own)."""
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "overrides":
                continue
            if (key in PATH_KEYS or path[:1] == ("worlds",)) and isinstance(value, str):
                yield (*path, key), value
            else:
                yield from _paths(value, (*path, key))


def _missing_files(document: Document, base: Path) -> list[Diagnostic]:
    return [document.diagnostic(path, "E591", f"'{value}' must be a file (relative to "
                                f"{base}); found none")
            for path, value in _paths(document.data, ()) if not (base / value).is_file()]


def _variant_problems(document: Document, base: Path, name: str
                      ) -> tuple[list[Diagnostic], tuple[str, ...] | None]:
    """A variant's ruleset loads with its overrides and declares a training for every
    behaviour trained, and has every controller the evaluations run; the behaviours it
    trains (None if it does not load)."""
    variant = _variant(document, base, name)
    where = ("variants", name, "ruleset")
    wanted = document.data.get("training", {}).get("behaviours")
    try:
        with variant.applied():
            declared = trainable(variant.ruleset, document.data)
            controllers = _controller_names(variant.ruleset)
    except ConfigError as exc:
        return list(exc.diagnostics), None
    if not declared:
        return [document.diagnostic(where, "E593", f"variant '{name}': its ruleset must "
                                    "declare a 'training' section (or the sweep give 'worlds' "
                                    "and a 'training' budget); found neither")], None
    problems = [document.diagnostic(("training", "behaviours", k), "E593",
                                    f"variant '{name}': its ruleset has "
                                    + _unknown("training for behaviour", b, declared))
                for k, b in enumerate(wanted or []) if b not in declared]
    for path, controller in _controllers(document.data.get("evaluations", {})):
        if controller not in controllers:
            problems.append(document.diagnostic(path, "E593", f"variant '{name}': its "
                                                "ruleset has " + _unknown(
                                                    "controller", controller, controllers)))
    return problems, tuple(wanted or declared)


def trainable(ruleset: Path, data: Mapping[str, Any]) -> list[str]:
    """The behaviours a sweep (``data``) can train in ``ruleset``: those with a declared
    training; without one, given training worlds and a budget, those that learn (as ``train
    --world W --trials N`` trains them)."""
    from ..training.train import declared_trainings

    declared = [t.behaviour for t in declared_trainings(ruleset)]
    budget = data.get("training", {})
    if declared or not (data.get("worlds") and ("trials" in budget or "steps" in budget)):
        return declared
    learning = load_document(ruleset).data.get("learning", {})
    return list(learning.get("behaviours", {})) if isinstance(learning, dict) else []


def _controller_names(ruleset: Path) -> tuple[str, ...]:
    """The controllers the ruleset at ``ruleset`` offers (its learned form offers the same)."""
    from ..config.validation import load
    from ..control.controllers import build_controllers, controller_names
    from ..control.selector_spec import build_selector

    model, document = load(ruleset), load_document(ruleset)
    selector = build_selector(document, model) if "selector" in document.data else None
    return tuple(controller_names(model, build_controllers(document, model), selector))


def _controllers(evaluations: Mapping[str, Any]) -> Iterator[tuple[JsonPath, str]]:
    """Every controller an evaluation names, with where."""
    for name, evaluation in evaluations.items():
        if "controller" in evaluation:
            yield ("evaluations", name, "controller", "controller"), \
                evaluation["controller"]["controller"]
        for label, reference in evaluation.get("controllers", {}).items():
            yield ("evaluations", name, "controllers", label, "controller"), \
                reference["controller"]


def _world_problems(document: Document, base: Path) -> list[Diagnostic]:
    """Each training world is a world file or a plant's (a cart-pole)."""
    from ..config.kinds import KINDS

    problems = []
    for name, file in document.data.get("worlds", {}).items():
        kind = load_document(base / file, allow_outside=True).data
        kind = kind.get("kind") if isinstance(kind, dict) else None
        if kind != "world" and (kind not in KINDS or KINDS[kind].plant is None):
            problems.append(document.diagnostic(("worlds", name), "E594", (
                f"a training world must be a 'kind: world' file or a plant's (such as 'kind: "
                f"cartpole'); {file} is {kind!r}")))
    return problems


def _metric_problems(document: Document, base: Path, behaviours: tuple[str, ...]
                     ) -> list[Diagnostic]:
    """Each metric names an evaluation (or ``training``), a group and a metric it gives."""
    evaluations = document.data.get("evaluations", {})
    problems = []
    for index, metric in enumerate(document.data.get("metrics", [])):
        name, group, measured = metric.split("/")
        where = ("metrics", index)
        if name != TRAINING and name not in evaluations:
            problems.append(document.diagnostic(where, "E592", _unknown(
                "evaluation", name, [TRAINING, *evaluations])))
            continue
        groups, metrics = ((behaviours, TRAINING_METRICS) if name == TRAINING
                           else gives(evaluations[name], base, behaviours))
        if group not in groups:
            problems.append(document.diagnostic(where, "E592", f"'{name}' has "
                                                + _unknown("group", group, groups)))
        elif measured not in metrics:
            problems.append(document.diagnostic(where, "E592", f"'{name}/{group}' has "
                                                + _unknown("metric", measured, metrics)))
    return problems


def gives(evaluation: Mapping[str, Any], base: Path, behaviours: tuple[str, ...]
          ) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The groups and metrics an evaluation gives (its paths relative to ``base``)."""
    kind = evaluation["kind"]
    if kind == "episodes":
        return tuple(evaluation["runs"]), EPISODE_METRICS  # the reproduction's kinds
    if kind == "random_starts":
        return tuple(evaluation["controllers"]), SUMMARY_METRICS
    if kind == "suite":
        from ..world.family import load_family

        family = load_family(base / evaluation["family"])
        return (*(k.name for k in family.kinds), "all"), SUITE_METRICS
    return behaviours, NOISE_FREE_METRICS


def _variant(document: Document, base: Path, name: str) -> Variant:
    """The variant ``name``, its behaviours still to be found (:func:`_trained`)."""
    data = document.data["variants"][name]
    overrides = (subdocument(document, ("variants", name, "overrides"))
                 if "overrides" in data else None)
    return Variant(name, base / data["ruleset"], overrides,
                   description=data.get("description", ""))


def _trained(variant: Variant, wanted: tuple[str, ...], data: Mapping[str, Any]) -> Variant:
    """``variant`` training ``wanted`` (empty: every behaviour it can train, :func:`trainable`)."""
    if not wanted:
        with variant.applied():
            wanted = tuple(trainable(variant.ruleset, data))
    return replace(variant, behaviours=wanted)


def build_sweep(document: Document) -> Sweep:
    """The :class:`Sweep` of a checked document."""
    data, base = document.data, Path(document.path).parent
    seeds = data["seeds"]
    training = data.get("training", {})
    wanted = tuple(training.get("behaviours", ()))
    # absolute: a task may run in a worker with another working directory
    variants = tuple(_trained(replace(variant, ruleset=variant.ruleset.resolve()), wanted, data)
                     for variant in (_variant(document, base, name) for name in data["variants"]))
    worlds: tuple[tuple[str, Path | None], ...] = tuple(
        (name, (base / file).resolve()) for name, file in data.get("worlds", {}).items()
    ) or ((DECLARED_WORLD, None),)
    evaluations = tuple((name, _resolved(e, base)) for name, e in
                        data.get("evaluations", {}).items())
    return Sweep(Path(document.path), data["name"], data.get("description", ""),
                 tuple(range(seeds)) if isinstance(seeds, int) else tuple(seeds), variants,
                 worlds, training.get("steps"), training.get("trials"),
                 evaluations, tuple(data.get("metrics", ())), data.get("figures", True))


def _resolved(node: Any, base: Path, key: str | int = "") -> Any:
    """``node`` with every file path made absolute against ``base``."""
    if isinstance(node, dict):
        return {k: _resolved(v, base, k) for k, v in node.items()}
    if isinstance(node, str) and key in PATH_KEYS:
        return str((base / node).resolve())
    return node

