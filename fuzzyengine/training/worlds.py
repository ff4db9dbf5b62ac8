"""Worlds a training loop can run: a config file loaded into a plant and its limits.

A document ``kind`` that describes a plant (``world``, ``cartpole``) has a builder here, from the
document to a :class:`~fuzzyengine.learning.plant.World`.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from ..config.source import Document, load_document
from ..config.validation import validate
from ..errors import ConfigError
from ..learning.plant import World

WORLDS: dict[str, Callable[[Document], World]] = {}
"""World builders by document ``kind`` (a plant module registers its kind on import)."""


def register_world(kind: str, builder: Callable[[Document], World]) -> None:
    """Let documents of ``kind`` be loaded as worlds by :func:`load_world`."""
    WORLDS[kind] = builder


def load_world(path: str | Path) -> World:
    """The world at ``path``, checked like any config (ConfigError with every diagnostic)."""
    diagnostics = validate(path)  # also imports the module of a kind not registered yet
    if any(d.severity == "error" for d in diagnostics):
        raise ConfigError(diagnostics)
    document = load_document(path)
    kind = document.data["kind"]
    if kind not in WORLDS:
        raise ConfigError([document.diagnostic(("kind",), "E603", (
            f"a '{kind}' document is not a world a training loop can run; expected one of "
            + ", ".join(f"'{k}'" for k in sorted(WORLDS))))])
    return WORLDS[kind](document)
