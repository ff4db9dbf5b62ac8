"""A generalisation suite: one controller over every world x start of a world family.

:func:`run_suite` runs the starts of each generated world together (one batch per world,
:func:`~fuzzyengine.runs.episodes.run_episodes`) and classifies every episode by one outcome:

- **reached**: reached the goal with no collision;
- **collided**: collided at least once (whether or not it reached the goal later);
- **stalled**: no collision, stalled (:class:`~fuzzyengine.runs.episodes.EpisodeLimits`);
- **timed_out**: no collision, still going after ``max_steps``.

The path ratio is the episode's path length over the shortest collision-free path from that
start into the goal's tolerance disc: the world's shortest path to the goal point
(:mod:`fuzzyengine.world.reachability`) less the tolerance (an episode ends as its centre enters
the disc), for the episodes that reached the goal without collision.  :func:`summarize_suite`
gives per kind the counts and the ratio's median and maximum; :func:`write_suite` writes the
results as JSON and CSV, each world's trajectories and the generated worlds (so ``plot run``
can draw any of them), every file atomically.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..atomic import write_text_atomic
from ..control.controllers import Controller
from ..world.family import GeneratedWorld
from ..world.world_yaml import write_world
from .episodes import Episode, EpisodeLimits, limits_dict, run_episodes, trajectory_document

OUTCOMES = ("reached", "collided", "stalled", "timed_out")
"""Every episode has exactly one of these outcomes (module docstring)."""

CSV_FIELDS = ("kind", "world", "index", "start", "outcome", "steps", "collisions",
              "path_length_m", "shortest_m", "path_ratio")


@dataclass(frozen=True)
class SuiteRun:
    """A generated world and the episodes run from its starts (one per start, in order)."""

    generated: GeneratedWorld
    episodes: tuple[Episode, ...]


def outcome(episode: Episode) -> str:
    """The episode's one outcome (:data:`OUTCOMES`)."""
    if episode.collisions:
        return "collided"
    return {"reached": "reached", "stalled": "stalled"}.get(episode.end, "timed_out")


def run_suite(controller: Controller, worlds: Sequence[GeneratedWorld],
              limits: EpisodeLimits) -> list[SuiteRun]:
    """Every world's starts run together, world after world."""
    runs = []
    for generated in worlds:
        world = generated.world
        starts = np.array([[p.x, p.y, p.heading] for p in world.starts])
        episodes = run_episodes(controller, world, starts, generated.goal, limits)
        runs.append(SuiteRun(generated, tuple(episodes)))
    return runs


def episode_rows(runs: Sequence[SuiteRun]) -> list[dict[str, Any]]:
    """One row per episode (the CSV's :data:`CSV_FIELDS`)."""
    rows = []
    for run in runs:
        generated = run.generated
        for pose, path, episode in zip(generated.world.starts, generated.paths, run.episodes,
                                       strict=True):
            metrics = episode.metrics()
            result = outcome(episode)
            shortest = max(path.length - generated.goal.tolerance, 0.0)
            rows.append({
                "kind": generated.kind, "world": generated.world.name, "index": generated.index,
                "start": pose.name, "outcome": result, "steps": metrics["steps"],
                "collisions": metrics["collisions"], "path_length_m": metrics["path_length_m"],
                "shortest_m": round(shortest, 4),
                "path_ratio": round(metrics["path_length_m"] / shortest, 4)
                if result == "reached" and shortest > 0 else None})
    return rows


def summarize_suite(rows: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per kind (in order of appearance) and over ``all``: episodes, each outcome's count,
    and the median and max path ratio of the episodes that reached (None if none did)."""
    kinds = list(dict.fromkeys(row["kind"] for row in rows))
    summary = {}
    for kind in [*kinds, "all"]:
        chosen = [r for r in rows if kind in ("all", r["kind"])]
        ratios = [r["path_ratio"] for r in chosen if r["path_ratio"] is not None]
        summary[kind] = {"episodes": len(chosen),
                         **{name: sum(r["outcome"] == name for r in chosen) for name in OUTCOMES},
                         "path_ratio_median": round(float(np.median(ratios)), 3) if ratios else None,
                         "path_ratio_max": round(max(ratios), 3) if ratios else None}
    return summary


def summary_table(summary: Mapping[str, Mapping[str, Any]]) -> str:
    """The per-kind summary as a fixed-width text table."""
    head = (f"{'kind':<10}{'episodes':>9}{'reached':>9}{'collided':>9}{'stalled':>9}"
            f"{'timed out':>10}  path/shortest median   max")
    lines = [head]
    for kind, s in summary.items():
        median, top = (f"{s[k]:.3f}" if s[k] is not None else "-"
                       for k in ("path_ratio_median", "path_ratio_max"))
        lines.append(f"{kind:<10}{s['episodes']:>9}{s['reached']:>9}{s['collided']:>9}"
                     f"{s['stalled']:>9}{s['timed_out']:>10}  {median:>20}{top:>6}")
    return "\n".join(lines)


def rows_csv(rows: Sequence[Mapping[str, Any]]) -> str:
    """The episode rows as CSV text (an empty cell for a missing ratio)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CSV_FIELDS, lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: ("" if v is None else v) for k, v in row.items()} for row in rows)
    return buffer.getvalue()


def write_suite(out: Path, runs: Sequence[SuiteRun], about: Mapping[str, Any],
                limits: EpisodeLimits) -> None:
    """Write ``results.json``, ``results.csv``, ``worlds/NAME.yaml`` and
    ``trajectories/NAME.json`` (one per world, its starts' episodes) under ``out``."""
    (out / "worlds").mkdir(parents=True, exist_ok=True)
    (out / "trajectories").mkdir(exist_ok=True)
    rows = episode_rows(runs)
    for run in runs:
        world = run.generated.world
        write_world(out / "worlds" / f"{world.name}.yaml", world)
        goal = run.generated.goal
        document = trajectory_document(
            run.episodes, world=f"../worlds/{world.name}.yaml", **about,
            goal={"x": goal.x, "y": goal.y, "tolerance": goal.tolerance},
            limits=limits_dict(limits),
            shortest_paths=[[round(p.length, 4), np.round(p.points, 4).tolist()]
                            for p in run.generated.paths])
        write_text_atomic(out / "trajectories" / f"{world.name}.json", json.dumps(document) + "\n")
    write_text_atomic(out / "results.csv", rows_csv(rows))
    results = {**about, "limits": limits_dict(limits), "summary": summarize_suite(rows),
               "episodes": rows}
    write_text_atomic(out / "results.json", json.dumps(results, indent=2) + "\n")
