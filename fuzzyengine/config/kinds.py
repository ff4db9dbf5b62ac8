"""Every document kind and every checked ruleset section, written out in one table.

A config file says what it is with ``kind:``.  This table is the whole list: each kind's JSON
Schema (``schemas/NAME.schema.json``), the check that runs once that schema pass is clean, and,
for kinds a training loop can run, the builder of its plant.  Top-level ruleset sections whose
checks need the built ruleset are listed in :data:`SECTIONS`.

Checks live in the layers that understand them (worlds, plants, learning, reproduction), above
this one, so the table names them as ``"module:function"`` and :func:`resolve` imports them the
first time they are needed.  Nothing registers itself on import: the same file gives the same
diagnostics whatever was imported before, as entry points in ``importlib.metadata`` do.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from typing import Any


@dataclass(frozen=True)
class DocumentKind:
    """One ``kind:``: its schema's name, its check ``(Document) -> list[Diagnostic]`` and,
    for a plant a training loop can run, ``(Document) -> learning.plant.TrainingWorld``."""

    schema: str
    check: str
    plant: str | None = None


KINDS: dict[str, DocumentKind] = {
    "ruleset": DocumentKind("ruleset", "fuzzyengine.semantics.passes:check_ruleset_document"),
    "world": DocumentKind("world", "fuzzyengine.world.build:check_world"),
    "world_family": DocumentKind("world_family", "fuzzyengine.world.family:check_world_family"),
    "cartpole": DocumentKind("cartpole", "fuzzyengine.plants.cartpole:check_cartpole",
                             plant="fuzzyengine.plants.cartpole:cartpole_world"),
    "reproduction": DocumentKind("reproduction",
                                 "fuzzyengine.reproduction.spec:check_reproduction"),
    "sweep": DocumentKind("sweep", "fuzzyengine.sweeps.spec:check_sweep"),
}
"""Every document kind, by its ``kind:`` value."""

SECTIONS: dict[str, str] = {
    "learning": "fuzzyengine.learning.spec:check_learning",
    "training": "fuzzyengine.training.protocol:check_training",
    "controllers": "fuzzyengine.control.controllers:check_controllers",
    "selector": "fuzzyengine.control.selector_spec:check_selector",
}
"""Top-level ruleset sections checked against the built ruleset (names, expressions...), each
``(Document, Ruleset) -> list[Diagnostic]``, run when a ruleset has the section."""


@cache
def resolve(reference: str) -> Callable[..., Any]:
    """The function a ``"module:function"`` entry of this table names, imported once."""
    module, _, name = reference.partition(":")
    function: Callable[..., Any] = getattr(importlib.import_module(module), name)
    return function
