"""Build a :class:`~fuzzyengine.world.model.World` from a schema-valid ``kind: world`` document.

The builder converts units (degrees to radians), turns rectangles into polygons and reports the
problems that need a document path to be placed exactly (the sensors' angle declaration, bounds
and rectangle corners, sensor groups naming missing sensors, reserved names).  The geometric
checks (degenerate obstacles, poses inside obstacles...) run on the built model in
:mod:`fuzzyengine.world.checks`.  :func:`check_world` runs both and collects every problem.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..config.schema import check_schema
from ..config.source import Document, JsonPath, load_document
from ..errors import ConfigError, Diagnostic
from .checks import check_geometry
from .model import (
    OBSERVATION_NAMES,
    Bounds,
    Circle,
    Goal,
    Noise,
    Obstacle,
    Point,
    Polygon,
    Pose,
    Robot,
    SensorGroup,
    Sensors,
    Wall,
    World,
)


def _point(value: Any) -> Point:
    return float(value[0]), float(value[1])


class _Builder:
    """Builds the model from the document, appending every problem to ``diagnostics``."""

    def __init__(self, document: Document) -> None:
        self.document = document
        self.diagnostics: list[Diagnostic] = []

    def error(self, path: JsonPath, code: str, message: str) -> None:
        self.diagnostics.append(self.document.diagnostic(path, code, message))

    def world(self) -> World:
        data = self.document.data
        robot = self.robot(data["robot"])
        sensors = self.sensors(data["sensors"])
        return World(
            name=str(data["name"]), bounds=self.bounds(data["bounds"]), robot=robot,
            sensors=sensors,
            obstacles=tuple(self.obstacle(item, ("obstacles", i))
                            for i, item in enumerate(data.get("obstacles", []))),
            starts=tuple(Pose(name, float(p["x"]), float(p["y"]),
                              math.radians(float(p["heading_degrees"])),
                              self.document.locate(("starts", name), key=True))
                         for name, p in data.get("starts", {}).items()),
            goals=tuple(Goal(name, float(g["x"]), float(g["y"]), float(g["tolerance"]),
                             self.document.locate(("goals", name), key=True))
                        for name, g in data.get("goals", {}).items()),
            groups=self.groups(data.get("sensor_groups", {}), sensors.count),
            description=str(data.get("description", "")), path=self.document.path,
            loc=self.document.locate(()))

    def bounds(self, data: Mapping[str, Any]) -> Bounds:
        for axis in ("x", "y"):
            low, high = data[axis]
            if not (math.isfinite(low) and math.isfinite(high) and low < high):
                self.error(("bounds", axis), "E611", f"'bounds.{axis}' must be [low, high] "
                           f"with finite low < high; found [{low}, {high}]")
        return Bounds(_point(data["x"]), _point(data["y"]), self.document.locate(("bounds",)))

    def obstacle(self, data: Mapping[str, Any], path: JsonPath) -> Obstacle:
        loc, name = self.document.locate(path), str(data.get("name", ""))
        shape = data["shape"]
        if shape == "circle":
            return Circle(_point(data["centre"]), float(data["radius"]), name, loc)
        if shape == "wall":
            return Wall(tuple(_point(p) for p in data["points"]), name, loc)
        if shape == "polygon":
            vertices = tuple(_point(p) for p in data["vertices"])
        elif shape == "rectangle":
            vertices = self.rectangle(data, path)
        else:
            vertices = _rotated_rectangle(data)
        return Polygon(vertices, shape, name, loc)

    def rectangle(self, data: Mapping[str, Any], path: JsonPath) -> tuple[Point, ...]:
        (x0, y0), (x1, y1) = _point(data["min"]), _point(data["max"])
        if not (x0 < x1 and y0 < y1):
            self.error((*path, "max"), "E601", f"rectangle corner 'max' [{x1}, {y1}] must be "
                       f"above and right of 'min' [{x0}, {y0}] (a rectangle of zero or negative "
                       "size)")
        return (x0, y0), (x1, y0), (x1, y1), (x0, y1)

    def robot(self, data: Mapping[str, Any]) -> Robot:
        return Robot(radius=float(data["radius"]), top_speed=float(data["top_speed"]),
                     max_turn=math.radians(float(data["max_turn_degrees"])),
                     time_step=float(data["time_step"]), kinematics=str(data["kinematics"]),
                     reverse=bool(data.get("reverse", False)),
                     loc=self.document.locate(("robot",)))

    def sensors(self, data: Mapping[str, Any]) -> Sensors:
        noise = data.get("noise")
        low, high = float(data["min_range"]), float(data["max_range"])
        if not low < high:
            self.error(("sensors", "min_range"), "E608", f"'sensors.min_range' ({low}) must be "
                       f"below 'sensors.max_range' ({high})")
        return Sensors(
            angles=self.angles(data), beam_width=math.radians(float(data["beam_width_degrees"])),
            min_range=low, max_range=high,
            noise=None if noise is None else Noise(
                float(noise["sigma"]), int(noise["seed"]), str(noise["model"]),
                self.document.locate(("sensors", "noise"))),
            loc=self.document.locate(("sensors",)))

    def angles(self, data: Mapping[str, Any]) -> tuple[float, ...]:
        """Sensor axes in radians: ``angles_degrees`` or the centred ``spacing_degrees`` rule."""
        count = int(data["count"])
        given = [key for key in ("spacing_degrees", "angles_degrees") if key in data]
        if len(given) != 1:
            found = "both" if given else "neither"
            where = ("sensors", "angles_degrees") if given else ("sensors",)
            self.diagnostics.append(self.document.diagnostic(
                where, "E607", "'sensors' must give exactly one of 'spacing_degrees' and "
                f"'angles_degrees'; found {found}", key=True))
            return tuple(0.0 for _ in range(count))
        if given[0] == "spacing_degrees":
            spacing = float(data["spacing_degrees"])
            return tuple(math.radians((j - (count + 1) / 2) * spacing) for j in range(1, count + 1))
        angles = [float(a) for a in data["angles_degrees"]]
        if len(angles) != count:
            self.error(("sensors", "angles_degrees"), "E607", "'sensors.angles_degrees' must "
                       f"list one angle per sensor ({count}); found {len(angles)}")
        return tuple(math.radians(a) for a in angles)

    def groups(self, data: Mapping[str, Any], count: int) -> tuple[SensorGroup, ...]:
        groups = []
        for name, group in data.items():
            path: JsonPath = ("sensor_groups", name)
            if name in OBSERVATION_NAMES:
                self.error(path, "E610", f"sensor group name '{name}' is reserved for an "
                           f"observation ({', '.join(OBSERVATION_NAMES)}); choose another")
            for i, number in enumerate(group["sensors"]):
                if number > count:
                    self.error((*path, "sensors", i), "E606", f"sensor group '{name}' names "
                               f"sensor {number}, but there are only {count} sensors (1..{count})")
            groups.append(SensorGroup(name, tuple(int(n) for n in group["sensors"]),
                                      str(group.get("description", "")),
                                      self.document.locate(path, key=True)))
        return tuple(groups)


def _rotated_rectangle(data: Mapping[str, Any]) -> tuple[Point, ...]:
    (cx, cy), (length, width) = _point(data["centre"]), _point(data["size"])
    angle = math.radians(float(data["angle_degrees"]))
    c, s = math.cos(angle), math.sin(angle)
    corners = ((-length / 2, -width / 2), (length / 2, -width / 2), (length / 2, width / 2),
               (-length / 2, width / 2))
    return tuple((cx + c * u - s * v, cy + s * u + c * v) for u, v in corners)


def build_world(document: Document) -> tuple[World, list[Diagnostic]]:
    """The world of a schema-valid document, and every problem found building and checking it
    (errors and warnings; the geometric checks of :func:`check_geometry` included)."""
    builder = _Builder(document)
    world = builder.world()
    diagnostics = builder.diagnostics + check_geometry(world)
    return world, sorted(diagnostics, key=lambda d: (d.location.file, d.location.line,
                                                     d.location.column, d.code))


def check_world(document: Document) -> list[Diagnostic]:
    """The build and semantic diagnostics of a document whose schema pass is clean (the checker
    of ``kind: world`` in :data:`fuzzyengine.config.kinds.KINDS`)."""
    return build_world(document)[1]


def check_world_document(document: Document) -> list[Diagnostic]:
    """Every diagnostic of a loaded world document: the schema pass, then (if it is clean) the
    build and semantic checks."""
    diagnostics = check_schema(document, "world")
    if _has_error(diagnostics):
        return diagnostics
    return diagnostics + check_world(document)


def load_world(path: str | Path) -> World:
    """Load, check and build the world file at ``path``; ConfigError lists every problem."""
    document = load_document(path)
    diagnostics = check_schema(document, "world")
    if not _has_error(diagnostics):
        world, diagnostics = build_world(document)
        if not _has_error(diagnostics):
            return world
    raise ConfigError(diagnostics)


def _has_error(diagnostics: list[Diagnostic]) -> bool:
    return any(d.severity == "error" for d in diagnostics)
