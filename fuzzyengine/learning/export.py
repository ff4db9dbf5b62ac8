"""Export learned behaviours as a plain ruleset: learned centres written into their rules.

The result is the ruleset's own document (includes already merged) without its ``learning``
and ``training`` sections, every behaviour's rules rewritten as DSL text with one rule per
line, and the learned behaviours' rules saying ``then v is 0.2137...`` where they said ``then v
is ?``.  Centres are written with ``repr``, so loading the file gives back the same floats: the
exported ruleset runs under ``infer`` with no learning machinery and gives the learner's
noise-free actions.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from ..config.source import Document
from ..dsl.parser import format_rule
from ..dsl.statements import Consequent, Rule
from ..model.declarations import Behaviour, Ruleset


def learned_rules(behaviour: Behaviour, centres: NDArray[np.float64], outputs: tuple[str, ...]
                  ) -> tuple[Rule, ...]:
    """The behaviour's rules with their per-rule centres for ``outputs`` taken from
    ``centres`` (R, O) (columns in the behaviour's output order)."""
    index = {o.name: k for k, o in enumerate(behaviour.outputs)}

    def fixed(rule: int, consequent: Consequent) -> Consequent:
        if consequent.variable not in outputs:
            return consequent
        value = float(centres[rule, index[consequent.variable]])
        return replace(consequent, term=None, centre=value, learned=False, hedges=())

    return tuple(replace(rule, consequents=tuple(fixed(n, c) for c in rule.consequents))
                 for n, rule in enumerate(behaviour.rules))


def learned_ruleset_yaml(document: Document, ruleset: Ruleset, learned: Mapping[str, tuple[Rule, ...]],
                   note: str) -> str:
    """The YAML text of ``ruleset`` with each behaviour named in ``learned`` given those rules.

    ``note`` (e.g. how the rules were learned) goes into a header comment and the description.
    """
    data: dict[str, Any] = copy.deepcopy(document.data)
    for section in ("learning", "training", "include"):
        data.pop(section, None)
    for model in ruleset.behaviours:
        own = learned.get(model.name, model.rules)
        data["behaviours"][model.name]["rules"] = "".join(f"{format_rule(r)}\n" for r in own)
    described = data.get("description", "").rstrip()
    data["description"] = f"{described}\n{note}".strip()
    header = "".join(f"# {line}\n" for line in note.splitlines())
    body = yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100,
                     default_flow_style=None)
    return header + str(body)


class _Dumper(yaml.SafeDumper):
    """Safe YAML with multi-line strings (rule blocks) as ``|`` literal blocks."""


def _string(dumper: yaml.SafeDumper, value: str) -> yaml.Node:
    style = "|" if "\n" in value else None
    return dumper.represent_scalar("tag:yaml.org,2002:str", value, style=style)


_Dumper.add_representer(str, _string)
