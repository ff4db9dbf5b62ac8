"""Write a :class:`~fuzzyengine.world.model.World` as a ``kind: world`` YAML document.

The document spells everything out (no ``include``), so it validates on its own wherever it is
written; loading it back gives the same world (coordinates are written as Python's shortest
round-tripping decimals, angles in degrees rounded to 1e-9).  Files are written atomically.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml

from ..atomic import write_text_atomic
from .model import Circle, Obstacle, Polygon, World

HEADER = "# yaml-language-server: $schema={schema}\n"


def _degrees(radians: float) -> float:
    return round(math.degrees(radians), 9)


def _obstacle(obstacle: Obstacle) -> dict[str, Any]:
    named = {"name": obstacle.name} if obstacle.name else {}
    if isinstance(obstacle, Circle):
        return {"shape": "circle", **named, "centre": list(obstacle.centre),
                "radius": obstacle.radius}
    if isinstance(obstacle, Polygon):
        if obstacle.shape == "rectangle":
            (x0, y0), _, (x1, y1), _ = obstacle.vertices
            return {"shape": "rectangle", **named, "min": [x0, y0], "max": [x1, y1]}
        return {"shape": "polygon", **named, "vertices": [list(p) for p in obstacle.vertices]}
    return {"shape": "wall", **named, "points": [list(p) for p in obstacle.points]}


def world_data(world: World) -> dict[str, Any]:
    """The plain data of ``world``'s document."""
    robot, sensors = world.robot, world.sensors
    sensor_data: dict[str, Any] = {
        "count": sensors.count, "angles_degrees": [_degrees(a) for a in sensors.angles],
        "beam_width_degrees": _degrees(sensors.beam_width), "min_range": sensors.min_range,
        "max_range": sensors.max_range}
    if sensors.noise is not None:
        sensor_data["noise"] = {"model": sensors.noise.model, "sigma": sensors.noise.sigma,
                                "seed": sensors.noise.seed}
    data: dict[str, Any] = {
        "kind": "world", "name": world.name, "description": world.description,
        "bounds": {"x": list(world.bounds.x), "y": list(world.bounds.y)},
        "robot": {"radius": robot.radius, "top_speed": robot.top_speed,
                  "max_turn_degrees": _degrees(robot.max_turn), "time_step": robot.time_step,
                  "kinematics": robot.kinematics, "reverse": robot.reverse},
        "sensors": sensor_data,
        "obstacles": [_obstacle(o) for o in world.obstacles]}
    if world.groups:
        data["sensor_groups"] = {g.name: {"sensors": list(g.sensors), "description": g.description}
                                 for g in world.groups}
    if world.starts:
        data["starts"] = {p.name: {"x": p.x, "y": p.y, "heading_degrees": _degrees(p.heading)}
                          for p in world.starts}
    if world.goals:
        data["goals"] = {g.name: {"x": g.x, "y": g.y, "tolerance": g.tolerance}
                         for g in world.goals}
    return data


def world_text(world: World, schema: str | None = None) -> str:
    """The YAML text of ``world``'s document (with the editor's schema line if ``schema``)."""
    body = yaml.safe_dump(world_data(world), sort_keys=False, default_flow_style=None,
                          width=100, allow_unicode=True)
    return (HEADER.format(schema=schema) if schema else "") + body


def write_world(path: str | Path, world: World, schema: str | None = None) -> Path:
    """Write ``world`` to ``path`` atomically; returns the path."""
    target = Path(path)
    write_text_atomic(target, world_text(world, schema))
    return target
