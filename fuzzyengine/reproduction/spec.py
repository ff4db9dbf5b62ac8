"""The reproduction document (``kind: reproduction``, schemas/reproduction.schema.json), read.

:func:`load_spec` checks a reproduction file in the usual passes (loading, the schema, then
:func:`check_reproduction`: files that exist, variants and experiments named where they are
used, claims whose measure an experiment gives, the variants' rulesets and the behaviours they
train) and returns a frozen :class:`Spec`; ``quick=True`` first merges the ``quick:`` block
over the declaration.  Every problem is an :class:`~fuzzyengine.errors.Diagnostic` at its
place in the file (codes E580-E586).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..config.schema import check_kind_and_schema
from ..config.source import Document, JsonPath, load_document
from ..errors import ConfigError, Diagnostic, Location, located
from .experiments import EXPERIMENTS

KIND = "reproduction"
PATH_KEYS = ("ruleset", "world", "overlay")
"""Keys whose string values are file paths relative to the reproduction file."""


@dataclass(frozen=True)
class Variant:
    """A ruleset trained from scratch for each seed (``behaviours`` empty: all declared)."""

    name: str
    ruleset: Path
    behaviours: tuple[str, ...] = ()
    steps: int | None = None
    trials: int | None = None
    description: str = ""


@dataclass(frozen=True)
class Experiment:
    """One declared experiment: its kind, title and declaration (paths resolved)."""

    name: str
    kind: str
    title: str
    data: Mapping[str, Any]
    loc: Location = located()


@dataclass(frozen=True)
class Claim:
    """A statement and the bar its measure (``experiment/group/metric``) must meet."""

    claim: str
    measure: str
    bar: tuple[str, Any]
    over: str = "every"
    section: str = ""


@dataclass(frozen=True)
class Spec:
    """A reproduction: seeds 0..seeds-1, variants, experiments and claims, in file order."""

    path: Path
    name: str
    description: str
    seeds: int
    variants: tuple[Variant, ...]
    experiments: tuple[Experiment, ...]
    claims: tuple[Claim, ...]
    quick: bool = False

    def variant(self, name: str) -> Variant:
        """The variant called ``name`` (the spec's checks made sure it exists)."""
        return next(v for v in self.variants if v.name == name)


def load_spec(path: str | Path, *, quick: bool = False) -> Spec:
    """The reproduction at ``path`` (quick: with its ``quick:`` block merged); ConfigError
    listing every problem."""
    document = load_document(path)
    problems = check_kind_and_schema(document, KIND)
    if not _errors(problems):
        problems += check_reproduction(document)
    if _errors(problems):
        raise ConfigError(problems)
    return build_spec(document, quick=quick)


def check_reproduction(document: Document) -> list[Diagnostic]:
    """The problems of a schema-valid reproduction document (the check of ``kind:
    reproduction`` in :data:`fuzzyengine.config.kinds.KINDS`)."""
    data = document.data
    base = Path(document.path).parent
    problems = _missing_files(document, base)
    variants = set(data["variants"])
    for name, experiment in data["experiments"].items():
        where = ("experiments", name)
        for path, used in _variant_uses(experiment, where):
            if used not in variants:
                problems.append(document.diagnostic(path, "E582", _unknown("variant", used,
                                                                           variants)))
        problems += [document.diagnostic(where, "E586", message)
                     for message in EXPERIMENTS[experiment["kind"]].check(experiment)]
    problems += _quick_problems(document)
    problems += _claim_problems(document)
    if not _errors(problems):
        problems += _variant_problems(document, base)
    return problems


def _errors(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    return [d for d in diagnostics if d.severity == "error"]


def _unknown(what: str, name: str, known: set[str] | list[str]) -> str:
    return f"no {what} '{name}'; expected one of {', '.join(sorted(known)) or 'none'}"


def _walk(node: Any, path: JsonPath) -> list[tuple[JsonPath, Any]]:
    """Every (path, value) under ``node``."""
    items: list[tuple[JsonPath, Any]] = [(path, node)]
    if isinstance(node, dict):
        for key, value in node.items():
            items += _walk(value, (*path, key))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            items += _walk(value, (*path, index))
    return items


def _is_path(path: JsonPath) -> bool:
    """Whether the value at ``path`` is a file path (a ``ruleset``/``world`` key, or an entry of
    a learning curve's ``evaluation_worlds``)."""
    return bool(path) and (path[-1] in PATH_KEYS or
                           (len(path) > 1 and path[-2] == "evaluation_worlds"))


def _missing_files(document: Document, base: Path) -> list[Diagnostic]:
    return [document.diagnostic(path, "E581", f"'{value}' must be a file (relative to "
                                f"{base}); found none")
            for path, value in _walk(document.data, ())
            if _is_path(path) and path[0] != "quick" and isinstance(value, str)
            and not (base / value).is_file()]


def _variant_uses(experiment: Mapping[str, Any], where: JsonPath) -> list[tuple[JsonPath, str]]:
    """Every variant an experiment names, with where."""
    uses = [(path, value) for path, value in _walk(experiment, where)
            if path[-1] == "variant" and isinstance(value, str)]
    if isinstance(experiment.get("variants"), dict):
        uses += [((*where, "variants", label), name)
                 for label, name in experiment["variants"].items()]
    return uses


def _quick_problems(document: Document) -> list[Diagnostic]:
    quick = document.data.get("quick", {})
    problems = []
    for section in ("variants", "experiments"):
        known = set(document.data[section])
        problems += [document.diagnostic(("quick", section, name), "E584",
                                         _unknown(section.rstrip("s"), name, known), key=True)
                     for name in quick.get(section, {}) if name not in known]
    for name, budgets in quick.get("experiments", {}).items():
        allowed = document.data["experiments"].get(name, {})
        problems += [document.diagnostic(("quick", "experiments", name, key), "E584",
                                         f"experiment '{name}' has no '{key}' to shorten",
                                         key=True)
                     for key in budgets if allowed and key not in allowed]
    return problems


def _claim_problems(document: Document) -> list[Diagnostic]:
    experiments = document.data["experiments"]
    problems = []
    for index, claim in enumerate(document.data.get("claims", [])):
        where = ("claims", index, "measure")
        name, group, metric = claim["measure"].split("/")
        if name not in experiments:
            problems.append(document.diagnostic(where, "E583", _unknown("experiment", name,
                                                                        set(experiments))))
            continue
        kind = EXPERIMENTS[experiments[name]["kind"]]
        groups = kind.groups(experiments[name])
        if group not in groups:
            problems.append(document.diagnostic(where, "E583", f"experiment '{name}' has "
                                                + _unknown("group", group, groups)))
        elif not kind.gives(experiments[name], group, metric):
            problems.append(document.diagnostic(where, "E583", f"experiment '{name}' gives no "
                                                f"metric '{metric}' (see the schema's "
                                                f"description of '{experiments[name]['kind']}')"))
    return problems


def _variant_problems(document: Document, base: Path) -> list[Diagnostic]:
    """Each variant's ruleset loads and declares the behaviours it is to train, and the
    training experiments read behaviours (and curve windows) their variants train."""
    from ..training.train import declared_trainings

    problems: list[Diagnostic] = []
    trains: dict[str, dict[str, tuple[int, ...]]] = {}
    for name, variant in document.data["variants"].items():
        try:
            declared = {t.behaviour: t.curve.windows if t.curve else ()
                        for t in declared_trainings(base / variant["ruleset"])}
        except ConfigError as exc:
            problems += exc.diagnostics
            continue
        wanted = variant.get("behaviours") or list(declared)
        problems += [document.diagnostic(("variants", name, "behaviours"), "E585",
                                         f"variant '{name}': its ruleset "
                                         + _unknown("training for behaviour", b, list(declared)))
                     for b in wanted if b not in declared]
        if not declared:
            problems.append(document.diagnostic(("variants", name, "ruleset"), "E585",
                                                f"variant '{name}': its ruleset must declare a "
                                                "'training' section; found none"))
        if all(b in declared for b in wanted):
            trains[name] = {b: declared[b] for b in wanted}
    for name, experiment in document.data["experiments"].items():
        if EXPERIMENTS[experiment["kind"]].training:
            problems += _reads_trained(document, name, experiment, trains)
    return problems


def _reads_trained(document: Document, name: str, experiment: dict[str, Any],
                   trains: dict[str, dict[str, tuple[int, ...]]]) -> list[Diagnostic]:
    """A training experiment's variants train its behaviour, with its curve windows."""
    behaviour = experiment["behaviour"]
    problems, windows = [], []
    for label, variant in experiment["variants"].items():
        if variant not in trains:
            continue  # its ruleset's own problems are reported
        if behaviour in trains[variant]:
            windows.append(set(trains[variant][behaviour]))
        else:
            problems.append(document.diagnostic(
                ("experiments", name, "variants", label), "E585",
                f"variant '{variant}' must train '{behaviour}'; it trains "
                f"{', '.join(trains[variant]) or 'nothing'}"))
    common = set.intersection(*windows) if windows else set()
    problems += [document.diagnostic(
        ("experiments", name, key), "E585",
        f"'{key}' must be a curve window that the training of '{behaviour}' declares in every "
        f"variant ({', '.join(map(str, sorted(common))) or 'none'}); found {experiment[key]}")
        for key in ("window", "summary_window")
        if windows and key in experiment and experiment[key] not in common]
    return problems


def build_spec(document: Document, *, quick: bool = False) -> Spec:
    """The :class:`Spec` of a checked document (quick: the ``quick:`` block merged)."""
    data = _with_quick(document.data) if quick else document.data
    base = Path(document.path).parent
    variants = tuple(Variant(name, base / v["ruleset"], tuple(v.get("behaviours", ())),
                             v.get("steps"), v.get("trials"), v.get("description", ""))
                     for name, v in data["variants"].items())
    experiments = tuple(
        Experiment(name, e["kind"], e["title"], _resolved(e, base),
                   document.locate(("experiments", name), key=True))
        for name, e in data["experiments"].items())
    claims = tuple(Claim(c["claim"], c["measure"], next(iter(c["bar"].items())),
                         c.get("over", "every"), c.get("section", ""))
                   for c in data.get("claims", []))
    return Spec(Path(document.path), data["name"], data.get("description", ""),
                int(data["seeds"]), variants, experiments, claims, quick)


def _with_quick(data: Mapping[str, Any]) -> dict[str, Any]:
    """The declaration with its ``quick:`` budgets merged over it."""
    merged = copy.deepcopy(dict(data))
    quick = merged.get("quick", {})
    merged["seeds"] = quick.get("seeds", merged["seeds"])
    for section in ("variants", "experiments"):
        for name, budgets in quick.get(section, {}).items():
            merged[section][name].update(budgets)
    return merged


def _resolved(node: Any, base: Path, path: JsonPath = ()) -> Any:
    """``node`` with every file path made absolute against ``base``."""
    if isinstance(node, dict):
        return {k: _resolved(v, base, (*path, k)) for k, v in node.items()}
    if isinstance(node, list):
        return [_resolved(v, base, (*path, i)) for i, v in enumerate(node)]
    if isinstance(node, str) and _is_path(path):
        return str((base / node).resolve())
    return node
