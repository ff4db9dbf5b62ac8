"""One task of a sweep: a variant trained in a world for a seed, then every evaluation run.

A task depends on its own parameters alone (the seed's numbers are those of its own run,
whatever else runs beside it), so a sweep's results do not depend on where or in what order
its tasks ran.  :func:`run_task` trains in a scratch folder, keeps the learned ruleset and the
training metrics under ``OUT/learned/VARIANT/WORLD/seed-S/``, evaluates the learned ruleset,
and writes the task's result file ``OUT/tasks/VARIANT/WORLD/seed-S.json`` atomically, last: a
task whose result file is there is finished.  A task's failure (a bad config met at run time,
a training that diverged, a world the controller cannot run in) is returned as its message
with the task's parameters; the sweep goes on with the others.
"""

from __future__ import annotations

import json
import tempfile
import time
import traceback
from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from ..atomic import write_atomic, write_text_atomic
from .spec import Sweep, Variant

if TYPE_CHECKING:
    from ..training.train import Trained

TASKS, LEARNED = "tasks", "learned"
KEPT = ("learned.yaml", "metrics.csv")
"""The training files kept per task (checkpoints are not)."""
PER = 1000
"""Failure rates are given per this many steps."""


@dataclass(frozen=True)
class Task:
    """One variant trained in one world for one seed, and what is evaluated on it."""

    variant: Variant
    world: str
    world_file: Path | None
    seed: int
    steps: int | None
    trials: int | None
    evaluations: tuple[tuple[str, Mapping[str, Any]], ...]

    @property
    def key(self) -> str:
        """The task's name, and its result file's path under ``OUT/tasks``."""
        return f"{self.variant.name}/{self.world}/seed-{self.seed}"

    def parameters(self) -> dict[str, Any]:
        """Everything that decides the task's numbers, as JSON (the result file keeps it, and
        a re-run skips a task only when its file holds these same parameters)."""
        overrides = self.variant.overrides
        return {"variant": self.variant.name, "world": self.world, "seed": self.seed,
                "ruleset": str(self.variant.ruleset),
                "overrides": overrides.data if overrides is not None else None,
                "behaviours": list(self.variant.behaviours),
                "world_file": str(self.world_file) if self.world_file else None,
                "steps": self.steps, "trials": self.trials,
                "evaluations": {name: dict(e) for name, e in self.evaluations}}


def sweep_tasks(sweep: Sweep) -> list[Task]:
    """Every task of ``sweep``: variants x worlds x seeds, in that order."""
    return [Task(variant, world, file, seed, sweep.steps, sweep.trials, sweep.evaluations)
            for variant in sweep.variants for world, file in sweep.worlds
            for seed in sweep.seeds]


def result_path(out: Path, task: Task) -> Path:
    """The task's result file."""
    return out / TASKS / f"{task.key}.json"


def finished(out: Path, task: Task) -> dict[str, Any] | None:
    """The result of ``task`` from an earlier run into ``out``, if it finished with these
    same parameters (None: run it)."""
    path = result_path(out, task)
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    same = isinstance(document, dict) and document.get("task") == _json(task.parameters())
    return document if same else None


def _json(value: Any) -> Any:
    """``value`` as it reads back from JSON (tuples become lists)."""
    return json.loads(json.dumps(value))


def run_task(out: Path, task: Task) -> dict[str, Any]:
    """Train, evaluate and write the task's result file (module docstring); the result, or
    ``{"task": ..., "error": message}`` if the task failed (nothing written)."""
    started, cpu = time.perf_counter(), time.process_time()
    try:
        with task.variant.applied():
            metrics = _trained_and_evaluated(out, task)
    except Exception as error:  # a task's failure is reported; the sweep goes on
        return {"task": _json(task.parameters()), "error": _message(error)}
    document = {"task": _json(task.parameters()), "metrics": metrics,
                "seconds": {"wall": round(time.perf_counter() - started, 2),
                            "cpu": round(time.process_time() - cpu, 2)}}
    path = result_path(out, task)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(document, indent=1) + "\n")
    return document


def _message(error: Exception) -> str:
    """What went wrong, as a user reads it: our errors' own text, else the exception and
    where it was raised (a bug, to be reported)."""
    from ..errors import FuzzyEngineError

    if isinstance(error, FuzzyEngineError | OSError | ValueError):
        return f"{type(error).__name__}: {error}"
    frame = traceback.extract_tb(error.__traceback__)[-1]
    return f"{type(error).__name__}: {error} (at {frame.filename}:{frame.lineno})"


