"""Why a behaviour gave its outputs: memberships, rules fired, aggregated sets.

Built from the same pure functions as inference (:mod:`fuzzyengine.inference.evaluation`), so what
``fuzzyengine explain`` shows is exactly what ``infer`` computed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..arrays import Array
from ..compiler.tables import BehaviourTables
from ..fuzzy.defuzzifiers import DEFUZZIFIERS
from .evaluation import (
    Firing,
    aggregate_grid,
    apply_range_policy,
    as_batch,
    evaluate,
    fired_entries,
    memberships,
)

__all__ = ["Explanation", "FiredRule", "OutputExplanation", "explain"]



@dataclass(frozen=True)
class FiredRule:
    """One rule that fired: its index, its text and its strength."""

    index: int
    label: str
    strength: float


@dataclass(frozen=True, eq=False)
class OutputExplanation:
    """An output's value and a summary of its aggregated set (grid methods: the set itself)."""

    name: str
    value: float
    method: str
    rules_fired: int
    grid: Array
    membership: Array
    height: float
    support: tuple[float, float] | None


@dataclass(frozen=True, eq=False)
class Explanation:
    """Why a behaviour gave its outputs for one input: memberships, firings, aggregated sets."""

    behaviour: str
    inputs: dict[str, float]
    memberships: dict[str, dict[str, float]]
    fired: tuple[FiredRule, ...]
    outputs: tuple[OutputExplanation, ...]
    clamped: dict[str, float] = field(default_factory=dict)
    """The inputs the range policy clamped into their universe, by name, as they were given."""

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (aggregated sets summarised by height and support)."""
        return {
            "behaviour": self.behaviour,
            "inputs": self.inputs,
            "clamped": self.clamped,
            "memberships": self.memberships,
            "fired": [{"rule": r.index, "text": r.label, "strength": r.strength}
                      for r in self.fired],
            "outputs": {o.name: {"value": o.value, "method": o.method,
                                 "rules_fired": o.rules_fired, "height": o.height,
                                 "support": list(o.support) if o.support else None}
                        for o in self.outputs},
        }

    def render(self) -> str:
        """A readable report, strongest rules first."""
        lines = [f"behaviour {self.behaviour}", "inputs:"]
        for name, value in self.inputs.items():
            terms = ", ".join(f"{t} {mu:.3g}" for t, mu in self.memberships[name].items() if mu > 0)
            given = (f", clamped from {self.clamped[name]:.6g} into its universe"
                     if name in self.clamped else "")
            lines.append(f"  {name} = {value:.6g}   ({terms or 'no term'}{given})")
        lines.append(f"rules fired: {len(self.fired)}")
        lines.extend(f"  {r.strength:.4f}  #{r.index}: {r.label}" for r in self.fired)
        lines.append("outputs:")
        for o in self.outputs:
            detail = f"{o.rules_fired} rule(s) by {o.method}"
            if o.support is not None:
                detail += f"; aggregated set height {o.height:.3g} on [{o.support[0]:.4g}, " \
                          f"{o.support[1]:.4g}]"
            lines.append(f"  {o.name} = {o.value:.6g}   ({detail})")
        return "\n".join(lines)


def _explain_output(tables: BehaviourTables, o: int, f: Firing, value: float) -> OutputExplanation:
    out = tables.outputs[o]
    count = len(fired_entries(tables, o, f)[0])
    if DEFUZZIFIERS[out.method].kind != "grid":
        return OutputExplanation(out.name, value, out.method, count, np.zeros(0), np.zeros(0),
                                 0.0, None)
    mu = aggregate_grid(tables, o, f, None)[0]
    nonzero = np.flatnonzero(mu > 0)
    span = (float(out.grid[nonzero[0]]), float(out.grid[nonzero[-1]])) if len(nonzero) else None
    return OutputExplanation(out.name, value, out.method, count, out.grid, mu,
                             float(mu.max(initial=0.0)), span)


def explain(tables: BehaviourTables, x: Array) -> Explanation:
    """What happened for one input vector (I,): memberships, rules fired (strongest first),
    each output's aggregated set and value (for ``fuzzyengine explain``)."""
    given = as_batch(tables, x)
    values = apply_range_policy(tables, given)
    evaluation = evaluate(tables, values)
    f = evaluation.firing
    m = memberships(tables, values)[0]
    offsets = tables.inputs.term_offsets
    member = {name: dict(zip(terms, m[offsets[i]:offsets[i + 1]].tolist(), strict=True))
              for i, (name, terms) in enumerate(zip(tables.input_names, tables.term_names, strict=True))}
    order = np.argsort(-f.degrees, kind="stable")
    fired = tuple(FiredRule(int(f.rules[k]), tables.rule_labels[f.rules[k]], float(f.degrees[k]))
                  for k in order)
    outputs = tuple(_explain_output(tables, o, f, float(evaluation.outputs[0, o]))
                    for o in range(len(tables.outputs)))
    clamped = {name: float(g) for name, g, v in zip(tables.input_names, given[0], values[0],
                                                     strict=True) if not math.isnan(g) and g != v}
    return Explanation(tables.name, dict(zip(tables.input_names, values[0].tolist(), strict=True)),
                       member, fired, outputs, clamped)
