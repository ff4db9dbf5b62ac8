"""Measures of learned (or declared) controllers run in worlds, for one seed.

Each function takes an experiment's declaration, the seed and a :data:`Learned` lookup (the
learned ruleset of a variant for that seed) and returns a :class:`Evaluated`: scalars by group
(summarised over seeds in the report), per-seed series, and trajectory documents
(:func:`fuzzyengine.runs.episodes.trajectory_document`) for the figures and for ``plot run``.
Runs use :func:`fuzzyengine.runs.episodes.run_episodes`: no exploration, no learning.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..atomic import write_text_atomic
from ..compiler.behaviour import compile_behaviour
from ..config.source import parse_yaml, read_text
from ..config.validation import load
from ..control.controllers import Controller, declared_behaviours, load_controller
from ..errors import InputError
from ..inference.evaluation import infer_one
from ..model.declarations import Behaviour
from ..runs.episodes import (
    EpisodeLimits,
    limits_dict,
    random_starts,
    run_episodes,
    summarize,
    trajectory_document,
)
from ..world import Goal, World, load_world

Learned = Callable[[str], Path]
"""Variant name -> its learned ruleset for the seed being evaluated."""
NO_GOAL = Goal("none", 1.0e9, 1.0e9, 0.0)
"""The goal of a run that declares none: too far to reach, so the run ends at its step limit
or a stall."""
EPISODE_METRICS = ("reached_goal", "collisions", "near_collisions", "stalled", "failed",
                   "path_length_m", "steps", "cells_visited", "min_clearance_m")
SUMMARY_METRICS = ("episodes", "failed", "collided", "reached_goal", "stalled")


@dataclass(frozen=True)
class Evaluated:
    """One experiment's results for one seed."""

    groups: dict[str, dict[str, float]]
    series: dict[str, Any] = field(default_factory=dict)
    documents: dict[str, dict[str, Any]] = field(default_factory=dict)


def controller_of(reference: Mapping[str, Any], learned: Learned) -> tuple[Controller, str]:
    """The controller a declaration names, and the ruleset file it came from."""
    path = learned(reference["variant"]) if "variant" in reference else Path(reference["ruleset"])
    if "overlay" in reference:
        path = overlaid(path, Path(reference["overlay"]))
    return load_controller(path, reference["controller"]), str(path)


def overlaid(ruleset: Path, overlay: Path) -> Path:
    """A ruleset file beside ``ruleset`` that includes it under the sections of ``overlay``
    (whose own ``include`` is dropped): ``LEARNED+OVERLAY.yaml``."""
    sections = parse_yaml(read_text(overlay), str(overlay)).data
    if not isinstance(sections, dict):
        raise InputError(f"overlay '{overlay}' must be a mapping of ruleset sections")
    path = ruleset.with_name(f"{ruleset.stem}+{overlay.stem}.yaml")
    text = json.dumps({**sections, "include": [ruleset.name]}, indent=1)  # JSON is YAML
    write_text_atomic(path, f"# {ruleset.name} with the sections of {overlay} over it\n{text}\n")
    return path


def _place(run: Mapping[str, Any]) -> tuple[World, np.ndarray, Goal]:
    """The world of a run, its start pose (1, 3) and its goal (:data:`NO_GOAL` if none)."""
    world = load_world(run["world"])
    pose = world.start(run["start"]) if "start" in run else (
        world.starts[0] if len(world.starts) == 1 else None)
    if pose is None:
        names = ", ".join(p.name for p in world.starts) or "none"
        raise InputError(f"world '{world.name}' needs a start named in the reproduction "
                         f"(it has: {names}); found '{run.get('start', '')}'")
    return world, np.array([[pose.x, pose.y, pose.heading]]), _goal(world, run)


def _goal(world: World, declaration: Mapping[str, Any]) -> Goal:
    """The goal of ``world`` that a run or experiment names (:data:`NO_GOAL` if none)."""
    goal = world.goal(declaration["goal"]) if "goal" in declaration else NO_GOAL
    if goal is None:
        raise InputError(f"world '{world.name}' has no goal '{declaration['goal']}'")
    return goal


def _episode(controller: Controller, source: str, run: Mapping[str, Any], max_steps: int,
             seed: int, records: Sequence[str] = ()) -> tuple[dict[str, float], dict[str, Any]]:
    """One run's metrics (with the summaries of ``records``) and trajectory document."""
    world, start, goal = _place(run)
    limits = EpisodeLimits.for_robot(world.robot, max_steps)
    episodes = run_episodes(controller, world, start, goal, limits, seed)
    metrics = episodes[0].metrics()
    summaries: dict[str, float] = {}
    for name in records:
        values = np.array(episodes[0].records.get(name, []), float)
        values = values[np.isfinite(values)]
        if values.size:
            key = record_key(name)
            summaries |= {f"{key}_min": float(values.min()), f"{key}_max": float(values.max()),
                          f"{key}_absmedian": float(np.median(np.abs(values)))}
    aim = {} if goal is NO_GOAL else {"goal": {"x": goal.x, "y": goal.y,
                                               "tolerance": goal.tolerance}}
    document = trajectory_document(episodes, ruleset=source, world=run["world"],
                                   controller=controller.name, seed=seed,
                                   declared_behaviours=declared_behaviours(source),
                                   limits=limits_dict(limits), **aim)
    return {**{k: float(metrics[k]) for k in EPISODE_METRICS}, **summaries}, document


