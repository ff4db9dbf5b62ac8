"""results.json: every measured number, per seed, and each claim checked against its bar.

:func:`results_document` arranges what :func:`~.runner.run_all` gathered as plain data::

    {"format": "fuzzyengine-reproduction", "version": 1, "name", "spec", "quick", "seeds",
     "variants": {name: {ruleset, behaviours, steps, trials, description}},
     "experiments": {name: {kind, title, groups: {group: {metric: [value per seed]}},
                            series: {key: [value per seed]}}},
     "claims": [{section, claim, measure, bar, over, values, median, min, max, met}],
     "run": {...}}

``run`` (timings, versions, workers) is the only part that varies between identical runs.
A claim is met when its bar holds for every seed (``over: every``), for the median, or for
any seed; a measure that was not taken (e.g. a quick run without that variant) gives
``met: null``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .runner import Gathered
from .spec import Claim, Spec

FORMAT = "fuzzyengine-reproduction"
BARS = {"at_most": lambda v, b: v <= b, "at_least": lambda v, b: v >= b,
        "between": lambda v, b: b[0] <= v <= b[1], "equals": lambda v, b: v == b}
"""Bar kind -> whether a value meets it."""


def results_document(spec: Spec, seeds: Sequence[int], gathered: Gathered,
                     run: Mapping[str, Any]) -> dict[str, Any]:
    """The content of results.json (module docstring)."""
    experiments: dict[str, Any] = {}
    for experiment in spec.experiments:
        groups = {group: _by_metric(values) for (name, group), values in gathered.scalars.items()
                  if name == experiment.name}
        series = {key: values for (name, key), values in gathered.series.items()
                  if name == experiment.name}
        experiments[experiment.name] = {"kind": experiment.kind, "title": experiment.title,
                                        "groups": groups, "series": series}
    variants = {v.name: {"ruleset": v.ruleset.as_posix(), "behaviours": list(v.behaviours),
                         "steps": v.steps, "trials": v.trials, "description": v.description}
                for v in spec.variants}
    document = {"format": FORMAT, "version": 1, "name": spec.name,
                "spec": spec.path.as_posix(), "description": spec.description,
                "quick": spec.quick, "seeds": list(seeds), "variants": variants,
                "experiments": experiments}
    document["claims"] = [check_claim(claim, document) for claim in spec.claims]
    document["run"] = dict(run)
    return document


def _by_metric(per_seed: list[dict[str, float]]) -> dict[str, list[float | None]]:
    """[{metric: value} per seed] -> {metric: [value per seed]} (None where a seed lacks it)."""
    names = list(dict.fromkeys(k for values in per_seed if values for k in values))
    return {name: [_plain(values.get(name)) if values else None for values in per_seed]
            for name in names}


def _plain(value: Any) -> float | None:
    """A JSON number: ints stay ints, NaN becomes None."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return None
    number = float(value)
    return int(number) if number.is_integer() and abs(number) < 2**53 else round(number, 6)


def measure_values(document: Mapping[str, Any], measure: str) -> list[float] | None:
    """The per-seed values of ``experiment/group/metric`` (None if not measured)."""
    name, group, metric = measure.split("/")
    values = document["experiments"].get(name, {}).get("groups", {}).get(group, {}).get(metric)
    if not values or any(v is None for v in values):
        return None
    return [float(v) for v in values]


def check_claim(claim: Claim, document: Mapping[str, Any]) -> dict[str, Any]:
    """The claim, its values over seeds, their median [min, max], and whether it is met."""
    values = measure_values(document, claim.measure)
    kind, bar = claim.bar
    row: dict[str, Any] = {"section": claim.section, "claim": claim.claim,
                           "measure": claim.measure, "bar": {kind: bar}, "over": claim.over,
                           "values": values, "median": None, "min": None, "max": None,
                           "met": None}
    if values is None:
        return row
    meets = [BARS[kind](v, bar) for v in values]
    median = float(np.median(values))
    met = {"every": all(meets), "any": any(meets), "median": BARS[kind](median, bar)}
    row.update(median=_plain(median), min=_plain(min(values)), max=_plain(max(values)),
               met=met[claim.over])
    return row
