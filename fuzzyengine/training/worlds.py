"""Worlds a training loop can run: a config file loaded into a plant and its limits.

A document kind that describes a plant (``cartpole``) names the builder of its
:class:`~fuzzyengine.learning.plant.TrainingWorld` in :data:`fuzzyengine.config.kinds.KINDS`.
"""

from __future__ import annotations

from pathlib import Path

from ..config.kinds import KINDS, resolve
from ..config.source import load_document
from ..config.validation import validate
from ..errors import ConfigError
from ..learning.plant import TrainingWorld


def load_training_world(path: str | Path) -> TrainingWorld:
    """The world at ``path``, checked like any config (ConfigError with every diagnostic)."""
    diagnostics = validate(path)
    if any(d.severity == "error" for d in diagnostics):
        raise ConfigError(diagnostics)
    document = load_document(path)
    kind = KINDS[document.data["kind"]]
    if kind.plant is None:
        plants = [name for name, known in KINDS.items() if known.plant is not None]
        raise ConfigError([document.diagnostic(("kind",), "E603", (
            f"a '{document.data['kind']}' document is not a world a training loop can run; "
            "expected one of " + ", ".join(f"'{k}'" for k in sorted(plants))))])
    world: TrainingWorld = resolve(kind.plant)(document)
    return world
