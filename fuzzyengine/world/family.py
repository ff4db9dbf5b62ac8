"""World families: a declared ``kind: world_family`` document, checked, and its worlds generated.

A family (schemas/world_family.schema.json) names a seed, a world file whose robot, sensors and
sensor groups every generated world takes (``robot_world``), the bounds, the starts per world,
the goals' tolerance and, per kind (clutter, corridor, trap, rooms, mixed: the geometry is in
:mod:`fuzzyengine.world.layouts` and :mod:`fuzzyengine.world.corridors`), its parameters and
number of worlds.

Generation is deterministic: world k of a kind draws its obstacles and goal from the stream
``SeedSequence(seed, spawn_key=(kind number, k, 0))`` and its starts from ``(kind number, k,
1)``, so the same document gives byte-identical worlds, and world k is the same whatever the
number of worlds.  Every world is checked reachable (:mod:`fuzzyengine.world.reachability`): a
start from which the goal cannot be reached is drawn again, and a layout that leaves no
reachable start (or no room) is generated again, at most ``retries`` times; then the family is
refused with E650 at the kind's parameters, never a world silently dropped.

Semantic checks (E640-E647, docs/design.md), located at the offending value: an interval given
high to low, a robot world that does not load, a corridor or door too narrow for the robot
(width <= 2R), clutter that cannot fit the band, a trap too large for the bounds, rooms or
doors that do not fit, a corridor lattice too small for its turns, sizes over the limits of
:mod:`fuzzyengine.limits`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..config.schema import check_schema
from ..config.source import Document, JsonPath, load_document
from ..errors import ConfigError, Diagnostic, Location, located
from ..limits import (
    MAX_CLUTTER_DISCS,
    MAX_FAMILY_RETRIES,
    MAX_FAMILY_WORLDS,
    MAX_GRID_CELLS,
    MAX_STARTS_PER_WORLD,
)
from .build import load_world
from .corridors import corridor_layout, lattice_size
from .layouts import (
    STRIP,
    Layout,
    Region,
    clearance_of,
    clutter_layout,
    mixed_layout,
    rooms_layout,
    rounded,
    trap_extent,
    trap_layout,
)
from .model import Bounds, Goal, Pose, World
from .reachability import ShortestPath, distance_field, grid_cells, occupancy, shortest_path

LAYOUTS: dict[str, Callable[..., Layout | None]] = {
    "clutter": clutter_layout, "corridor": corridor_layout, "trap": trap_layout,
    "rooms": rooms_layout, "mixed": mixed_layout}
"""Each kind's generator, in the order that numbers the kinds' random streams."""

KIND_NAMES = tuple(LAYOUTS)

RSA_DENSITY = 0.547
"""Discs dropped at random where they fit cover at most about this share of a plane (random
sequential adsorption's jamming limit), so denser clutter cannot be placed this way."""


@dataclass(frozen=True)
class KindSpec:
    """One kind of world: its name, how many worlds, its parameters as declared."""

    name: str
    worlds: int
    params: Mapping[str, Any]
    loc: Location = located()


@dataclass(frozen=True)
class Family:
    """A checked world family; ``template`` is the robot world (robot, sensors, groups)."""

    name: str
    seed: int
    bounds: Bounds
    template: World
    starts_per_world: int
    goal_tolerance: float
    retries: int
    kinds: tuple[KindSpec, ...]
    description: str = ""
    path: str = ""
    loc: Location = located()

    def overridden(self, *, worlds: int | None = None, starts: int | None = None,
                   seed: int | None = None) -> Family:
        """The family with every kind's number of worlds, the starts per world or the seed
        replaced (the command line's --worlds, --starts, --seed)."""
        kinds = self.kinds if worlds is None else tuple(replace(k, worlds=worlds)
                                                        for k in self.kinds)
        return replace(self, kinds=kinds,
                       starts_per_world=self.starts_per_world if starts is None else starts,
                       seed=self.seed if seed is None else seed)


@dataclass(frozen=True)
class GeneratedWorld:
    """A generated world (one goal, ``starts_per_world`` starts), its kind and index, each
    start's shortest collision-free path, how many layouts were drawn to get it, and what the
    layout drew (:attr:`fuzzyengine.world.layouts.Layout.about`)."""

    kind: str
    index: int
    world: World
    paths: tuple[ShortestPath, ...]
    attempts: int
    about: Mapping[str, Any] = field(default_factory=dict)

    @property
    def goal(self) -> Goal:
        """The world's one goal."""
        return self.world.goals[0]


# -- checks -----------------------------------------------------------------------------------

Problem = tuple[JsonPath, str, str]


def _intervals(data: Any, path: JsonPath) -> Iterator[Problem]:
    """E640 for every ``[low, high]`` below ``path`` given high to low."""
    if isinstance(data, Mapping):
        for key, value in data.items():
            yield from _intervals(value, (*path, key))
    elif isinstance(data, list) and len(data) == 2 and data[0] > data[1]:
        yield (path, "E640", f"'{'.'.join(map(str, path))}' must be [low, high] with low <= "
                             f"high; found [{data[0]}, {data[1]}]")


def _clutter(params: Mapping[str, Any], path: JsonPath, bounds: Bounds,
             radius: float) -> Iterator[Problem]:
    width, height = (1 - 2 * STRIP) * (bounds.x[1] - bounds.x[0]), bounds.y[1] - bounds.y[0]
    count, r, gap = int(params["count"][0]), float(params["radius"][0]), float(params["min_gap"])
    if params["count"][1] > MAX_CLUTTER_DISCS:
        yield ((*path, "count"), "E645", f"clutter worlds hold at most {MAX_CLUTTER_DISCS} "
                                         f"discs; found up to {params['count'][1]}")
    elif 2 * r > width or 2 * (r + gap) > height:
        yield ((*path, "min_gap"), "E643", f"a disc of radius {r:g} m at least {gap:g} m from "
               f"the bounds does not fit the clutter band ({width:g} m x {height:g} m)")
    else:
        share = count * math.pi * (r + gap / 2) ** 2 / ((width + gap) * (height - gap))
        if share > RSA_DENSITY:
            yield ((*path, "count"), "E643", f"{count} discs of radius {r:g} m with gaps of "
                   f"{gap:g} m would cover {share:.0%} of the clutter band ({width:g} m x "
                   f"{height:g} m); discs placed at random jam beyond {RSA_DENSITY:.0%}")


def _trap(params: Mapping[str, Any], path: JsonPath, bounds: Bounds,
          radius: float) -> Iterator[Problem]:
    room = min((1 - 2 * STRIP) * (bounds.x[1] - bounds.x[0]), bounds.y[1] - bounds.y[0])
    extent = trap_extent(params)
    if extent > room:
        yield ((*path, "depth"), "E644", f"the largest trap ({params['depth'][1]:g} m deep, "
               f"{params['width'][1]:g} m wide, walls included: {extent:.3g} m across) does "
               f"not fit the middle of the bounds ({room:g} m)")


def _corridor(params: Mapping[str, Any], path: JsonPath, bounds: Bounds,
              radius: float) -> Iterator[Problem]:
    width, wall = params["width"], float(params.get("wall_thickness", 0.2))
    if width[0] <= 2 * radius:
        yield ((*path, "width"), "E642", f"a corridor {width[0]:g} m wide is too narrow for "
               f"the robot (radius {radius:g} m): it needs more than 2R = {2 * radius:g} m")
        return
    nx = lattice_size(bounds.x[1] - bounds.x[0], width[1], wall)
    ny = lattice_size(bounds.y[1] - bounds.y[0], width[1], wall)
    needed = params["turns"][1] + 2 + 3 * params["dead_ends"][1]
    if min(nx, ny) < 2 or nx * ny < needed:
        yield ((*path, "turns"), "E647", f"the bounds hold a lattice of {nx} x {ny} corridor "
               f"cells of {width[1]:g} m (walls {wall:g} m), too few for "
               f"{params['turns'][1]} turns and {params['dead_ends'][1]} dead ends "
               f"(at least {needed} cells)")


def _rooms(params: Mapping[str, Any], path: JsonPath, bounds: Bounds,
           radius: float) -> Iterator[Problem]:
    door, offset = params["door_width"], params["door_offset"]
    wall = float(params.get("wall_thickness", 0.2))
    half, span = (bounds.y[1] - bounds.y[0]) / 2, (bounds.x[1] - bounds.x[0]) / params["rooms"][1]
    if door[0] <= 2 * radius:
        yield ((*path, "door_width"), "E642", f"a door {door[0]:g} m wide is too narrow for "
               f"the robot (radius {radius:g} m): it needs more than 2R = {2 * radius:g} m")
    if offset[1] + door[1] / 2 >= half:
        yield ((*path, "door_offset"), "E646", f"a door {door[1]:g} m wide offset by "
               f"{offset[1]:g} m leaves the wall ({half:g} m either side of the middle line)")
    if span - wall <= 4 * radius:
        yield ((*path, "rooms"), "E646", f"{params['rooms'][1]} rooms leave {span - wall:.3g} m "
               f"between walls; the robot needs more than 4R = {4 * radius:g} m")


_KIND_CHECKS: dict[str, Callable[..., Iterator[Problem]]] = {
    "clutter": _clutter, "corridor": _corridor, "trap": _trap, "rooms": _rooms}


def _kind_problems(name: str, params: Mapping[str, Any], bounds: Bounds,
                   radius: float) -> Iterator[Problem]:
    path: JsonPath = ("kinds", name)
    if name == "mixed":
        yield from _trap(params["trap"], (*path, "trap"), bounds, radius)
        yield from _clutter(params["clutter"], (*path, "clutter"), bounds, radius)
    else:
        yield from _KIND_CHECKS[name](params, path, bounds, radius)


def _size_problems(data: Mapping[str, Any], bounds: Bounds, radius: float) -> Iterator[Problem]:
    total = sum(int(k["worlds"]) for k in data["kinds"].values())
    if total > MAX_FAMILY_WORLDS:
        yield (("kinds",), "E645", f"the family asks for {total} worlds; at most "
                                   f"{MAX_FAMILY_WORLDS} are allowed")
    if data["starts_per_world"] > MAX_STARTS_PER_WORLD:
        yield (("starts_per_world",), "E645", f"at most {MAX_STARTS_PER_WORLD} starts per "
                                              f"world; found {data['starts_per_world']}")
    if data.get("retries", 20) > MAX_FAMILY_RETRIES:
        yield (("retries",), "E645", f"at most {MAX_FAMILY_RETRIES} retries; found "
                                     f"{data['retries']}")
    cells = grid_cells(bounds.x, bounds.y, radius / 2)
    if cells > MAX_GRID_CELLS:
        yield (("bounds",), "E645", f"the bounds need {cells} cells of R / 2 = {radius / 2:g} m "
                                    f"for the path search; at most {MAX_GRID_CELLS} are allowed")


def _template(document: Document) -> tuple[World | None, list[Diagnostic]]:
    name = document.data["robot_world"]
    path = Path(document.path).parent / name
    try:
        return load_world(path), []
    except ConfigError as exc:
        head = document.diagnostic(("robot_world",), "E641", f"robot_world '{name}' is not a "
                                   f"valid world file ({len(exc.errors)} error(s), below)")
        return None, [head, *exc.errors]


def build_family(document: Document) -> tuple[Family | None, list[Diagnostic]]:
    """The family of a schema-valid document (None if it has errors) and every problem."""
    data = document.data
    problems = list(_intervals({"bounds": data["bounds"], "kinds": data["kinds"]}, ()))
    for axis in ("x", "y"):
        low, high = data["bounds"][axis]
        if low == high:
            problems.append((("bounds", axis), "E640", f"'bounds.{axis}' must be [low, high] "
                                                       f"with low < high; found [{low}, {high}]"))
    template, diagnostics = _template(document)
    (x0, x1), (y0, y1) = data["bounds"]["x"], data["bounds"]["y"]
    bounds = Bounds((float(x0), float(x1)), (float(y0), float(y1)), document.locate(("bounds",)))
    if template is not None and not problems:
        radius = template.robot.radius
        problems += _size_problems(data, bounds, radius)
        for name, params in data["kinds"].items():
            problems += _kind_problems(name, params, bounds, radius)
    diagnostics = [document.diagnostic(*p) for p in problems] + diagnostics
    if diagnostics or template is None:
        return None, diagnostics
    kinds = tuple(KindSpec(name, int(params["worlds"]), params,
                           document.locate(("kinds", name), key=True))
                  for name, params in sorted(data["kinds"].items(),
                                             key=lambda item: KIND_NAMES.index(item[0])))
    return Family(str(data["name"]), int(data["seed"]), bounds, template,
                  int(data["starts_per_world"]), float(data["goal_tolerance"]),
                  int(data.get("retries", 20)), kinds, str(data.get("description", "")),
                  document.path, document.locate(())), []


def check_world_family(document: Document) -> list[Diagnostic]:
    """The semantic diagnostics of a schema-valid family (the check of ``kind:
    world_family`` in :data:`fuzzyengine.config.kinds.KINDS`)."""
    return build_family(document)[1]


def load_family(path: str | Path) -> Family:
    """Load and check the family file at ``path``; ConfigError lists every problem."""
    document = load_document(path)
    diagnostics = check_schema(document, "world_family")
    if not any(d.severity == "error" for d in diagnostics):
        family, diagnostics = build_family(document)
        if family is not None:
            return family
    raise ConfigError(diagnostics)


# -- generation -------------------------------------------------------------------------------

def stream(seed: int, kind: str, index: int, part: int) -> np.random.Generator:
    """The random stream of part ``part`` (0: layout and goal, 1: starts) of world ``index``."""
    key = (KIND_NAMES.index(kind), index, part)
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


def _point(rng: np.random.Generator, world: World, region: Region,
           clearance: float) -> tuple[float, float] | None:
    """A point drawn uniformly in ``region`` at least ``clearance`` from every obstacle, or
    None if 64 draws all fall too close."""
    x0, y0, x1, y1 = region
    points = np.round(rng.uniform((x0, y0), (x1, y1), size=(64, 2)), 4)
    ok = np.flatnonzero(clearance_of(world.bounds, world.obstacles, points) >= clearance)
    return (float(points[ok[0], 0]), float(points[ok[0], 1])) if ok.size else None


def _empty_world(family: Family, kind: str, index: int, layout: Layout) -> World:
    t = family.template
    return World(f"{family.name}_{kind}_{index:03d}", family.bounds, t.robot, t.sensors,
                 layout.obstacles, groups=t.groups,
                 description=f"{kind} world {index} of family '{family.name}' "
                             f"(seed {family.seed}), generated by fuzzyengine")


def _starts(family: Family, world: World, layout: Layout, rng: np.random.Generator,
            goal: Goal) -> tuple[list[Pose], list[ShortestPath]] | str:
    """Every start with its shortest path (each redrawn until the goal is reachable), or why
    there are none."""
    field = distance_field(occupancy(world), (goal.x, goal.y))
    poses, paths = [], []
    for k in range(family.starts_per_world):
        for _ in range(family.retries):
            point = _point(rng, world, layout.start_region, layout.clearance)
            path = None if point is None else shortest_path(field, world, point)
            if point is not None and path is not None:
                break
        else:
            return f"no start {k + 1} from which the goal is reachable in {family.retries} draws"
        bearing = math.degrees(math.atan2(goal.y - point[1], goal.x - point[0]))
        heading = round(bearing + rng.uniform(-45, 45))
        poses.append(Pose(f"S{k + 1}", point[0], point[1], math.radians(heading)))
        paths.append(path)
    return poses, paths


def _attempt(family: Family, spec: KindSpec, index: int, rngs: tuple[np.random.Generator, ...]
             ) -> GeneratedWorld | str:
    layout_rng, start_rng = rngs
    layout = LAYOUTS[spec.name](layout_rng, spec.params, family.bounds,
                                family.template.robot.radius)
    if layout is None:
        return "the obstacles did not fit"
    world = _empty_world(family, spec.name, index, layout)
    point = _point(layout_rng, world, layout.goal_region, layout.clearance)
    if point is None:
        return "no room for the goal"
    goal = Goal("G", rounded(point[0]), rounded(point[1]), family.goal_tolerance)
    found = _starts(family, world, layout, start_rng, goal)
    if isinstance(found, str):
        return found
    world = replace(world, starts=tuple(found[0]), goals=(goal,))
    return GeneratedWorld(spec.name, index, world, tuple(found[1]), 0, layout.about)


def generate_world(family: Family, spec: KindSpec, index: int) -> GeneratedWorld:
    """World ``index`` of kind ``spec`` (module docstring); ConfigError E650 at the kind's
    parameters when ``retries`` layouts all fail."""
    rngs = (stream(family.seed, spec.name, index, 0), stream(family.seed, spec.name, index, 1))
    problem = ""
    for attempt in range(1, family.retries + 1):
        result = _attempt(family, spec, index, rngs)
        if not isinstance(result, str):
            return replace(result, attempts=attempt)
        problem = result
    raise ConfigError([Diagnostic(spec.loc, "E650", f"could not generate {spec.name} world "
                                  f"{index} of family '{family.name}' in {family.retries} "
                                  f"attempts (the last: {problem}); loosen the parameters or "
                                  "raise 'retries'")])


def generate(family: Family) -> list[GeneratedWorld]:
    """Every world of the family, kind by kind, index by index."""
    return [generate_world(family, spec, index) for spec in family.kinds
            for index in range(spec.worlds)]