def record_key(name: str) -> str:
    """A record's name as a metric prefix (``potential.E_rep`` -> ``potential_E_rep``)."""
    return name.replace(".", "_")


def trajectories(experiment: Mapping[str, Any], seed: int, learned: Learned) -> Evaluated:
    """One controller in each declared run (schema: ``trajectories``)."""
    controller, source = controller_of(experiment["controller"], learned)
    groups, documents = {}, {}
    for name, run in experiment["runs"].items():
        groups[name], documents[name] = _episode(controller, source, run,
                                                 experiment["max_steps"], seed)
    return Evaluated(groups, documents=documents)


def comparison(experiment: Mapping[str, Any], seed: int, learned: Learned) -> Evaluated:
    """Controllers x runs, and per controller its clean and failed runs (schema:
    ``comparison``)."""
    groups: dict[str, dict[str, float]] = {}
    documents = {}
    for label, reference in experiment["controllers"].items():
        controller, source = controller_of(reference, learned)
        clean = failed = 0
        for name, run in experiment["runs"].items():
            group = f"{label}_in_{name}"
            groups[group], documents[group] = _episode(controller, source, run,
                                                       experiment["max_steps"], seed,
                                                       experiment.get("records", ()))
            metrics = groups[group]
            ok = bool(metrics["reached_goal"]) and not metrics["collisions"]
            clean += ok
            failed += bool(metrics["collisions"] or metrics["stalled"]
                           or not metrics["reached_goal"])
        groups[label] = {"runs_clean": float(clean), "runs_failed": float(failed)}
    return Evaluated(groups, documents=documents)


def random_start_runs(experiment: Mapping[str, Any], seed: int, learned: Learned) -> Evaluated:
    """Each controller from the same random free poses (schema: ``random_starts``)."""
    world = load_world(experiment["world"])
    goal = _goal(world, experiment)
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    starts = random_starts(world, experiment["episodes"], rng, goal,
                           clearance=experiment["clearance"],
                           goal_distance=experiment["goal_distance"])
    groups = {}
    for label, reference in experiment["controllers"].items():
        controller, _ = controller_of(reference, learned)
        episodes = run_episodes(controller, world, starts, goal,
                                EpisodeLimits.for_robot(world.robot, experiment["max_steps"]),
                                seed)
        summary = summarize(episodes)
        groups[label] = {k: float(summary[k]) for k in SUMMARY_METRICS}
    return Evaluated(groups)


def surfaces(experiment: Mapping[str, Any], seed: int, learned: Learned) -> Evaluated:
    """The declared profiles of a learned behaviour (schema: ``surfaces``); the figure draws
    the panels from the learned ruleset itself."""
    tables = compile_behaviour(learned_behaviour(learned(experiment["variant"]),
                                                 experiment["behaviour"]))
    scalars: dict[str, float] = {}
    series = {}
    for name, profile in experiment.get("profiles", {}).items():
        values = profile_values(tables, profile)
        series[name] = values
        scalars.update(profile_metrics(name, profile["values"], values))
    return Evaluated({"profiles": scalars}, series)


def learned_behaviour(path: Path, name: str) -> Behaviour:
    """Behaviour ``name`` of the learned ruleset at ``path`` (InputError if it has none)."""
    behaviour = load(path).behaviour(name)
    if behaviour is None:
        raise InputError(f"the learned ruleset has no behaviour '{name}'")
    return behaviour


def profile_values(tables: Any, profile: Mapping[str, Any]) -> list[float]:
    """The output at each listed value of the input, the other inputs fixed."""
    column = tables.output_names.index(profile["output"])
    values = []
    for value in profile["values"]:
        point = {**profile["fixed"], profile["input"]: value}
        missing = [n for n in tables.input_names if n not in point]
        if missing:
            raise InputError(f"profile of '{profile['output']}': fix {', '.join(missing)}")
        x = np.array([point[n] for n in tables.input_names], float)
        values.append(round(float(infer_one(tables, x)[column]), 6))
    return values


def profile_metrics(name: str, inputs: list[float], outputs: list[float]) -> dict[str, float]:
    """NAME_at_K, NAME_peak_first and NAME_falls_away (schema: ``profile``)."""
    metrics = {f"{name}_at_{k}": v for k, v in enumerate(outputs)}
    metrics[f"{name}_peak_first"] = float(outputs[0] >= max(outputs))
    distance = [abs(x - inputs[0]) for x in inputs]
    points = range(len(inputs))
    falls = all(outputs[far] <= outputs[near] + 1e-9 for near in points for far in points
                if distance[far] > distance[near])
    metrics[f"{name}_falls_away"] = float(falls)
    return metrics
