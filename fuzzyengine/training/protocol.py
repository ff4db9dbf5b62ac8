"""The declared training protocols: a ruleset's ``training:`` section, checked and frozen.

The schema (``schemas/training.schema.json``) has checked types and keys; this pass checks what
needs the ruleset (every trained behaviour learns) and, when training starts, the world (its
start poses and goal exist).  Two generic protocol kinds; a ruleset only picks and
parameterises them, and :mod:`fuzzyengine.training.robot_plant` runs them (a third,
:class:`WorldTrials`, is for a world that declares its own trials, such as the cart-pole):

- :class:`Continuing`: one long run up to a step budget, cut into trials by failures; the trial
  after a failure starts from the pose ``steps_back`` steps before it, heading reversed or
  kept; a trapped robot (its recent positions all near one spot, or in a few cells) gets a
  new random start.  Declared over a list of worlds (world files and world families), each
  agent moves to another world every ``new_world`` steps.
- :class:`Episodic`: trials from named start poses to a goal, a fixed number per start, each
  ending at the goal, at a failure or after ``max_steps``.

Learned weights carry over from trial to trial in both (the learner resets only its traces,
:func:`~fuzzyengine.learning.state.reset_trials`).  Codes E52x.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ..config.source import Document, JsonPath, load_document
from ..errors import ConfigError, Diagnostic, Location, located, suggest
from ..learning.plant import TrainingWorld
from ..model.declarations import Ruleset

ROOT: JsonPath = ("training", "behaviours")


@dataclass(frozen=True)
class Confined:
    """Trapped when the last ``steps`` positions lie within ``radius`` (m) of their mean (the
    robot circles, dithers, or bounces between failures in one spot)."""

    steps: int
    radius: float


@dataclass(frozen=True)
class Looping:
    """Trapped when the last ``steps`` positions lie in fewer than ``cells`` distinct square
    cells of side ``cell_size`` (m) (the robot laps a small circuit)."""

    steps: int
    cells: int
    cell_size: float


@dataclass(frozen=True)
class Trapped:
    """When a robot counts as trapped: either declared test holds.  Positions are counted
    across failure restarts and forgotten at a new start."""

    confined: Confined | None = None
    looping: Looping | None = None


@dataclass(frozen=True)
class Continuing:
    """A run of ``steps`` steps (module docstring).  ``first_start``: a start pose's name, or
    None for a random one; new random starts keep the rim ``clearance`` (m) from obstacles.
    ``collisions``: ``fail`` (a collision ends the trial as a failure) or ``stop`` (the robot
    only stops at the contact).  ``new_world``: over several worlds, the steps an agent makes
    in one before its trial ends and the next starts in another (None: one world)."""

    steps: int = field(compare=False)
    """The step budget; not part of what a checkpoint must match (a run may be extended)."""
    first_start: str | None
    steps_back: int
    reverse_heading: bool
    clearance: float
    trapped: Trapped | None
    collisions: str = "fail"
    new_world: int | None = None
    kind: str = "continuing"

    @property
    def endings(self) -> tuple[str, ...]:
        """How a trial ends without failing: trapped, moved to a new world (each if declared)."""
        return ((("trapped",) if self.trapped is not None else ())
                + (("new_world",) if self.new_world is not None else ()))


@dataclass(frozen=True)
class Episodic:
    """Trials from ``starts`` to ``goal``, ``trials_per_start`` each (module docstring);
    ``collisions`` as for :class:`Continuing`."""

    goal: str
    starts: tuple[str, ...]
    trials_per_start: int
    order: str
    max_steps: int
    collisions: str = "fail"
    kind: str = "episodic"

    @property
    def endings(self) -> tuple[str, ...]:
        """How a trial ends without failing: at the goal."""
        return ("goal",)

    @property
    def trials(self) -> int:
        """Trials in all."""
        return len(self.starts) * self.trials_per_start

    def start_of(self, trial: int) -> str:
        """The start pose of trial ``trial`` (0-based; past the last, the last trial's)."""
        trial = min(trial, self.trials - 1)
        if self.order == "by_start":
            return self.starts[trial // self.trials_per_start]
        return self.starts[trial % len(self.starts)]


TrialProtocol = Continuing | Episodic
"""The protocols the robot plant runs (:mod:`fuzzyengine.training.robot_plant`)."""


@dataclass(frozen=True)
class WorldTrials:
    """Not declared by the ruleset: the protocol of a world that declares its own trials (the
    cart-pole's trial ends at its failure or its ``max_steps``): ``trials`` trials in all, and
    at most ``steps`` steps (if given)."""

    trials: int = field(compare=False)
    steps: int | None = field(compare=False, default=None)
    """The budgets; not part of what a checkpoint must match (a run may be extended)."""
    kind: str = "world"


@dataclass(frozen=True)
class Curve:
    """Learning-curve windows (steps) and the cell side (m) of the coverage count."""

    windows: tuple[int, ...]
    cell_size: float


@dataclass(frozen=True)
class BehaviourTraining:
    """Where and how one behaviour trains: its world (a file; for :class:`WorldTrials`, a file
    or a plant built in code; for a continuing protocol with ``new_world``, several world and
    world-family files), protocol and learning curve."""

    behaviour: str
    world: Path | tuple[Path, ...] | TrainingWorld
    protocol: TrialProtocol | WorldTrials
    curve: Curve | None
    loc: Location = located()

    def with_overrides(self, *, world: Path | None = None, steps: int | None = None,
                       trials: int | None = None) -> BehaviourTraining:
        """The same training with another world (one file: a continuing protocol then stays
        in it, with no new_world), step budget (continuing, world trials) or number of trials
        (per start, episodic); None keeps the declared one."""
        protocol: TrialProtocol | WorldTrials = self.protocol
        if world is not None and isinstance(protocol, Continuing):
            protocol = replace(protocol, new_world=None)
        if steps is not None and isinstance(protocol, Continuing | WorldTrials):
            protocol = replace(protocol, steps=steps)
        if trials is not None and isinstance(protocol, Episodic):
            protocol = replace(protocol, trials_per_start=trials)
        if trials is not None and isinstance(protocol, WorldTrials):
            protocol = replace(protocol, trials=trials)
        return replace(self, world=world or self.world, protocol=protocol)


def check_training(document: Document, ruleset: Ruleset) -> list[Diagnostic]:
    """Every problem of the (schema-valid) ``training`` section that needs the ruleset, and
    E525 for a declared world that is not there or not a world (so that ``validate`` does not
    pass what ``train`` refuses; the worlds' robots are compared when training loads them)."""
    trainings, problems = _read(document, ruleset)
    for training in trainings:
        where: JsonPath = (*ROOT, training.behaviour, "world")
        world = training.world
        if isinstance(world, Path):
            problems += _world_file_problems(document, where, world, ("world",))
        elif isinstance(world, tuple):
            for k, path in enumerate(world):
                problems += _world_file_problems(document, (*where, k), path,
                                                 ("world", "world_family"))
    return problems


def _world_file_problems(document: Document, where: JsonPath, path: Path,
                         kinds: tuple[str, ...]) -> list[Diagnostic]:
    """E525 at ``where`` unless ``path`` is a readable document of one of ``kinds`` (its own
    problems are its own file's, reported when it is validated)."""
    expected = " or ".join(f"a '{k}' file" for k in kinds)
    if not path.is_file():
        return [document.diagnostic(where, "E525", (
            f"no file {path.name} (at {path}): expected {expected}"))]
    try:
        kind = load_document(path, allow_outside=True).data.get("kind")
    except (ConfigError, OSError, AttributeError):
        return [document.diagnostic(where, "E525", (
            f"{path.name} cannot be read as a document (validate it): expected {expected}"))]
    if kind not in kinds:
        return [document.diagnostic(where, "E525", (
            f"{path.name} is a '{kind}' document: expected {expected}"))]
    return []


def build_training(document: Document, ruleset: Ruleset) -> tuple[BehaviourTraining, ...]:
    """The declared trainings of ``document`` in order; ConfigError if there are errors."""
    trainings, problems = _read(document, ruleset)
    if any(p.severity == "error" for p in problems):
        raise ConfigError(problems)
    return trainings


def _read(document: Document, ruleset: Ruleset) -> tuple[tuple[BehaviourTraining, ...],
                                                         list[Diagnostic]]:
    data = document.data.get("training") if isinstance(document.data, dict) else None
    sections = data.get("behaviours", {}) if isinstance(data, dict) else {}
    learning = document.data.get("learning") if isinstance(document.data, dict) else None
    learners = list(learning.get("behaviours", {})) if isinstance(learning, dict) else []
    problems: list[Diagnostic] = []
    trainings = []
    for name, section in sections.items():
        path = (*ROOT, name)
        if ruleset.behaviour(name) is None or name not in learners:
            what = (f"no behaviour '{name}' in the ruleset" if ruleset.behaviour(name) is None
                    else f"behaviour '{name}' does not learn (it is not in learning.behaviours)")
            problems.append(document.diagnostic(path, "E520", (
                f"{what}: only learning behaviours can be trained"
                + suggest(name, learners, "learning behaviours")), key=True))
            continue
        training, found = _behaviour(document, path, name, section)
        problems += found
        if training is not None:
            trainings.append(training)
    return tuple(trainings), problems


def _behaviour(document: Document, path: JsonPath, name: str, data: dict[str, Any]
               ) -> tuple[BehaviourTraining | None, list[Diagnostic]]:
    problems = _place_problems(document, path, data)
    if problems:
        return None, problems
    here = Path(document.locate((*path, "world")).file).parent
    given = data["world"]
    world = here / given if isinstance(given, str) else tuple(here / w for w in given)
    curve = data.get("curve")
    return BehaviourTraining(
        behaviour=name, world=world, protocol=_protocol(data["protocol"]),
        curve=Curve(tuple(int(w) for w in curve["windows"]), float(curve["cell_size"]))
        if curve else None, loc=document.locate(path, key=True)), problems


def _place_problems(document: Document, path: JsonPath, data: dict[str, Any]
                    ) -> list[Diagnostic]:
    """E523: a list of worlds only for a continuing protocol with a ``new_world`` and a
    random first start; ``new_world`` only with a list."""
    protocol = data["protocol"]
    several = isinstance(data["world"], list)
    moves = protocol["kind"] == "continuing" and protocol.get("new_world") is not None
    if several and protocol["kind"] != "continuing":
        return [document.diagnostic((*path, "world"), "E523", (
            "a list of worlds needs a continuing protocol: an episodic one runs in one world "
            "(its named starts and goal are that world's)"))]
    if several and not moves:
        return [document.diagnostic((*path, "world"), "E523", (
            "over a list of worlds the protocol says when an agent moves to another: add "
            "'new_world: {steps: N}' to it"))]
    if several and protocol["first_start"] != "random":
        return [document.diagnostic((*path, "protocol", "first_start"), "E523", (
            "over a list of worlds the first start is 'random' (a start pose's name belongs "
            "to one world)"))]
    if moves and not several:
        return [document.diagnostic((*path, "protocol", "new_world"), "E523", (
            "'new_world' moves agents between the worlds of a list, but 'world' is one file"),
            key=True)]
    return []


def _protocol(data: dict[str, Any]) -> TrialProtocol:
    if data["kind"] == "episodic":
        return Episodic(goal=str(data["goal"]), starts=tuple(map(str, data["starts"])),
                        trials_per_start=int(data["trials_per_start"]), order=str(data["order"]),
                        max_steps=int(data["max_steps"]), collisions=str(data["collisions"]))
    first, restart, trapped = data["first_start"], data["after_failure"], data["trapped"]
    return Continuing(
        steps=int(data["steps"]), first_start=None if first == "random" else str(first["start"]),
        steps_back=int(restart["steps_back"]), reverse_heading=restart["heading"] == "reversed",
        clearance=float(data["new_start"]["clearance"]),
        trapped=_trapped(trapped) if trapped else None,
        collisions=str(data["collisions"]),
        new_world=int(data["new_world"]["steps"]) if data.get("new_world") else None)


def _trapped(data: dict[str, Any]) -> Trapped:
    confined, looping = data.get("confined"), data.get("looping")
    return Trapped(
        Confined(int(confined["steps"]), float(confined["radius"])) if confined else None,
        Looping(int(looping["steps"]), int(looping["cells"]), float(looping["cell_size"]))
        if looping else None)


def check_world_names(training: BehaviourTraining, document: Document, starts: tuple[str, ...],
                      goals: tuple[str, ...], world: str) -> None:
    """E521/E522: the start poses and goal the protocol names must be in its world."""
    protocol, path = training.protocol, (*ROOT, training.behaviour, "protocol")
    problems = []
    named: list[tuple[str, JsonPath]] = []
    if isinstance(protocol, Continuing) and protocol.first_start:
        named.append((protocol.first_start, (*path, "first_start", "start")))
    elif isinstance(protocol, Episodic):
        named += [(start, (*path, "starts", k)) for k, start in enumerate(protocol.starts)]
    for start, where in named:
        if start not in starts:
            problems.append(Diagnostic(document.locate(where), "E521", (
                f"the protocol of '{training.behaviour}' starts at '{start}', which world "
                f"'{world}' does not declare" + suggest(start, list(starts), "its starts"))))
    if isinstance(protocol, Episodic) and protocol.goal not in goals:
        problems.append(Diagnostic(document.locate((*path, "goal")), "E522", (
            f"the protocol of '{training.behaviour}' heads for goal '{protocol.goal}', which "
            f"world '{world}' does not declare" + suggest(protocol.goal, list(goals),
                                                          "its goals"))))
    if problems:
        raise ConfigError(problems)
