"""Worlds: a seeded, batched 2-D robot simulator with beam range sensors, declared in YAML.

``load_world(path)`` reads a ``kind: world`` file (schemas/world.schema.json) into a frozen
:class:`World`; :class:`Simulator` steps N robots in one or more worlds as arrays, state passed
in and out; :mod:`fuzzyengine.world.env` wraps it as a Gymnasium environment (gymnasium is an
optional dependency, imported only there) and :mod:`fuzzyengine.plots.world` draws worlds and
paths (matplotlib, imported only when drawing).
"""

from __future__ import annotations

from .build import build_world, check_world, check_world_document, load_world
from .model import (
    Bounds,
    Circle,
    Goal,
    Noise,
    Polygon,
    Pose,
    Robot,
    SensorGroup,
    Sensors,
    Wall,
    World,
)
from .simulator import ACTIONS, SimState, Simulator, Step, wrap_angle

__all__ = ["ACTIONS", "Bounds", "Circle", "Goal", "Noise", "Polygon", "Pose", "Robot",
           "SensorGroup", "Sensors", "SimState", "Simulator", "Step", "Wall", "World",
           "build_world", "check_world", "check_world_document", "load_world", "wrap_angle"]