def _trained_and_evaluated(out: Path, task: Task) -> dict[str, float | None]:
    """The training metrics and every evaluation's, by ``NAME/GROUP/METRIC``."""
    from ..training.train import seed_folder, train

    kept = out / LEARNED / task.key
    kept.mkdir(parents=True, exist_ok=True)
    metrics: dict[str, float | None] = {}
    trained: dict[str, Trained] = {}
    with tempfile.TemporaryDirectory(prefix="fuzzyengine-sweep-") as scratch:
        for number, behaviour in enumerate(task.variant.behaviours):
            world = task.world_file if number == 0 else None
            result = train(task.variant.ruleset, scratch, seeds=[task.seed],
                           behaviour=behaviour, world=world, steps=task.steps,
                           trials=task.trials)
            trained.update({t.training.behaviour: t for t in result.trained})
        for pattern in KEPT:
            for file in sorted(seed_folder(scratch, task.seed).glob(pattern)):
                write_atomic(kept / file.name, partial(_copy, file))
    for behaviour, item in trained.items():
        metrics.update({f"training/{behaviour}/{k}": v for k, v in training_metrics(item).items()})
    learned = kept / "learned.yaml"
    for name, evaluation in task.evaluations:
        for group, values in _evaluated(evaluation, task.seed, learned, trained).items():
            metrics.update({f"{name}/{group}/{k}": v for k, v in values.items()})
    return metrics


def _copy(source: Path, handle: IO[bytes]) -> None:
    """``source``'s bytes into ``handle`` (the atomic writer's; the kept files are small)."""
    handle.write(source.read_bytes())


def training_metrics(trained: Trained) -> dict[str, float]:
    """A behaviour's training in numbers (the schema's training metrics)."""
    records = trained.records
    steps = int(trained.session.counters["total_steps"][0])
    failures = sum(r.failed for r in records)
    return {"trials": float(len(records)), "failures": float(failures), "steps": float(steps),
            "failures_per_1000_steps": PER * failures / steps if steps else 0.0,
            "reached": float(sum(r.cause == "goal" for r in records)),
            "last_trial_steps": float(records[-1].steps) if records else 0.0,
            "longest_trial_steps": float(max((r.steps for r in records), default=0))}


def _evaluated(evaluation: Mapping[str, Any], seed: int, learned: Path,
               trained: Mapping[str, Trained]) -> Mapping[str, Mapping[str, float | None]]:
    """One evaluation's metrics by group, on the task's learned ruleset."""
    from ..reproduction import evaluations

    kind = evaluation["kind"]
    if kind == "noise_free":
        return {behaviour: noise_free(item, evaluation["steps"])
                for behaviour, item in trained.items()}
    if kind == "suite":
        return _suite(evaluation, learned)
    declaration = _as_reproduction(evaluation)
    run = evaluations.trajectories if kind == "episodes" else evaluations.random_start_runs
    return run(declaration, seed, lambda variant: learned).groups


def _as_reproduction(evaluation: Mapping[str, Any]) -> dict[str, Any]:
    """An evaluation in the shape of the reproduction's experiment of the same kind, its
    controllers those of the task's learned ruleset."""
    declaration = {"clearance": 0.2, "goal_distance": 0.0, **evaluation}
    if "controller" in declaration:
        declaration["controller"] = {**declaration["controller"], "variant": "trained"}
    if "controllers" in declaration:
        declaration["controllers"] = {label: {**reference, "variant": "trained"}
                                      for label, reference in declaration["controllers"].items()}
    return declaration


def _suite(evaluation: Mapping[str, Any], learned: Path
           ) -> dict[str, dict[str, float | None]]:
    """A controller over a world family's generated worlds, per kind and over all (the path
    ratio's median None where no episode reached the goal)."""
    from ..reproduction.evaluations import controller_of
    from ..runs.episodes import EpisodeLimits
    from ..runs.suite import OUTCOMES, episode_rows, run_suite, summarize_suite
    from ..world.family import generate, load_family

    family = load_family(evaluation["family"]).overridden(
        worlds=evaluation.get("worlds"), starts=evaluation.get("starts"), seed=None)
    controller, _ = controller_of({**evaluation["controller"], "variant": "trained"},
                                  lambda variant: learned)
    limits = EpisodeLimits.for_robot(family.template.robot, evaluation["max_steps"])
    summary = summarize_suite(episode_rows(run_suite(controller, generate(family), limits)))
    groups: dict[str, dict[str, float | None]] = {}
    for kind, counts in summary.items():
        episodes = counts["episodes"]
        groups[kind] = {"episodes": float(episodes),
                        **{outcome: float(counts[outcome]) for outcome in OUTCOMES},
                        "reached_share": counts["reached"] / episodes if episodes else 0.0,
                        "path_ratio_median": counts["path_ratio_median"]}
    return groups


def noise_free(trained: Trained, steps: int) -> dict[str, float]:
    """The learned rules of one training run with no exploration and no learning (alpha =
    beta = 0, sigma = 0) in the training's world and protocol for ``steps`` steps, drawing
    from the training's seed."""
    from ..learning.loop import run
    from ..learning.session import Session
    from ..training.train import NO_TRIAL_LIMIT

    context = trained.context
    context = replace(context, learning=context.learning.noise_free())
    session = Session.start(context, [0])
    session.learner = replace(session.learner, actor=trained.session.learner.actor.copy())
    records = run(context, session, NO_TRIAL_LIMIT, steps=steps)
    failures = sum(r.failed for r in records)
    return {"trials": float(len(records)), "failures": float(failures),
            "failures_per_1000_steps": PER * failures / steps,
            "longest_trial_steps": float(max((r.steps for r in records), default=steps))}
