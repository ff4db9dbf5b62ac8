"""The experiment kinds of a reproduction, by name: what each measures, and where.

An :class:`ExperimentKind` says which result groups and metrics an experiment of its kind
gives (so a claim's measure is checked before anything runs), any further checks of its
declaration, and how it is measured: on a variant's training runs (every seed's at once), in
the training job (``training``: :mod:`.measures`), or afterwards from the learned rulesets of one seed
(``evaluation``: :mod:`.evaluations`).  The descriptions of the kinds in
schemas/reproduction.schema.json list the same metrics.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from . import evaluations, measures

Declaration = Mapping[str, Any]


@dataclass(frozen=True)
class ExperimentKind:
    """One kind: its groups, its metrics per group, extra checks, and its measure (exactly one
    of ``training`` or ``evaluation``)."""

    groups: Callable[[Declaration], list[str]]
    metrics: Callable[[Declaration, str], tuple[str, ...]]
    prefixes: tuple[str, ...] = ()
    check: Callable[[Declaration], list[str]] = lambda declaration: []
    training: Callable[[Any, dict[str, Any]], list[measures.Measured]] | None = None
    evaluation: Callable[[Declaration, int, evaluations.Learned],
                         evaluations.Evaluated] | None = None

    def gives(self, declaration: Declaration, group: str, metric: str) -> bool:
        """Whether ``metric`` is measured for ``group``."""
        return (metric in self.metrics(declaration, group)
                or any(metric.startswith(p) and len(metric) > len(p) for p in self.prefixes))


CURVE = ("fail_first", "fail_last", "travel_first", "travel_last", "cells_first", "cells_last",
         "free_cells", "trapped", "trials", "noise_free_training")
TRIALS = ("reached", "trials", "reached_share", "contacts", "first_trial", "last_trial", "first_start_falls",
          "eval_steps", "eval_path_ratio")
REVERSAL = ("eval_reversal_share", "eval_turn_near")


def _labels(declaration: Declaration) -> list[str]:
    return list(declaration["variants"])


def _curve_metrics(declaration: Declaration, group: str) -> tuple[str, ...]:
    worlds = declaration.get("evaluation_worlds", {})
    return (*CURVE, *(f"noise_free_{label}" for label in worlds))


def _trial_metrics(declaration: Declaration, group: str) -> tuple[str, ...]:
    return (*TRIALS, *(REVERSAL if "reversal" in declaration else ()))


def _profile_metrics(declaration: Declaration, group: str) -> tuple[str, ...]:
    names = []
    for name, profile in declaration.get("profiles", {}).items():
        names += [f"{name}_at_{k}" for k in range(len(profile["values"]))]
        names += [f"{name}_peak_first", f"{name}_falls_away"]
    return tuple(names)


def _comparison_groups(declaration: Declaration) -> list[str]:
    controllers, runs = declaration["controllers"], declaration["runs"]
    return [*controllers, *(f"{c}_in_{r}" for c in controllers for r in runs)]


def _comparison_metrics(declaration: Declaration, group: str) -> tuple[str, ...]:
    if group in declaration["controllers"]:
        return ("runs_clean", "runs_failed")
    keys = [evaluations.record_key(name) for name in declaration.get("records", ())]
    return (*evaluations.EPISODE_METRICS,
            *(f"{key}_{part}" for key in keys for part in ("min", "max", "absmedian")))


def _comparison_check(declaration: Declaration) -> list[str]:
    return [f"comparison run '{name}' must name a 'goal' (runs are compared on reaching it); "
            "found none" for name, run in declaration["runs"].items() if "goal" not in run
            ] + _overlay_check(declaration)


def _overlay_check(declaration: Declaration) -> list[str]:
    """An overlay is merged over a learned ruleset only (a declared one can include it)."""
    controllers = declaration.get("controllers", {})
    if "controller" in declaration:
        controllers = {"controller": declaration["controller"], **controllers}
    return [f"controller '{name}' has an 'overlay' but no 'variant': an overlay is merged "
            "over a variant's learned ruleset" for name, reference in controllers.items()
            if "overlay" in reference and "variant" not in reference]


EXPERIMENTS: dict[str, ExperimentKind] = {
    "learning_curve": ExperimentKind(_labels, _curve_metrics, ("max_weight_",),
                                     training=measures.curve_measures),
    "episodic_trials": ExperimentKind(_labels, _trial_metrics,
                                      training=measures.trial_measures),
    "trajectories": ExperimentKind(lambda d: list(d["runs"]),
                                   lambda d, g: evaluations.EPISODE_METRICS,
                                   check=_overlay_check, evaluation=evaluations.trajectories),
    "comparison": ExperimentKind(_comparison_groups, _comparison_metrics,
                                 check=_comparison_check, evaluation=evaluations.comparison),
    "random_starts": ExperimentKind(lambda d: list(d["controllers"]),
                                    lambda d, g: evaluations.SUMMARY_METRICS,
                                    check=_overlay_check, evaluation=evaluations.random_start_runs),
    "surfaces": ExperimentKind(lambda d: ["profiles"], _profile_metrics,
                               evaluation=evaluations.surfaces),
}
"""Experiment kinds by their ``kind:`` (the schema's enum)."""
